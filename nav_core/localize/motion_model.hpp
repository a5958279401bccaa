// How the robot really moved, given what its odometry says: the odometry motion model
// (Thrun, Burgard and Fox, Probabilistic Robotics, table 5.6, as AMCL's "diff" model). A move
// from one odometry pose to the next is a turn, a straight run and a second turn; each part's
// error has a spread in proportion to the parts (wheels that slip, a scale that is off, a
// floor that is not flat). Pure: the random engine is the caller's.
#pragma once

#include <random>

#include "nav_core/common/geometry.hpp"
#include "nav_core/common/status.hpp"

namespace idog::nav {

struct MotionModelOptions {
  // The spread (standard deviation) of each part's error, in proportion to the parts. Each 0 to
  // 2; the defaults cover a Create's wheels on hard floors with some slip.
  double rot_per_rot = 0.15;      // Radians of turn error a radian turned.
  double rot_per_trans = 0.10;    // Radians of turn error a metre run.
  double trans_per_trans = 0.08;  // Metres of run error a metre run.
  double trans_per_rot = 0.03;    // Metres of run error a radian turned.
  Status Validate() const;
};

// The odometry's move from `odom_before` to `odom_after`, applied to `pose` with a random error
// drawn from the model (the poses in any frames: the move is taken in the robot's own frame).
Pose2d SampleOdometryMotion(const Pose2d& pose, const Pose2d& odom_before, const Pose2d& odom_after,
                            const MotionModelOptions& options, std::mt19937_64& rng);

// The same move with no error: `pose` moved as the odometry says.
Pose2d ApplyOdometry(const Pose2d& pose, const Pose2d& odom_before, const Pose2d& odom_after);

}  // namespace idog::nav
