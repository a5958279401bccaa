// A simulated iRobot Create: differential drive obeying the Open Interface Drive and Drive
// Direct semantics (nav::ToBodyVelocity), wheel speeds limited to 500 mm/s and their change to
// `wheel_accel_mps2`, and a front bumper that closes on contact with a wall or an obstacle; the
// robot does not move into what it touches.
#pragma once

#include "devices/sim/sim_camera.hpp"
#include "devices/sim/world.hpp"
#include "nav_core/common/drive_command.hpp"

namespace idog::devices::sim {

struct BaseModel {
  double radius_m = 0.17;
  double wheel_accel_mps2 = 1.5;  // How fast the wheels reach the commanded speed.
};

class SimBase {
 public:
  SimBase(const BaseModel& model, const RobotPose& start) : model_(model), pose_(start) {}

  void Command(const nav::DriveCommand& command) { command_ = command; }
  // Advances by dt seconds in the world at time t.
  void Step(const World& world, double t_s, double dt_s);

  const RobotPose& pose() const { return pose_; }
  bool bumper() const { return bumper_; }
  double forward_mps() const { return (right_ + left_) / 2; }
  const BaseModel& model() const { return model_; }

 private:
  BaseModel model_;
  RobotPose pose_;
  nav::DriveCommand command_;
  double right_ = 0, left_ = 0;  // Wheel speeds, m/s.
  bool bumper_ = false;
};

}  // namespace idog::devices::sim
