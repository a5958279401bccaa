#include "nav_core/localize/motion_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace idog::nav {
namespace {

struct Move {
  double rot1 = 0, trans = 0, rot2 = 0;
};

Move Decompose(const Pose2d& a, const Pose2d& b) {
  Move m;
  const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
  m.trans = std::hypot(dx, dy);
  // A turn on the spot has no direction of travel: it is all in the second turn.
  m.rot1 = m.trans < 0.01 ? 0.0 : WrapAngle(std::atan2(dy, dx) - a.yaw_rad);
  m.rot2 = WrapAngle(b.yaw_rad - a.yaw_rad - m.rot1);
  return m;
}

// A turn is as large as its smaller reading, forwards or backwards: a short step backwards is
// a run backwards, not a half turn and a run (AMCL reads it so too).
double TurnSize(double rot) {
  return std::min(std::abs(WrapAngle(rot)), std::abs(WrapAngle(rot - std::numbers::pi)));
}

}  // namespace

Status MotionModelOptions::Validate() const {
  for (const auto& [name, v] :
       {std::pair{"rot_per_rot", rot_per_rot}, std::pair{"rot_per_trans", rot_per_trans},
        std::pair{"trans_per_trans", trans_per_trans}, std::pair{"trans_per_rot", trans_per_rot}}) {
    if (!(v >= 0 && v <= 2)) return Status::Error(std::string(name) + " must be 0 to 2");
  }
  return Status::Ok();
}

Pose2d ApplyOdometry(const Pose2d& pose, const Pose2d& before, const Pose2d& after) {
  const Move m = Decompose(before, after);
  const double heading = pose.yaw_rad + m.rot1;
  return {pose.x_m + m.trans * std::cos(heading), pose.y_m + m.trans * std::sin(heading),
          WrapAngle(heading + m.rot2)};
}

Pose2d SampleOdometryMotion(const Pose2d& pose, const Pose2d& before, const Pose2d& after,
                            const MotionModelOptions& o, std::mt19937_64& rng) {
  const Move m = Decompose(before, after);
  const double r1 = TurnSize(m.rot1), r2 = TurnSize(m.rot2);
  std::normal_distribution<double> unit(0.0, 1.0);
  // Spreads in the variance form sqrt(a * x^2 + b * y^2), as AMCL's: each part's error grows
  // with both the turn and the run.
  const double sd_rot1 = std::sqrt(o.rot_per_rot * o.rot_per_rot * r1 * r1 +
                                   o.rot_per_trans * o.rot_per_trans * m.trans * m.trans);
  const double sd_trans = std::sqrt(o.trans_per_trans * o.trans_per_trans * m.trans * m.trans +
                                    o.trans_per_rot * o.trans_per_rot * (r1 * r1 + r2 * r2));
  const double sd_rot2 = std::sqrt(o.rot_per_rot * o.rot_per_rot * r2 * r2 +
                                   o.rot_per_trans * o.rot_per_trans * m.trans * m.trans);
  const double rot1 = m.rot1 - sd_rot1 * unit(rng);
  const double trans = m.trans - sd_trans * unit(rng);
  const double rot2 = m.rot2 - sd_rot2 * unit(rng);
  const double heading = pose.yaw_rad + rot1;
  return {pose.x_m + trans * std::cos(heading), pose.y_m + trans * std::sin(heading),
          WrapAngle(heading + rot2)};
}

}  // namespace idog::nav
