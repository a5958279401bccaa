#include "nav_core/safety/safety_envelope.hpp"

#include <algorithm>
#include <cmath>

namespace idog::nav {

Status EnvelopeOptions::Validate() const {
  if (!(robot_radius_m > 0 && robot_radius_m < 2)) {
    return Status::Error("safety option 'robot_radius_m' must be between 0 and 2 m");
  }
  if (!(side_margin_m >= 0 && side_margin_m < 2)) {
    return Status::Error("safety option 'side_margin_m' must be 0 to 2 m");
  }
  if (!(front_clearance_m > 0 && front_clearance_m < 5)) {
    return Status::Error("safety option 'front_clearance_m' must be between 0 and 5 m");
  }
  if (!(reaction_time_s >= 0 && reaction_time_s < 5)) {
    return Status::Error("safety option 'reaction_time_s' must be 0 to 5 s");
  }
  if (!(decel_mps2 > 0 && decel_mps2 < 10)) {
    return Status::Error("safety option 'decel_mps2' must be between 0 and 10 m/s^2");
  }
  if (threshold_points < 0) return Status::Error("safety option 'threshold_points' must be >= 0");
  return Status::Ok();
}

double EnvelopeOptions::LengthM(double speed_mps) const {
  return robot_radius_m + front_clearance_m + Stopping().DistanceM(speed_mps);
}

EnvelopeReport EvaluateEnvelope(const std::vector<cv::Point2d>& points, double speed_mps,
                                const EnvelopeOptions& options) {
  EnvelopeReport r;
  r.length_m = options.LengthM(speed_mps);
  const double half = options.HalfWidthM();
  cv::Point2d sum(0, 0);
  for (const cv::Point2d& p : points) {
    if (p.x <= 0 || std::abs(p.y) > half) continue;
    r.nearest_m = std::min(r.nearest_m, p.x);
    if (p.x > r.length_m) continue;
    ++r.points_inside;
    sum += p;
  }
  if (r.points_inside > 0) r.centroid_in_robot_frame = sum / r.points_inside;
  r.occupied = r.points_inside > options.threshold_points;
  return r;
}

}  // namespace idog::nav
