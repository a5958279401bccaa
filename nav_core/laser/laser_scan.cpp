#include "nav_core/laser/laser_scan.hpp"

#include <cmath>
#include <numbers>

namespace idog::nav {

double ScanGeometry::StepAngleRad() const {
  return 2.0 * std::numbers::pi / steps_per_revolution;
}

double ScanGeometry::BeamAngleRad(int index) const {
  return (first_step + index - front_step) * StepAngleRad();
}

std::vector<cv::Point2d> ScanToPoints(const LaserScan& scan, const LaserMount& mount) {
  std::vector<cv::Point2d> points;
  points.reserve(scan.ranges_mm.size());
  for (int i = 0; i < static_cast<int>(scan.ranges_mm.size()); ++i) {
    if (!scan.Valid(i)) continue;
    const double r = scan.ranges_mm[i] / 1000.0;
    const double a = scan.geometry.BeamAngleRad(i) + mount.yaw_rad;
    points.emplace_back(mount.x_m + r * std::cos(a), mount.y_m + r * std::sin(a));
  }
  return points;
}

}  // namespace idog::nav
