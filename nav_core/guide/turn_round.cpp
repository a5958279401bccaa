#include "nav_core/guide/turn_round.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "nav_core/guide/free_space.hpp"
#include "nav_core/guide/user_room.hpp"

namespace idog::nav {
namespace {

constexpr double kStepRad = 10.0 * std::numbers::pi / 180.0;
// The grid's cells and the step between the poses looked at: room counted a little short.
constexpr double kSlackM = 0.03;
// The arcs to room: every kApproachStepM up to kApproachSteps of them, at these curvatures
// (1/m, + = left; 2.5: a 0.4 m radius), looked at every kArcSampleM.
constexpr double kApproachStepM = 0.2;
constexpr int kApproachSteps = 8;
constexpr double kApproachCurvatures[] = {0, 0.5, -0.5, 1, -1, 1.5, -1.5, 2, -2, 2.5, -2.5};
constexpr double kArcSampleM = 0.05;

// The robot's pose turned by `angle` (+ = left) round `centre` (odometry frame) from `start`.
Pose2d Rotated(const Pose2d& start, cv::Point2d centre, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  const cv::Point2d r(start.x_m - centre.x, start.y_m - centre.y);
  return {centre.x + c * r.x - s * r.y, centre.y + s * r.x + c * r.y,
          WrapAngle(start.yaw_rad + angle)};
}

}  // namespace

Status TurnRoundOptions::Validate() const {
  if (!(speed_mps >= 0.05 && speed_mps <= 0.3))
    return Status::Error("turn round option 'speed_mps' must be 0.05 to 0.3 m/s");
  if (!(look_m >= 0 && look_m <= 20))
    return Status::Error("turn round option 'look_m' must be 0 to 20 m");
  if (!(look_speed_mps >= 0.05 && look_speed_mps <= 0.5))
    return Status::Error("turn round option 'look_speed_mps' must be 0.05 to 0.5 m/s");
  return Status::Ok();
}

bool TurnRoundRoom::Enough(const TurnRoundGeometry& g) const {
  return envelope_free && robot_m >= g.shape.side_margin_m &&
         user_m >= g.passing.min_clearance_m + kSlackM;
}

double AngleToTurn(double yaw_rad, double target_yaw_rad, bool left) {
  double a = std::fmod(target_yaw_rad - yaw_rad, 2 * std::numbers::pi);
  if (a < 0) a += 2 * std::numbers::pi;
  if (!left && a > 0) a = 2 * std::numbers::pi - a;
  return a;
}

TurnRoundRoom RoomAlong(const TurnRoundGeometry& g, const Pose2d& robot, const TurnRoundMove& move,
                        double turn_rad) {
  const LocalGrid& grid = *g.grid;
  const cv::Point2d centre = robot.ToWorld({0, move.centre_m});
  const double user_r = 0.5 * g.passing.user_width_m;
  const bool forward = std::abs(move.centre_m) > 1e-6;
  const int steps = std::max(1, static_cast<int>(std::ceil(turn_rad / kStepRad)));
  TurnRoundRoom room;
  for (int i = 0; i <= steps; ++i) {
    const double a = (move.left ? 1 : -1) * turn_rad * i / steps;
    const Pose2d p = Rotated(robot, centre, a);
    const cv::Point2d at(p.x_m, p.y_m);
    const cv::Point2d ahead(std::cos(p.yaw_rad), std::sin(p.yaw_rad));
    room.robot_m = std::min(room.robot_m, grid.Clearance(at) - g.shape.radius_m - kSlackM);
    room.user_m = std::min(room.user_m, grid.Clearance(UserBesidePlace(p, g.passing)) - user_r);
    // Moving forward round a circle, the envelope at the turn's speed must be free (its brake
    // would stop it half-way round); turned, at the guiding speed: the way on.
    const double need = i == steps ? g.turned_envelope_m : forward ? g.turning_envelope_m : 0;
    if (need > 0 && EnvelopeFreeAlong(grid, at, ahead, g.shape, need) + kEnvelopeStepM < need) {
      room.envelope_free = false;
    }
  }
  return room;
}

std::optional<TurnRoundMove> ChooseTurnRound(const TurnRoundGeometry& g, const Pose2d& robot,
                                             double target_yaw_rad) {
  const double side = g.passing.user_side >= 0 ? 1.0 : -1.0;
  const bool toward = side > 0;  // Toward the user: left when they are on the left.
  const TurnRoundMove moves[] = {{side * g.passing.user_beside_m, toward},
                                 {side * 0.5 * g.passing.user_beside_m, toward},
                                 {0, toward},
                                 {0, !toward}};
  for (const TurnRoundMove& m : moves) {
    const double turn = AngleToTurn(robot.yaw_rad, target_yaw_rad, m.left);
    if (RoomAlong(g, robot, m, turn).Enough(g)) return m;
  }
  return std::nullopt;
}

bool RoomToComeBeside(const TurnRoundGeometry& g, const Pose2d& robot) {
  const cv::Point2d from = robot.ToWorld({-g.passing.user_follow_m, 0});
  const cv::Point2d to = UserBesidePlace(robot, g.passing);
  const double user_r = 0.5 * g.passing.user_width_m;
  const int steps = std::max(1, static_cast<int>(std::ceil(cv::norm(to - from) / kArcSampleM)));
  for (int i = 0; i <= steps; ++i) {
    const cv::Point2d p = from + (to - from) * (static_cast<double>(i) / steps);
    if (g.grid->Clearance(p) - user_r < g.passing.min_clearance_m + kSlackM) return false;
  }
  return true;
}

std::optional<TurnRoundApproach> ApproachToTurnRound(const TurnRoundGeometry& g,
                                                     const Pose2d& robot, double target_yaw_rad,
                                                     bool user_behind) {
  const LocalGrid& grid = *g.grid;
  const double user_r = 0.5 * g.passing.user_width_m;
  // Where the robot or the user is nearer something than the least already, the arc must not
  // bring them nearer still.
  const cv::Point2d here(robot.x_m, robot.y_m);
  const double robot_needs =
      std::min(g.shape.side_margin_m, grid.Clearance(here) - g.shape.radius_m - kSlackM - kSlackM);
  const double user_needs =
      std::min(g.passing.min_clearance_m + kSlackM,
               grid.Clearance(UserBesidePlace(robot, g.passing)) - user_r - kSlackM);
  for (int n = 1; n <= kApproachSteps; ++n) {
    const double length = n * kApproachStepM;
    std::optional<TurnRoundApproach> best;
    for (const double k : kApproachCurvatures) {
      if (best && std::abs(k) >= std::abs(best->curvature_per_m)) continue;
      // Along the arc, every 5 cm: the robot, its envelope ahead and the user beside.
      bool clear = true;
      Pose2d p = robot;
      const int samples = static_cast<int>(std::ceil(length / kArcSampleM));
      for (int i = 1; i <= samples && clear; ++i) {
        p = AlongArc(robot, k, length * i / samples);
        const cv::Point2d at(p.x_m, p.y_m);
        const cv::Point2d ahead(std::cos(p.yaw_rad), std::sin(p.yaw_rad));
        clear =
            grid.Clearance(at) - g.shape.radius_m - kSlackM >= robot_needs &&
            (user_behind || grid.Clearance(UserBesidePlace(p, g.passing)) - user_r >= user_needs) &&
            EnvelopeFreeAlong(grid, at, ahead, g.shape, g.looking_envelope_m) + kEnvelopeStepM >=
                g.looking_envelope_m;
      }
      if (clear && (!user_behind || RoomToComeBeside(g, p)) &&
          ChooseTurnRound(g, p, target_yaw_rad)) {
        best = TurnRoundApproach{k, length};
      }
    }
    if (best) return best;
  }
  return std::nullopt;
}

}  // namespace idog::nav
