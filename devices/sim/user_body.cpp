#include "devices/sim/user_body.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "nav_core/common/geometry.hpp"

namespace idog::devices::sim {
namespace {

constexpr double kTrailStepM = 0.02;
constexpr double kTrailKeepM = 4.0;
// Following behind, the handle lets the user be at most this far round from straight behind.
constexpr double kHandleSwingRad = std::numbers::pi / 3;

}  // namespace

UserBody::UserBody(const UserModel& model, const RobotPose& robot, bool behind)
    : model_(model), position_(BesidePlace(model, robot)), single_file_(behind) {
  trail_.push_front({robot.x_m, robot.y_m});
  trail_yaw_ = robot.yaw_rad;
  if (behind) position_ = FollowPlace(robot);
}

cv::Point2d UserBody::BesidePlace(const UserModel& m, const RobotPose& r) {
  const double c = std::cos(r.yaw_rad), s = std::sin(r.yaw_rad);
  const double ax = -m.behind_m, ay = m.side * m.beside_m;  // Robot frame.
  return {r.x_m + c * ax - s * ay, r.y_m + s * ax + c * ay};
}

cv::Point2d UserBody::FollowPlace(const RobotPose& robot) const {
  // Back along the robot's path from where it is now; where the path is shorter than that (it
  // has just started), straight behind its last piece.
  double left = model_.follow_m;
  const cv::Point2d here(robot.x_m, robot.y_m);
  cv::Point2d at = here, place;
  bool found = false;
  for (const cv::Point2d& p : trail_) {
    const double d = cv::norm(p - at);
    if (d >= left && d > 0) {
      place = at + (p - at) * (left / d);
      found = true;
      break;
    }
    left -= d;
    at = p;
  }
  const double c = std::cos(robot.yaw_rad), s = std::sin(robot.yaw_rad);
  if (!found) place = at - cv::Point2d(c, s) * left;
  // The handle holds them behind the robot, not anywhere on its path: turned on the spot (round
  // to go back, say), it swings them round with it, to at most kHandleSwingRad off straight
  // behind, at their distance.
  const cv::Point2d rel = place - here;
  const double dist = cv::norm(rel);
  if (dist < 1e-9) return here - cv::Point2d(c, s) * model_.follow_m;
  const double off =
      nav::WrapAngle(std::atan2(rel.y, rel.x) - (robot.yaw_rad + std::numbers::pi));
  if (std::abs(off) <= kHandleSwingRad) return place;
  const double a = robot.yaw_rad + std::numbers::pi + std::copysign(kHandleSwingRad, off);
  return here + cv::Point2d(std::cos(a), std::sin(a)) * dist;
}

void UserBody::Step(double t_s, const RobotPose& robot, bool single_file_asked) {
  const double dt = started_ ? std::clamp(t_s - last_t_s_, 0.0, 1.0) : 0.0;
  started_ = true;
  last_t_s_ = t_s;
  const cv::Point2d here(robot.x_m, robot.y_m);
  if (std::abs(nav::WrapAngle(robot.yaw_rad - trail_yaw_)) > kHandleSwingRad) {
    // Turned on the spot: the way it came is no longer behind it; the user, swung round by the
    // handle, follows from here.
    trail_.assign(1, here);
    trail_yaw_ = robot.yaw_rad;
  }
  if (cv::norm(here - trail_.front()) >= kTrailStepM) {
    trail_.push_front(here);
    trail_yaw_ = robot.yaw_rad;
    double kept = 0;
    for (std::size_t i = 1; i < trail_.size(); ++i) {
      kept += cv::norm(trail_[i] - trail_[i - 1]);
      if (kept > kTrailKeepM) {
        trail_.resize(i + 1);
        break;
      }
    }
  }
  if (single_file_asked != asked_) {
    asked_ = single_file_asked;
    asked_at_s_ = t_s;
  }
  if (asked_ != single_file_ && t_s - asked_at_s_ >= model_.react_s) single_file_ = asked_;
  const cv::Point2d target = single_file_ ? FollowPlace(robot) : BesidePlace(model_, robot);
  const cv::Point2d to = target - position_;
  const double d = cv::norm(to), step = model_.walk_mps * dt;
  position_ = d <= step ? target : position_ + to * (step / d);
  const cv::Point2d away = position_ - here;
  const double apart = cv::norm(away), least = model_.robot_radius_m + model_.radius_m + 0.03;
  if (apart < least) {
    position_ = apart > 1e-9 ? here + away * (least / apart) : target;
  }
}

}  // namespace idog::devices::sim
