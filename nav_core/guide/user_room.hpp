// Room for the user's body beside the robot (beyond the paper, whose user is not in any plan: a
// guide dog's first duty is its handler's body). The user walks where the handle holds them: a
// disc user_width_m across, user_beside_m across from the robot's centre on user_side and
// user_behind_m back. The way past checks their disc against the fitted walls and what it
// passes; this checks it against everything the laser has seen stand still (jambs, pillars,
// a wall's irregular face, what the walls' fit smooths over) along the robot's next stretch,
// so that the user is asked to follow behind before their shoulder meets it, not after.
#pragma once

#include "nav_core/common/geometry.hpp"
#include "nav_core/guide/passing.hpp"
#include "nav_core/laser/local_grid.hpp"

namespace idog::nav {

struct UserRoom {
  double clearance_m = 1e9;  // From the user's body to the nearest thing standing still.
  double at_m = 0;           // How far along the robot's stretch that is.
};

// The robot's pose s metres along an arc of curvature k (1/m, + = to the left) from `start`.
Pose2d AlongArc(const Pose2d& start, double k, double s);

// The user's body beside the robot at `robot`: the centre of their disc (odometry frame).
cv::Point2d UserBesidePlace(const Pose2d& robot, const PassingOptions& o);

// The least room the user beside the robot has from what the grid holds standing still, as the
// robot goes `ahead_m` from `robot` along an arc of `curvature_per_m` (+ = to the left),
// looked at every 5 cm; room is looked for only out to `within_m` from the user's body (a
// room of `within_m` or more is reported as `within_m`).
UserRoom UserRoomAlong(const LocalGrid& grid, const Pose2d& robot, double curvature_per_m,
                       double ahead_m, const PassingOptions& o, double within_m);

}  // namespace idog::nav
