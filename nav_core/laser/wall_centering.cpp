#include "nav_core/laser/wall_centering.hpp"

#include "nav_core/common/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace idog::nav {
namespace {

// Least-squares y = a + b x over the points, trimming those far from the fit.
std::optional<WallFit> FitWall(std::vector<cv::Point2d> pts, const WallCenteringOptions& o) {
  for (int round = 0; round < 3; ++round) {
    if (static_cast<int>(pts.size()) < o.min_points) return std::nullopt;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const auto& p : pts) {
      sx += p.x;
      sy += p.y;
      sxx += p.x * p.x;
      sxy += p.x * p.y;
    }
    const double n = static_cast<double>(pts.size());
    const double den = n * sxx - sx * sx;
    if (std::abs(den) < 1e-9) return std::nullopt;
    const double b = (n * sxy - sx * sy) / den;
    const double a = (sy - b * sx) / n;
    std::vector<double> res;
    res.reserve(pts.size());
    for (const auto& p : pts) res.push_back(std::abs(p.y - (a + b * p.x)) / std::sqrt(1 + b * b));
    std::vector<double> sorted = res;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double med = sorted[sorted.size() / 2];
    double ss = 0;
    for (double r : res) ss += r * r;
    const double rms = std::sqrt(ss / n);
    if (round == 2 || rms <= o.max_residual_m * 0.5) {
      if (rms > o.max_residual_m) return std::nullopt;
      if (std::abs(std::atan(b)) > DegToRad(o.max_wall_angle_deg))
        return std::nullopt;
      WallFit w;
      w.offset_m = a / std::sqrt(1 + b * b);
      w.angle_rad = std::atan(b);
      w.points = static_cast<int>(pts.size());
      w.rms_m = rms;
      return w;
    }
    // Keep points within 3 median residuals (and at least 2 cm).
    const double keep = std::max(0.02, 3.0 * med);
    std::vector<cv::Point2d> kept;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (res[i] <= keep) kept.push_back(pts[i]);
    }
    pts.swap(kept);
  }
  return std::nullopt;
}

}  // namespace

CorridorEstimate EstimateCorridor(const std::vector<cv::Point2d>& points,
                                  const WallCenteringOptions& o) {
  std::vector<cv::Point2d> left, right;
  for (const auto& p : points) {
    if (p.x < -o.behind_m || p.x > o.ahead_m) continue;
    const double d = std::abs(p.y);
    if (d < o.min_side_m || d > o.max_side_m) continue;
    (p.y > 0 ? left : right).push_back(p);
  }
  CorridorEstimate c;
  c.left = FitWall(left, o);
  c.right = FitWall(right, o);
  if (c.left && c.right) {
    c.centre_offset_m = 0.5 * (c.left->offset_m + c.right->offset_m);
    c.heading_rad = 0.5 * (c.left->angle_rad + c.right->angle_rad);
    c.width_m = c.left->offset_m - c.right->offset_m;  // Both are perpendicular distances.
  } else if (c.left || c.right) {
    c.heading_rad = (c.left ? c.left : c.right)->angle_rad;
  }
  return c;
}

}  // namespace idog::nav
