// nav_core's one vocabulary for where things are: the robot's pose in the odometry frame, and
// angles. Every part uses these (STYLE.md: one Pose2d, one angle wrap).
#pragma once

#include <cmath>
#include <numbers>

#include <opencv2/core/types.hpp>

namespace idog::nav {

// An angle brought into [-pi, pi] (the same angle, the shortest way round).
inline double WrapAngle(double rad) { return std::remainder(rad, 2 * std::numbers::pi); }
inline constexpr double DegToRad(double deg) { return deg * std::numbers::pi / 180.0; }
inline constexpr double RadToDeg(double rad) { return rad * 180.0 / std::numbers::pi; }

// The robot's pose in the odometry frame (x, y metres; yaw radians, counter-clockwise). The
// robot frame: x forward, y to the left.
struct Pose2d {
  double x_m = 0, y_m = 0, yaw_rad = 0;
  cv::Point2d ToWorld(cv::Point2d robot_frame) const {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return {x_m + c * robot_frame.x - s * robot_frame.y, y_m + s * robot_frame.x + c * robot_frame.y};
  }
  cv::Point2d ToRobot(cv::Point2d world) const {
    return VectorToRobot({world.x - x_m, world.y - y_m});
  }
  cv::Point2d VectorToRobot(cv::Point2d world_vector) const {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return {c * world_vector.x + s * world_vector.y, -s * world_vector.x + c * world_vector.y};
  }
};

}  // namespace idog::nav
