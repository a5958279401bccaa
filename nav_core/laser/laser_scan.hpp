// A laser scan as the Hokuyo URG-04LX gives it (paper 3.3; ../shared/specs/scip2.md): one range
// per step, in millimetres, with values below 20 mm being error codes (no return), never
// obstacles at 0 m. Steps count counter-clockwise from the first measured one; the front of
// the sensor is step `front_step`.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core/types.hpp>

namespace idog::nav {

// Scan geometry, from the sensor's PP reply. Defaults: URG-04LX, steps 44..725.
struct ScanGeometry {
  int first_step = 44;
  int front_step = 384;
  int steps_per_revolution = 1024;  // 0.3515625 degrees a step.
  int min_range_mm = 20;            // Below: an error code.
  int max_range_mm = 5600;

  double StepAngleRad() const;
  // Angle of beam `index` (0 = first_step), radians, 0 = straight ahead, + = left.
  double BeamAngleRad(int index) const;
};

struct LaserScan {
  ScanGeometry geometry;
  std::vector<std::uint16_t> ranges_mm;  // One per beam; < min_range_mm = no return.
  std::chrono::nanoseconds stamp{0};     // When the scan was taken.

  bool Valid(int index) const {
    return ranges_mm[index] >= geometry.min_range_mm && ranges_mm[index] <= geometry.max_range_mm;
  }
};

// Where the laser sits on the robot: x forward, y left, metres; yaw in radians.
struct LaserMount {
  double x_m = 0.10;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

// The valid returns as points in the robot frame (x forward, y left, metres).
std::vector<cv::Point2d> ScanToPoints(const LaserScan& scan, const LaserMount& mount);

}  // namespace idog::nav
