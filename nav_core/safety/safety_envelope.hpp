// The safety envelope of the paper (section 3.3): a rectangle in front of the robot, in the robot
// frame (x forward from the robot's centre, y left, metres). Its width is the robot's plus a
// margin on each side; its length grows with speed so that the robot can always stop inside
// it: a fixed clearance, plus the distance covered during the reaction time, plus the braking
// distance v^2 / (2 a). When more than `threshold_points` laser returns lie inside, the laser
// overrides vision (paper 3.4), steering away from their centroid.
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core/types.hpp>

#include "nav_core/common/status.hpp"
#include "nav_core/safety/stopping_model.hpp"

namespace idog::nav {

struct EnvelopeOptions {
  double robot_radius_m = 0.17;     // iRobot Create: 0.33 m across. > 0.
  double side_margin_m = 0.12;      // Added on each side, >= 0.
  double front_clearance_m = 0.35;  // Length at standstill, from the robot's front, > 0.
  double reaction_time_s = 0.3;     // Control period plus sensor latency, >= 0.
  double decel_mps2 = 0.5;          // Braking deceleration assumed, > 0 (DESIGN: 0.5 m/s^2).
  int threshold_points = 3;         // More than this many returns inside = occupied, >= 0.

  Status Validate() const;
  double HalfWidthM() const { return robot_radius_m + side_margin_m; }
  // The one stopping model (stopping_model.hpp): the envelope's, the planner's and the
  // supervisor's.
  StoppingModel Stopping() const { return {reaction_time_s, decel_mps2}; }
  // Envelope length from the robot's centre at a forward speed, metres.
  double LengthM(double speed_mps) const;
};

struct EnvelopeReport {
  int points_inside = 0;
  bool occupied = false;
  std::optional<cv::Point2d> centroid_in_robot_frame;  // Of the points inside.
  double nearest_m = 1e9;  // Closest return ahead within the half width, metres from centre.
  double length_m = 0;     // The envelope's length used.
};

EnvelopeReport EvaluateEnvelope(const std::vector<cv::Point2d>& points_in_robot_frame,
                                double speed_mps, const EnvelopeOptions& options);

}  // namespace idog::nav
