// Turning round with the user beside (beyond the paper, whose robot turns with no one
// holding it). A guide dog asked to go back turns toward its handler and walks round them: the
// handler turns where they stand. iDog does the same where there is room: it drives a half
// circle whose centre is the user's place across from it (user_beside_m on user_side), so the
// handle, held user_behind_m back, swings the user round a circle of that radius, a step or two
// on the spot. Where that has no room it tries tighter circles, down to a turn on the spot, each
// way round (on the spot the user walks round the robot at arm's length). A way round is taken
// only if, all along it (looked at every 10 degrees):
//  - the robot's disc keeps its side margin from everything the laser has seen stand still, and
//    every person's sweep (LocalGrid::Clearance);
//  - the user's disc keeps min_clearance_m and a little;
//  - moving forward (a circle, not the spot), the safety envelope ahead of the robot at the
//    turn's speed is free, so that the envelope's brake does not stop it half-way round;
//  - turned, the envelope at a standstill is free: it does not end facing something it would at
//    once spin away from.
// Where no way round has room, the controller goes on looking (ApproachToTurnRound gives a short
// arc to where a way round has it) and never sweeps the user into a wall.
#pragma once

#include <optional>

#include "nav_core/common/geometry.hpp"
#include "nav_core/common/status.hpp"
#include "nav_core/guide/passing.hpp"
#include "nav_core/laser/local_grid.hpp"

namespace idog::nav {

inline constexpr double kTurnRoundLookM = 10.0;

struct TurnRoundOptions {
  double speed_mps = 0.15;  // Forward speed along a circle (the user steps round at a walk).
  // Looked for this far along the corridor at most, then "no room to turn round here" (CSAIL's
  // 1.45 m corridor south of its first junction has room 5.6 m on, where a side way opens).
  double look_m = kTurnRoundLookM;
  double look_speed_mps = 0.2;  // The speed while looking, and moving across for the room.
  Status Validate() const;
};

// What a way round is looked at with: the grid, the robot and the user, and the safety
// envelope's length at the turn's speed, at the looking speed, and at the guiding speed (once
// turned round it must be free that far: the way on, not something to stop short of at once).
struct TurnRoundGeometry {
  const LocalGrid* grid = nullptr;
  RobotShape shape;
  PassingOptions passing;
  double turning_envelope_m = 0;
  double looking_envelope_m = 0;
  double turned_envelope_m = 0;
};

// One way round: its centre across from the robot's centre (robot frame, + = left; 0 = on the
// spot), and which way.
struct TurnRoundMove {
  double centre_m = 0;
  bool left = true;
};

// The least room along a way round.
struct TurnRoundRoom {
  double robot_m = 1e9;  // From the robot's disc to the nearest thing.
  double user_m = 1e9;   // From the user's disc.
  bool envelope_free = true;
  bool Enough(const TurnRoundGeometry& g) const;
};

// The angle still to turn from `yaw_rad` to `target_yaw_rad` going left (or right), in
// [0, 2 pi).
double AngleToTurn(double yaw_rad, double target_yaw_rad, bool left);

// The room along `move` from `robot` (odometry frame) for `turn_rad` (>= 0) of turn.
TurnRoundRoom RoomAlong(const TurnRoundGeometry& g, const Pose2d& robot, const TurnRoundMove& move,
                        double turn_rad);

// The first way round with enough room from `robot` to face `target_yaw_rad`, best first:
// round the user, half as wide, on the spot toward the user's side, on the spot away from it.
std::optional<TurnRoundMove> ChooseTurnRound(const TurnRoundGeometry& g, const Pose2d& robot,
                                             double target_yaw_rad);

// Whether the user, following in single file (user_follow_m behind), has room to come beside
// the robot at `robot`: their way from behind to beside, in a straight line.
bool RoomToComeBeside(const TurnRoundGeometry& g, const Pose2d& robot);

// A short arc forward to where a way round has room (into a junction's mouth beside, across
// the corridor, away from the wall at the user's shoulder), itself with room for the robot, its
// envelope at the looking speed and the user beside all along (or no less than they have now;
// in single file, `user_behind`, they walk where the robot went, and come beside at its end):
// the shortest, then the straightest. None where no arc within 1.6 m reaches room.
struct TurnRoundApproach {
  double curvature_per_m = 0;  // + = to the left.
  double length_m = 0;
};
std::optional<TurnRoundApproach> ApproachToTurnRound(const TurnRoundGeometry& g,
                                                     const Pose2d& robot, double target_yaw_rad,
                                                     bool user_behind);

}  // namespace idog::nav
