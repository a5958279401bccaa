#include "devices/sim/sim_base.hpp"

#include <algorithm>
#include <cmath>

namespace idog::devices::sim {

void SimBase::Step(const World& world, double t_s, double dt_s) {
  const nav::BodyVelocity want = nav::ToBodyVelocity(command_);
  const double half = nav::kWheelBaseM / 2;
  const double want_r = std::clamp(want.forward_mps + want.yaw_rate_rps * half, -0.5, 0.5);
  const double want_l = std::clamp(want.forward_mps - want.yaw_rate_rps * half, -0.5, 0.5);
  const double step = model_.wheel_accel_mps2 * dt_s;
  right_ = std::clamp(want_r, right_ - step, right_ + step);
  left_ = std::clamp(want_l, left_ - step, left_ + step);
  const double v = (right_ + left_) / 2, w = (right_ - left_) / nav::kWheelBaseM;

  RobotPose next = pose_;
  next.yaw_rad += w * dt_s;
  next.yaw_rad = std::remainder(next.yaw_rad, 2 * 3.14159265358979323846);
  const double mid = pose_.yaw_rad + 0.5 * w * dt_s;
  next.x_m += v * std::cos(mid) * dt_s;
  next.y_m += v * std::sin(mid) * dt_s;
  const double now_clear = world.Clearance({pose_.x_m, pose_.y_m}, model_.radius_m, t_s, false);
  const double next_clear = world.Clearance({next.x_m, next.y_m}, model_.radius_m, t_s, false);
  // Contact: the bumper closes, and the robot may turn but not push further in.
  bumper_ = next_clear <= 0.0 || now_clear <= 0.0;
  if (next_clear <= 0.0 && next_clear < now_clear) {
    next.x_m = pose_.x_m;
    next.y_m = pose_.y_m;
  }
  pose_ = next;
}

}  // namespace idog::devices::sim
