// The user in the simulator: a person holding the handle, as a disc of their width. Beside the
// robot they walk where the handle holds them (on `side`, `beside_m` across from the robot's
// centre and `behind_m` back); told to follow in single file they fall in behind, walking where
// the robot walked (`follow_m` back along its path), and come back beside when told. A person
// takes a moment to do what they hear (`react_s`) and steps at most `walk_mps`: the swing of a
// turn on the spot and the move from beside to behind are walked, not jumped, and round the
// robot's body, not through it.
#pragma once

#include <deque>

#include <opencv2/core/types.hpp>

#include "devices/sim/sim_camera.hpp"

namespace idog::devices::sim {

struct UserModel {
  int side = -1;           // +1 left of the robot, -1 right.
  double radius_m = 0.25;  // Half the user's width.
  double beside_m = 0.45;  // From the robot's centre to theirs, across.
  double behind_m = 0.25;  // And back, beside it.
  double follow_m = 0.75;  // In single file: this far behind along the robot's path.
  double walk_mps = 1.5;   // Fastest step to keep their place.
  double react_s = 1.0;    // From being told to doing it.
  double robot_radius_m = 0.17;  // They walk round the robot, never through it.
};

class UserBody {
 public:
  // `behind`: they start behind the robot (there is no room beside it where it starts).
  UserBody(const UserModel& model, const RobotPose& robot, bool behind = false);

  // Moves the user to time t_s, the robot now at `robot`; `single_file_asked`: what the robot
  // asks of them now.
  void Step(double t_s, const RobotPose& robot, bool single_file_asked);

  cv::Point2d position() const { return position_; }
  bool single_file() const { return single_file_; }
  const UserModel& model() const { return model_; }

  // Where the handle holds the user beside the robot at `robot`.
  static cv::Point2d BesidePlace(const UserModel& model, const RobotPose& robot);

 private:
  cv::Point2d FollowPlace(const RobotPose& robot) const;

  UserModel model_;
  cv::Point2d position_;
  bool single_file_ = false;
  bool asked_ = false;
  double asked_at_s_ = 0;
  double last_t_s_ = 0;
  bool started_ = false;
  std::deque<cv::Point2d> trail_;  // The robot's centre, newest first, every kTrailStepM.
  double trail_yaw_ = 0;           // The robot's heading at the newest.
};

}  // namespace idog::devices::sim
