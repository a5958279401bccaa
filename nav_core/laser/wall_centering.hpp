// Lateral centering, beyond the paper (DESIGN.md): the paper's controller only makes the robot
// parallel to the corridor; iDog also keeps it near the middle. The walls are found in the laser
// returns as the two lines running alongside the robot: points beside it (|y| between
// min_side_m and max_side_m, x between -behind_m and ahead_m) are fitted, per side, by least
// squares with outliers (doorways, people) trimmed in two rounds.
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core/types.hpp>

namespace idog::nav {

struct WallCenteringOptions {
  double min_side_m = 0.15;  // Closer than this is not a wall but an obstacle.
  double max_side_m = 2.5;   // Farther than this is not this corridor's wall.
  double behind_m = 0.5;     // Window along x, metres from the robot's centre.
  double ahead_m = 2.5;
  int min_points = 12;             // Per side, for a wall to count.
  double max_residual_m = 0.05;    // RMS residual of a wall fit, metres.
  double max_wall_angle_deg = 35;  // Walls more oblique than this are not followed.
};

struct WallFit {
  double offset_m = 0;   // Signed distance of the wall at x = 0 (+ = left).
  double angle_rad = 0;  // Its direction relative to the robot's heading (+ = turning left).
  int points = 0;
  double rms_m = 0;
};

struct CorridorEstimate {
  std::optional<WallFit> left, right;
  // Where the corridor's middle is, relative to the robot: + = the middle is to the left.
  std::optional<double> centre_offset_m;
  // The corridor's direction relative to the robot's heading, from the walls (+ = to the left).
  std::optional<double> heading_rad;
  std::optional<double> width_m;
};

CorridorEstimate EstimateCorridor(const std::vector<cv::Point2d>& points_in_robot_frame,
                                  const WallCenteringOptions& options);

}  // namespace idog::nav
