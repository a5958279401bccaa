#include "nav_core/laser/openings.hpp"

#include "nav_core/common/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace idog::nav {
namespace {

enum class Bin : unsigned char { kNone, kOpen, kClosed, kHidden };
// A direction with no return within this of it had none: wider than half the beam spacing of
// the URG-04LX (0.35 degrees) and of the SICK lasers of the real logs (0.5).
constexpr double kNoReturnRad = DegToRad(0.4);
// A robot-wide stretch of an opening's mouth: the base's 0.34 m with room either side. A
// recess half a metre deep looks 5 m deep through one bin at its end where a beam goes on
// through a gap into a room beyond, and a turn asked for there would go into its wall.
constexpr double kPassableWidthM = 0.6;

// The lower quartile of the returns' distance beside the robot on one side (sign +1 left,
// -1 right), in the corridor's frame: the wall, with doorways and rooms beyond it left out.
std::optional<double> EstimateWall(const std::vector<cv::Point2d>& pts, int sign,
                                   const OpeningOptions& o) {
  std::vector<double> across;
  for (const cv::Point2d& p : pts) {
    const double y = sign * p.y;
    if (std::abs(p.x) < 1.5 && y > 0.3 && y < o.max_side_m) across.push_back(y);
  }
  if (across.size() < 8) return std::nullopt;
  std::nth_element(across.begin(), across.begin() + static_cast<long>(across.size() / 4),
                   across.end());
  return sign * across[across.size() / 4];
}

}  // namespace

const char* ToString(Side side) { return side == Side::kLeft ? "left" : "right"; }

const char* ToString(AheadKind kind) {
  switch (kind) {
    case AheadKind::kGoesOn:
      return "goes on";
    case AheadKind::kEnds:
      return "ends";
    case AheadKind::kEndsLeft:
      return "ends, way on to the left";
    case AheadKind::kEndsRight:
      return "ends, way on to the right";
    case AheadKind::kEndsT:
      return "ends in a T";
  }
  return "?";
}

OpeningsReport FindOpenings(const std::vector<cv::Point2d>& points, double heading_rad,
                            std::optional<double> left_wall_m, std::optional<double> right_wall_m,
                            const OpeningOptions& o) {
  OpeningsReport r;
  // The returns in the corridor's frame: x along it, y across (+ left).
  const double c = std::cos(heading_rad), s = std::sin(heading_rad);
  std::vector<cv::Point2d> pts;
  pts.reserve(points.size());
  for (const cv::Point2d& p : points) pts.push_back({c * p.x + s * p.y, -s * p.x + c * p.y});
  if (!left_wall_m || *left_wall_m <= 0 || *left_wall_m > o.max_side_m) {
    left_wall_m = EstimateWall(pts, +1, o);
  }
  if (!right_wall_m || *right_wall_m >= 0 || *right_wall_m < -o.max_side_m) {
    right_wall_m = EstimateWall(pts, -1, o);
  }
  r.left_wall_m = left_wall_m;
  r.right_wall_m = right_wall_m;
  // The end first (an opening beside it is bounded by it): returns across the corridor's width
  // ahead, at about one distance.
  if (left_wall_m && right_wall_m) {
    const double lo = *right_wall_m + 0.15, hi = *left_wall_m - 0.15;
    std::vector<cv::Point2d> across;
    for (const cv::Point2d& p : pts) {
      if (p.x > 0.3 && p.x < o.ahead_m && p.y > lo && p.y < hi) across.push_back(p);
    }
    std::sort(across.begin(), across.end(),
              [](const cv::Point2d& a, const cv::Point2d& b) { return a.x < b.x; });
    // The nearest x whose band holds returns across end_cover of the width.
    const int slots = std::max(1, static_cast<int>((hi - lo) / 0.1));
    for (std::size_t i = 0; i < across.size() && !r.end_m; ++i) {
      std::vector<bool> covered(static_cast<std::size_t>(slots), false);
      int n = 0;
      for (std::size_t j = i; j < across.size() && across[j].x <= across[i].x + o.end_band_m; ++j) {
        const int k = std::clamp(static_cast<int>((across[j].y - lo) / 0.1), 0, slots - 1);
        if (!covered[static_cast<std::size_t>(k)]) {
          covered[static_cast<std::size_t>(k)] = true;
          ++n;
        }
      }
      if (n < o.end_cover * slots) continue;
      // A wall across leaves no way through: a gap as wide as a door between what the band
      // holds is a narrowing (door jambs, a pillar each side), and the corridor goes on.
      int gap = 0, widest = 0;
      for (const bool seen : covered) {
        gap = seen ? 0 : gap + 1;
        widest = std::max(widest, gap);
      }
      if (widest * 0.1 >= o.min_width_m - 1e-9) continue;
      r.end_m = across[i].x;
    }
  }
  // The returns' directions, sorted: a bin is a no-return only with none near its direction.
  std::vector<double> angles;
  angles.reserve(pts.size());
  for (const cv::Point2d& p : pts) angles.push_back(std::atan2(p.y, p.x));
  std::sort(angles.begin(), angles.end());
  const int bins = static_cast<int>(std::lround((o.behind_m + o.ahead_m) / o.bin_m));
  auto bin_of = [&](double x) { return static_cast<int>(std::floor((x + o.behind_m) / o.bin_m)); };
  // Bins in a robot-wide stretch of a mouth.
  const int window = std::max(1, static_cast<int>(std::ceil(kPassableWidthM / o.bin_m - 1e-9)));

  for (const Side side : {Side::kLeft, Side::kRight}) {
    const std::optional<double> wall = side == Side::kLeft ? left_wall_m : right_wall_m;
    if (!wall) continue;
    const int sign = side == Side::kLeft ? 1 : -1;
    const double w = sign * *wall;  // > 0.
    std::vector<Bin> state(static_cast<std::size_t>(bins), Bin::kNone);
    std::vector<double> depth(static_cast<std::size_t>(bins), 0.0);
    // The wall's returns in each bin reach from lo to hi along the corridor: an opening's edges.
    std::vector<double> lo(static_cast<std::size_t>(bins), 1e9),
        hi(static_cast<std::size_t>(bins), -1e9);
    auto mark = [&](int b, Bin v) {
      if (b < 0 || b >= bins) return;
      Bin& cur = state[static_cast<std::size_t>(b)];
      // The wall seen there wins; then something in front of it; then a beam through it.
      if (cur == Bin::kClosed) return;
      if (v == Bin::kClosed || cur == Bin::kNone || (v == Bin::kHidden && cur == Bin::kOpen)) {
        cur = v;
      }
    };
    for (const cv::Point2d& p : pts) {
      const double y = sign * p.y;
      if (y <= 0.05) continue;
      // Where its beam (from the robot's centre, near enough the laser's) crosses the wall's line.
      const double x_cross = p.x * w / y;
      const int at = bin_of(x_cross);
      if (y > w) {
        // The beam went past the line there: open so far (a wall seen there closes it).
        mark(at, Bin::kOpen);
        if (at >= 0 && at < bins) {
          depth[static_cast<std::size_t>(at)] =
              std::max(depth[static_cast<std::size_t>(at)], y - w);
        }
      } else if (w - y > o.band_m) {
        mark(at, Bin::kHidden);  // Something in front of the wall hides it.
      }
      if (std::abs(y - w) <= o.band_m) {
        const int b = bin_of(p.x);
        mark(b, Bin::kClosed);
        if (b >= 0 && b < bins) {
          lo[static_cast<std::size_t>(b)] = std::min(lo[static_cast<std::size_t>(b)], p.x);
          hi[static_cast<std::size_t>(b)] = std::max(hi[static_cast<std::size_t>(b)], p.x);
        }
      }
    }
    // Bins no beam came back from, within range: the beams went on into the open. Only where
    // no return at all lies near that direction (else the bin is merely between returns).
    for (int b = 0; b < bins; ++b) {
      if (state[static_cast<std::size_t>(b)] != Bin::kNone) continue;
      const double x = -o.behind_m + (b + 0.5) * o.bin_m;
      if (std::hypot(x, w) > o.range_m) continue;
      const double a = std::atan2(sign * w, x);
      const auto near = std::lower_bound(angles.begin(), angles.end(), a - kNoReturnRad);
      if (near != angles.end() && *near <= a + kNoReturnRad) continue;
      state[static_cast<std::size_t>(b)] = Bin::kOpen;
      depth[static_cast<std::size_t>(b)] = o.range_m;
    }
    // Runs of open bins (with the bins between returns among them), closed at both ends.
    auto open_or_none = [&](int k) {
      const Bin v = state[static_cast<std::size_t>(k)];
      return v == Bin::kOpen || v == Bin::kNone;
    };
    int b = 0;
    while (b < bins) {
      if (!open_or_none(b)) {
        ++b;
        continue;
      }
      int e = b;
      double deepest = 0;
      bool any_open = false;
      while (e < bins && open_or_none(e)) {
        deepest = std::max(deepest, depth[static_cast<std::size_t>(e)]);
        any_open = any_open || state[static_cast<std::size_t>(e)] == Bin::kOpen;
        ++e;
      }
      if (!any_open) {
        b = e;
        continue;
      }
      const bool closed_before = b > 0 && state[static_cast<std::size_t>(b - 1)] == Bin::kClosed;
      // The far edge seen as wall, or as the wall across the corridor's end (a junction there:
      // the beams toward the side wall's line beyond it meet the end wall first).
      const double far_x = -o.behind_m + e * o.bin_m;
      const bool closed_after = (e < bins && state[static_cast<std::size_t>(e)] == Bin::kClosed) ||
                                (r.end_m && far_x >= *r.end_m - 0.3 && far_x <= *r.end_m + 0.5);
      Opening op;
      op.side = side;
      op.start_m = closed_before ? hi[static_cast<std::size_t>(b - 1)] : -o.behind_m + b * o.bin_m;
      op.end_m = e < bins && state[static_cast<std::size_t>(e)] == Bin::kClosed
                     ? lo[static_cast<std::size_t>(e)]
                     : far_x;
      op.depth_m = deepest;
      if (closed_before && closed_after && op.width_m() >= o.min_width_m - 1e-9 &&
          deepest >= o.min_depth_m) {
        // The deepest of the robot-wide windows, each as deep as its shallowest beam (bins
        // between returns say nothing and are left out).
        for (int k = b; k + window <= e || (k == b && e - b < window); ++k) {
          double least = 1e9;
          for (int j = k; j < std::min(e, k + window); ++j) {
            if (state[static_cast<std::size_t>(j)] == Bin::kOpen) {
              least = std::min(least, depth[static_cast<std::size_t>(j)]);
            }
          }
          if (least < 1e9) op.passable_depth_m = std::max(op.passable_depth_m, least);
        }
        r.openings.push_back(op);
      }
      b = e;
    }
  }

  if (r.end_m) {
    {
      bool left = false, right = false;
      for (const Opening& op : r.openings) {
        // An opening reaching to within a metre of the end wall is a way on at the end.
        if (op.end_m >= *r.end_m - 1.0 && op.start_m <= *r.end_m) {
          (op.side == Side::kLeft ? left : right) = true;
        }
      }
      r.ahead = left && right ? AheadKind::kEndsT
                : left        ? AheadKind::kEndsLeft
                : right       ? AheadKind::kEndsRight
                              : AheadKind::kEnds;
    }
  }
  return r;
}

}  // namespace idog::nav
