#include "nav_core/laser/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "nav_core/common/geometry.hpp"
#include "nav_core/laser/wall_centering.hpp"

namespace idog::nav {
namespace {

std::optional<double> Median(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

void ViewAverager::AddScan(const std::vector<cv::Point2d>& points) {
  ++scans_;
  WallCenteringOptions o;
  o.min_points = 20;
  const CorridorEstimate c = EstimateCorridor(points, o);
  if (c.heading_rad) corridor_.push_back(*c.heading_rad);
  if (c.left) left_.push_back(std::abs(c.left->offset_m) * std::cos(c.left->angle_rad));
  if (c.right) right_.push_back(std::abs(c.right->offset_m) * std::cos(c.right->angle_rad));
}

void ViewAverager::AddVanishingPoint(const cv::Point2d& vp) { vps_.push_back(vp); }

CalibrationView ViewAverager::View() const {
  CalibrationView v;
  v.corridor_rad = Median(corridor_);
  v.left_m = Median(left_);
  v.right_m = Median(right_);
  if (!vps_.empty()) {
    std::vector<double> x, y;
    for (const auto& p : vps_) {
      x.push_back(p.x);
      y.push_back(p.y);
    }
    v.vp_px = cv::Point2d(*Median(x), *Median(y));
  }
  return v;
}

LaserYawFit LaserYawFromDrive(const CalibrationView& a, const CalibrationView& b, double d) {
  LaserYawFit fit;
  if (!(d >= 0.3)) {
    fit.problem = "the robot did not drive far enough to see its heading (at least 0.3 m)";
    return fit;
  }
  if (!a.corridor_rad || !b.corridor_rad) {
    fit.problem = "the laser does not see the corridor's walls";
    return fit;
  }
  // Driving d ahead at heading h (+ left) from the corridor's, the robot comes d sin(h) nearer
  // the left wall and goes that much farther from the right.
  std::vector<double> s;
  if (a.left_m && b.left_m) s.push_back(-(*b.left_m - *a.left_m) / d);
  if (a.right_m && b.right_m) s.push_back((*b.right_m - *a.right_m) / d);
  if (s.empty()) {
    fit.problem = "the laser saw no wall both before and after the drive";
    return fit;
  }
  const double sin_h = std::accumulate(s.begin(), s.end(), 0.0) / static_cast<double>(s.size());
  if (std::abs(sin_h) > std::sin(DegToRad(20))) {
    fit.problem = "the robot is not along the corridor (more than 20 degrees across it)";
    return fit;
  }
  const double h = std::asin(sin_h);
  fit.robot_heading_rad = h;
  // The corridor from the robot is at -h; the laser sees it at corridor_rad = -h - yaw.
  const double seen = (*a.corridor_rad + *b.corridor_rad) / 2;
  fit.yaw_rad = WrapAngle(-h - seen);
  return fit;
}

CameraFit CameraFromViews(const std::vector<CalibrationView>& views, double yaw, cv::Size image,
                          cv::Point2d principal) {
  CameraFit fit;
  std::vector<double> heading, x, y;  // The corridor from the robot; the VP from the middle.
  for (const CalibrationView& v : views) {
    if (!v.corridor_rad || !v.vp_px) continue;
    heading.push_back(*v.corridor_rad + yaw);
    x.push_back(v.vp_px->x - principal.x);
    y.push_back(v.vp_px->y - principal.y);
  }
  if (heading.size() < 2) {
    fit.problem = "the camera and the laser saw the corridor together at fewer than two headings";
    return fit;
  }
  const auto [lo, hi] = std::minmax_element(heading.begin(), heading.end());
  if (*hi - *lo < DegToRad(8)) {
    fit.problem = "the headings seen were too close together (less than 8 degrees apart)";
    return fit;
  }
  // x = -F tan(heading - pan), F = f / cos(tilt): the pan by search, F by least squares.
  double best = std::numeric_limits<double>::infinity(), best_f = 0, best_pan = 0;
  for (double pan = DegToRad(-20); pan <= DegToRad(20); pan += DegToRad(0.005)) {
    double st = 0, tt = 0;
    for (std::size_t i = 0; i < heading.size(); ++i) {
      const double t = -std::tan(heading[i] - pan);
      st += x[i] * t;
      tt += t * t;
    }
    if (tt <= 0) continue;
    const double f = st / tt;
    double sse = 0;
    for (std::size_t i = 0; i < heading.size(); ++i) {
      const double r = x[i] + f * std::tan(heading[i] - pan);
      sse += r * r;
    }
    if (sse < best) {
      best = sse;
      best_f = f;
      best_pan = pan;
    }
  }
  if (!(best_f > 1)) {
    fit.problem = "the vanishing point did not move with the robot's turns as a camera's would";
    return fit;
  }
  // y = -f tan(tilt) = -F sin(tilt).
  const double mean_y = std::accumulate(y.begin(), y.end(), 0.0) / static_cast<double>(y.size());
  const double tilt = std::asin(std::clamp(-mean_y / best_f, -1.0, 1.0));
  const double f = best_f * std::cos(tilt);
  fit.tilt_rad = tilt;
  fit.pan_rad = best_pan;
  fit.hfov_rad = 2 * std::atan(image.width / 2.0 / f);
  return fit;
}

}  // namespace idog::nav
