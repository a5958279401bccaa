#include "nav_core/laser/local_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace idog::nav {
namespace {

// A cell is a thing's while its mark is at least this.
constexpr float kMarkedAt = 0.5f;
// People are swept in steps of this along their motion.
constexpr double kSweepStepS = 0.1;
// A cell counts as seen when one this near it was.
constexpr double kSeenNearM = 0.1;
// A beam with no return this many beams from one with a return is taken for a drop-out.
constexpr int kDropOutBeams = 3;
constexpr float kNever = -std::numeric_limits<float>::infinity();

}  // namespace

Status LocalGridOptions::Validate() const {
  if (!(cell_m >= 0.01 && cell_m <= 0.2))
    return Status::Error("local grid option 'cell_m' must be 0.01 to 0.2 m");
  if (!(size_m >= 2 && size_m <= 40 && size_m / cell_m <= 2000))
    return Status::Error("local grid option 'size_m' must be 2 to 40 m, at most 2000 cells");
  if (!(memory_s >= 0.5 && memory_s <= 60))
    return Status::Error("local grid option 'memory_s' must be 0.5 to 60 s");
  if (!(clear_step >= 0 && clear_step <= 1))
    return Status::Error("local grid option 'clear_step' must be 0 to 1");
  if (!(shadow_m >= 0 && shadow_m <= 2))
    return Status::Error("local grid option 'shadow_m' must be 0 to 2 m");
  if (!(fov_deg > 0 && fov_deg <= 360 && step_deg >= 0.05 && step_deg <= 5))
    return Status::Error("local grid options 'fov_deg' must be up to 360, 'step_deg' 0.05 to 5");
  if (!(no_return_clear_m >= 0 && no_return_clear_m <= 30))
    return Status::Error("local grid option 'no_return_clear_m' must be 0 to 30 m");
  if (!(sensor_x_m >= -1 && sensor_x_m <= 1))
    return Status::Error("local grid option 'sensor_x_m' must be -1 to 1 m");
  return Status::Ok();
}

LocalGrid::LocalGrid(const LocalGridOptions& options) : options_(options) {
  n_ = std::max(8, static_cast<int>(std::lround(options_.size_m / options_.cell_m)));
  Clear();
}

void LocalGrid::Clear() {
  mark_ = cv::Mat1f(n_, n_, 0.0f);
  seen_at_ = cv::Mat1f(n_, n_, kNever);
  swept_ = cv::Mat1b(n_, n_, static_cast<unsigned char>(0));
  shadow_ = cv::Mat1b(n_, n_, static_cast<unsigned char>(0));
  started_ = false;
  distance_valid_ = false;
}

bool LocalGrid::Cell(cv::Point2d p, int& col, int& row) const {
  return started_ && GridCell(frame_.ToRobot(p), col, row);
}

bool LocalGrid::GridCell(cv::Point2d p, int& col, int& row) const {
  const double c = std::floor((p.x - origin_.x) / options_.cell_m);
  const double r = std::floor((p.y - origin_.y) / options_.cell_m);
  if (!(c >= 0 && c < n_ && r >= 0 && r < n_)) return false;
  col = static_cast<int>(c);
  row = static_cast<int>(r);
  return true;
}

void LocalGrid::Recentre(cv::Point2d robot) {
  const double half = 0.5 * n_ * options_.cell_m;
  if (!started_) {
    // The robot at a cell's middle: the places it plans at (its own, and multiples of a few
    // cells from it) are not on cell edges, where a rounding error would pick either cell.
    const double middle = half + 0.5 * options_.cell_m;
    origin_ = robot - cv::Point2d(middle, middle);
    started_ = true;
    return;
  }
  // Moved only when the robot is an eighth of the grid from its middle (so that it always
  // holds 3.75 m ahead and beside): whole cells, so that what is kept stays where it was.
  const int dc = static_cast<int>(std::floor((robot.x - origin_.x) / options_.cell_m)) - n_ / 2;
  const int dr = static_cast<int>(std::floor((robot.y - origin_.y) / options_.cell_m)) - n_ / 2;
  if (std::abs(dc) <= n_ / 8 && std::abs(dr) <= n_ / 8) return;
  auto shift = [&](auto& mat, auto fill) {
    using Mat = std::decay_t<decltype(mat)>;
    Mat moved(n_, n_, fill);
    const cv::Rect kept = cv::Rect(dc, dr, n_, n_) & cv::Rect(0, 0, n_, n_);
    if (kept.area() > 0) mat(kept).copyTo(moved(kept - cv::Point(dc, dr)));
    mat = moved;
  };
  shift(mark_, 0.0f);
  shift(seen_at_, kNever);
  shift(swept_, static_cast<unsigned char>(0));
  shift(shadow_, static_cast<unsigned char>(0));
  origin_ += cv::Point2d(dc * options_.cell_m, dr * options_.cell_m);
  distance_valid_ = false;
}

void LocalGrid::Decay(double t_s) {
  const double dt = t_s - last_t_s_;
  if (started_ && dt > 0) {
    mark_ -= static_cast<float>(dt / options_.memory_s);
    cv::max(mark_, 0.0f, mark_);
  }
  last_t_s_ = std::max(last_t_s_, t_s);
}

void LocalGrid::AddScan(double t_s, double pose_x_m, double pose_y_m, double pose_yaw_rad,
                        const std::vector<cv::Point2d>& returns, const std::vector<bool>& skip) {
  Decay(t_s);
  if (!started_) frame_ = Pose2d{pose_x_m, pose_y_m, pose_yaw_rad};
  // Everything from here on in the grid's frame.
  const cv::Point2d here = frame_.ToRobot({pose_x_m, pose_y_m});
  const double yaw = pose_yaw_rad - frame_.yaw_rad;
  Recentre(here);
  const double c = std::cos(yaw), s = std::sin(yaw);
  auto world = [&](cv::Point2d p) {
    return cv::Point2d(here.x + c * p.x - s * p.y, here.y + s * p.x + c * p.y);
  };
  const float now = static_cast<float>(t_s);
  int sc = 0, sr = 0;
  if (!GridCell(world({options_.sensor_x_m, 0}), sc, sr)) return;
  // The beams with no return (none of the returns lies along them): nothing within their
  // range, free as far as no_return_clear_m. A beam lost among beams that found something near
  // (a drop-out: a dark or shiny patch, a grazing wall) clears only short of what they found.
  const double step = DegToRad(options_.step_deg), half = DegToRad(options_.fov_deg / 2);
  const int beams = step > 0 ? static_cast<int>(std::floor(2 * half / step)) + 1 : 0;
  std::vector<float> range(static_cast<std::size_t>(std::max(0, beams)), -1.0f);
  for (const cv::Point2d& p : returns) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    const double dx = p.x - options_.sensor_x_m;
    const long k = std::lround((std::atan2(p.y, dx) + half) / step);
    if (k < 0 || k >= beams) continue;
    float& r = range[static_cast<std::size_t>(k)];
    const float d = static_cast<float>(std::hypot(dx, p.y));
    r = r < 0 ? d : std::min(r, d);
  }
  for (int k = 0; k < beams; ++k) {
    if (range[static_cast<std::size_t>(k)] >= 0) continue;
    double reach = options_.no_return_clear_m;
    for (int d = -kDropOutBeams; d <= kDropOutBeams; ++d) {
      const int j = k + d;
      if (j < 0 || j >= beams || range[static_cast<std::size_t>(j)] < 0) continue;
      reach = std::min(reach, range[static_cast<std::size_t>(j)] - 2 * options_.cell_m);
    }
    if (reach <= 0) continue;
    const double wa = yaw - half + k * step;
    const double cells = reach / options_.cell_m;
    const cv::Point end(sc + static_cast<int>(std::lround(std::cos(wa) * cells)),
                        sr + static_cast<int>(std::lround(std::sin(wa) * cells)));
    cv::LineIterator ray(cv::Size(n_, n_), cv::Point(sc, sr), end, 8);
    for (int i = 0; i < ray.count; ++i, ++ray) {
      const cv::Point at = ray.pos();
      float& m = mark_(at.y, at.x);
      m = std::max(0.0f, m - static_cast<float>(options_.clear_step));
      seen_at_(at.y, at.x) = now;
    }
  }
  // Every ray first, then every return: a return is not cleared by its neighbour's ray.
  std::vector<cv::Point> ends(returns.size(), cv::Point(-1, -1));
  for (std::size_t i = 0; i < returns.size(); ++i) {
    const cv::Point2d w = world(returns[i]);
    if (!std::isfinite(w.x) || !std::isfinite(w.y)) continue;
    // In cells, clipped by the line iterator to the grid (far returns clear up to its edge).
    const double fc = std::clamp((w.x - origin_.x) / options_.cell_m, -4.0 * n_, 5.0 * n_);
    const double fr = std::clamp((w.y - origin_.y) / options_.cell_m, -4.0 * n_, 5.0 * n_);
    const cv::Point end(static_cast<int>(std::floor(fc)), static_cast<int>(std::floor(fr)));
    const bool inside = end.x >= 0 && end.x < n_ && end.y >= 0 && end.y < n_;
    cv::LineIterator ray(cv::Size(n_, n_), cv::Point(sc, sr), end, 8);
    // The cell it ends in (and, inside, the one before: the return lies near its edge) are not
    // cleared.
    const int clear = ray.count - (inside ? 2 : 0);
    for (int k = 0; k < ray.count; ++k, ++ray) {
      const cv::Point at = ray.pos();
      if (k < clear) {
        float& m = mark_(at.y, at.x);
        m = std::max(0.0f, m - static_cast<float>(options_.clear_step));
      }
      seen_at_(at.y, at.x) = now;
    }
    const bool skipped = i < skip.size() && skip[i];
    if (inside && !skipped) ends[i] = end;
    // A skipped return (someone walking, the user) in a cell already marked is the thing seen
    // there before they came to it, seen again: it is kept (the user called beside the robot to
    // where a bin stands, the bin hidden among their returns, is not forgotten meanwhile).
    if (inside && skipped && mark_(end.y, end.x) >= kMarkedAt) mark_(end.y, end.x) = 1.0f;
  }
  for (const cv::Point& end : ends) {
    if (end.x < 0) continue;
    mark_(end.y, end.x) = 1.0f;
    seen_at_(end.y, end.x) = now;
  }
  // Behind each return, as far as shadow_m: what no ray has seen is maybe the thing's.
  shadow_.setTo(0);
  const float forgotten = now - static_cast<float>(options_.memory_s);
  const double depth_cells = options_.shadow_m / options_.cell_m;
  for (const cv::Point& end : ends) {
    if (end.x < 0 || depth_cells < 1) continue;
    const cv::Point2d d(end.x - sc, end.y - sr);
    const double len = std::hypot(d.x, d.y);
    if (len < 1) continue;
    const cv::Point beyond(end.x + static_cast<int>(std::lround(d.x / len * depth_cells)),
                           end.y + static_cast<int>(std::lround(d.y / len * depth_cells)));
    cv::LineIterator shade(cv::Size(n_, n_), end, beyond, 8);
    for (int k = 0; k < shade.count; ++k, ++shade) {
      const cv::Point at = shade.pos();
      if (seen_at_(at.y, at.x) < forgotten) shadow_(at.y, at.x) = 255;
    }
  }
  distance_valid_ = false;
}

void LocalGrid::SweepPeople(const std::vector<MovingBody>& people, double horizon_s) {
  swept_.setTo(0);
  const double cell = options_.cell_m;
  for (const MovingBody& b : people) {
    const int radius = std::max(1, static_cast<int>(std::ceil(b.radius_m / cell)));
    if (!started_) break;
    const cv::Point2d from = frame_.ToRobot(b.position_m);
    const cv::Point2d velocity = frame_.VectorToRobot(b.velocity_mps);
    for (double t = 0; t <= horizon_s + 1e-9; t += kSweepStepS) {
      const cv::Point2d p = from + velocity * t;
      const double col = (p.x - origin_.x) / cell, row = (p.y - origin_.y) / cell;
      if (!(col > -radius && col < n_ + radius && row > -radius && row < n_ + radius)) continue;
      cv::circle(swept_, cv::Point(static_cast<int>(col), static_cast<int>(row)), radius,
                 cv::Scalar(255), cv::FILLED);
    }
  }
  distance_valid_ = false;
}

void LocalGrid::UpdateDistance() const {
  if (distance_valid_) return;
  cv::Mat1b free(n_, n_, static_cast<unsigned char>(255));
  free.setTo(0, mark_ >= kMarkedAt);
  free.setTo(0, swept_);
  free.setTo(0, shadow_);
  if (cv::countNonZero(free) == n_ * n_) {
    distance_ = cv::Mat1f(n_, n_, static_cast<float>(far_m() / options_.cell_m));
  } else {
    cv::distanceTransform(free, distance_, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  }
  distance_valid_ = true;
}

double LocalGrid::Clearance(cv::Point2d p) const {
  int col = 0, row = 0;
  if (!Cell(p, col, row)) return far_m();
  UpdateDistance();
  // From cell centre to cell centre, less the half-diagonal of a cell: the thing and p may lie
  // anywhere in theirs.
  const double d = distance_(row, col) * options_.cell_m - 0.71 * options_.cell_m;
  return std::clamp(d, 0.0, far_m());
}

double LocalGrid::MarkedClearance(cv::Point2d p, double within_m) const {
  if (!started_ || !(within_m > 0)) return std::max(within_m, 0.0);
  const cv::Point2d g = frame_.ToRobot(p);
  const double cell = options_.cell_m;
  const double reach = within_m + cell;
  const int c0 = static_cast<int>(std::floor((g.x - reach - origin_.x) / cell));
  const int c1 = static_cast<int>(std::floor((g.x + reach - origin_.x) / cell));
  const int r0 = static_cast<int>(std::floor((g.y - reach - origin_.y) / cell));
  const int r1 = static_cast<int>(std::floor((g.y + reach - origin_.y) / cell));
  double best = within_m;
  for (int r = std::max(r0, 0); r <= std::min(r1, n_ - 1); ++r) {
    const float* row = mark_[r];
    const double cy = origin_.y + (r + 0.5) * cell;
    for (int c = std::max(c0, 0); c <= std::min(c1, n_ - 1); ++c) {
      if (row[c] < kMarkedAt) continue;
      const double cx = origin_.x + (c + 0.5) * cell;
      // To the cell's nearest edge: the thing may lie anywhere in it.
      const double dx = std::max(std::abs(g.x - cx) - 0.5 * cell, 0.0);
      const double dy = std::max(std::abs(g.y - cy) - 0.5 * cell, 0.0);
      best = std::min(best, std::hypot(dx, dy));
    }
  }
  return best;
}

bool LocalGrid::Marked(cv::Point2d p) const {
  int col = 0, row = 0;
  return Cell(p, col, row) && mark_(row, col) >= kMarkedAt;
}

bool LocalGrid::Swept(cv::Point2d p) const {
  int col = 0, row = 0;
  return Cell(p, col, row) && swept_(row, col) != 0;
}

bool LocalGrid::Shadowed(cv::Point2d p) const {
  int col = 0, row = 0;
  return Cell(p, col, row) && shadow_(row, col) != 0;
}

bool LocalGrid::Seen(cv::Point2d p) const {
  int col = 0, row = 0;
  if (!Cell(p, col, row)) return false;
  // Within a few cells: down the middle of a long corridor the beams find nothing within the
  // laser's range and clear nothing; the rays to the walls far ahead cross the middle only
  // every few cells.
  const float since = static_cast<float>(last_t_s_ - options_.memory_s);
  const int near = static_cast<int>(std::lround(kSeenNearM / options_.cell_m));
  for (int r = std::max(0, row - near); r <= std::min(n_ - 1, row + near); ++r) {
    for (int c = std::max(0, col - near); c <= std::min(n_ - 1, col + near);
         ++c) {
      if (seen_at_(r, c) >= since) return true;
    }
  }
  return false;
}

}  // namespace idog::nav
