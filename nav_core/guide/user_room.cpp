#include "nav_core/guide/user_room.hpp"

#include <algorithm>
#include <cmath>

namespace idog::nav {
namespace {

constexpr double kStepM = 0.05;

}  // namespace

// The robot's pose s metres along an arc of curvature k from `start`.
Pose2d AlongArc(const Pose2d& start, double k, double s) {
  cv::Point2d local(s, 0);
  if (std::abs(k) > 1e-6) local = {std::sin(k * s) / k, (1 - std::cos(k * s)) / k};
  const cv::Point2d at = start.ToWorld(local);
  return {at.x, at.y, WrapAngle(start.yaw_rad + k * s)};
}

cv::Point2d UserBesidePlace(const Pose2d& robot, const PassingOptions& o) {
  return robot.ToWorld({-o.user_behind_m, o.user_side * o.user_beside_m});
}

UserRoom UserRoomAlong(const LocalGrid& grid, const Pose2d& robot, double curvature_per_m,
                       double ahead_m, const PassingOptions& o, double within_m) {
  const double radius = 0.5 * o.user_width_m;
  UserRoom room{within_m, 0};
  const int steps = static_cast<int>(std::ceil(std::max(ahead_m, 0.0) / kStepM));
  for (int i = 0; i <= steps; ++i) {
    const double s = std::min(i * kStepM, std::max(ahead_m, 0.0));
    const cv::Point2d user = UserBesidePlace(AlongArc(robot, curvature_per_m, s), o);
    const double clear = grid.MarkedClearance(user, radius + within_m) - radius;
    if (clear < room.clearance_m) room = {clear, s};
  }
  return room;
}

}  // namespace idog::nav
