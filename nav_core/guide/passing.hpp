// Getting past what is in the way (beyond the paper, whose only answer to an obstacle
// is to brake and spin away from it, section 3.4). As a guide dog does: keep the line of travel,
// take the user around what is in the way with room to spare, come back to the line, wait when
// there is no room, and call the way blocked only when no way past has been found for a while.
//
// The user's body is planned for too: a disc user_width_m across, user_beside_m across from the
// robot's centre on user_side and user_behind_m back. A way past must leave it
// min_clearance_m from walls and obstacles (a little more, for the step's jitter); where no
// way does, the way past is for the robot alone and the user follows behind it (single file).
//
// Everything is worked out in the corridor's frame at the robot: x along the corridor's
// direction (the heading the controller steers by), y across it (+ = left), the robot at the
// origin. The laser's returns are split into walls (within `wall_band_m` of a fitted wall, or
// beyond it: a doorway) and obstacles. Each lateral position y the robot could take (every
// `resolution_m` between the walls, or within `max_offset_m` of the line where no wall is seen)
// is a candidate way past:
//  - it is possible when the robot there is at least `pass_clearance_m` from every obstacle in the
//    stretch ahead (from just behind it to `lookahead_m`, and farther for people coming toward
//    it), its side margin from the walls, and the robot can get there before what lies in
//    between (each lane crossed on the way is free farther than it takes to reach it at
//    `max_pass_deg` to the corridor);
//  - of the possible ones, the one chosen costs least: the distance from the line of travel, the
//    user's room (`user_width_m` on the `user_side`, free of obstacles, and of walls as far as the
//    line itself allows) weighed heavily, a little for changing one's mind, and, when someone
//    comes toward the robot, for passing them on the side other than `keep_side`.
// No possible way is "no gap": the robot holds its lane and the speed limit stops it short of
// what is ahead; after `blocked_after_s` of no gap the way is blocked.
//
// The speed limit (the CaBot form): the robot may go at v only while it can stop within the
// clearance it has (the one stopping model, nav_core/safety/stopping_model.hpp), for the free
// distance along its own path ahead and for the nearest person near it.
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core/types.hpp>

#include "nav_core/common/status.hpp"
#include "nav_core/laser/people_tracker.hpp"
#include "nav_core/laser/wall_centering.hpp"
#include "nav_core/safety/safety_envelope.hpp"
#include "nav_core/safety/stopping_model.hpp"

namespace idog::nav {

class LocalGrid;
struct FreeSpaceOptions;

// Passing, the controller steers for the place across chosen, atan(target_m / this) from the
// corridor's direction.
inline constexpr double kPassSteerLookaheadM = 0.6;

struct PassingOptions {
  int user_side = -1;         // The side the user walks on: +1 left, -1 right (default).
  double user_width_m = 0.5;  // The user's width: their body is a disc this wide.
  // The handle's geometry: from the robot's centre to the user's, across (on user_side) and
  // back, as they walk beside it.
  double user_beside_m = 0.45;
  double user_behind_m = 0.25;
  // In single file, the user's centre is this far behind the robot's, along its path.
  double user_follow_m = 0.75;
  int keep_side = -1;             // The side to keep to when someone comes toward the robot.
  double pass_clearance_m = 0.3;  // From the robot to what it passes, at least.
  // The least room kept around the user's body, beside the robot or behind it.
  double min_clearance_m = 0.1;
  double blocked_after_s = 5.0;  // No way past for this long: blocked.
  double lookahead_m = 4.0;      // Obstacles this far ahead are planned around.
  double max_pass_deg = 30.0;    // Steepest angle to the corridor while passing.
  double max_dodge_deg = 50.0;   // Steepest, getting out of the way of someone coming.
  double max_offset_m = 0.8;     // Farthest from the line where no wall bounds the way.
  double resolution_m = 0.02;    // Between candidate lateral positions.
  double wall_band_m = 0.08;     // Returns this close to a fitted wall are the wall.
  // A place to pass from is this much farther from a wall than the side margin: arriving
  // there a little turned (13 degrees), the envelope ahead must stay clear of the wall, or
  // it stops the robot and spins it in the gap.
  double wall_standoff_m = 0.15;
  double stop_margin_m = 0.15;  // Where it stops short of what it cannot pass, beyond the
                                // envelope's standstill length.
  // A narrow way: held standing with no way past at pass_clearance_m, a way past what stands
  // still at this clearance (people keep pass_clearance_m) is taken at narrow_speed_mps at
  // most, and holds while under way (a passage between a wall's end and a wall, too narrow
  // for the user beside: they follow behind). At pass_clearance_m or more: never.
  double narrow_clearance_m = 0.25;
  double narrow_speed_mps = 0.2;
  Status Validate() const;
};

// The robot's shape and margins, from the safety envelope.
struct RobotShape {
  double radius_m = 0.17;
  double side_margin_m = 0.12;
  double front_clearance_m = 0.35;
};
inline RobotShape ShapeOf(const EnvelopeOptions& e) {
  return {e.robot_radius_m, e.side_margin_m, e.front_clearance_m};
}
// How far ahead of its centre the robot stops short of what stands across its lane: its front,
// the envelope's length at standstill and stop_margin_m.
inline double StopShortM(const RobotShape& r, const PassingOptions& o) {
  return r.radius_m + r.front_clearance_m + o.stop_margin_m;
}

struct PassInputs {
  const std::vector<cv::Point2d>* points = nullptr;  // Robot frame.
  const std::vector<bool>* walls = nullptr;          // Per point: a wall's (WallReturns).
  // Per point: the index of its track among `tracks`, or -1.
  const std::vector<int>* owners = nullptr;
  const std::vector<Track>* tracks = nullptr;
  const std::vector<bool>* moving = nullptr;  // Per track: a moving one (a person walking).
  Pose2d pose;                                // For the tracks' velocities.
  CorridorEstimate corridor;
  double heading_rad = 0;  // The corridor's direction relative to the robot (+ = left).
  double line_m = 0;       // Where the line of travel is, across the corridor (+ = left).
  double speed_mps = 0;    // The robot's forward speed now.
  std::optional<double> previous_target_from_line_m;  // The last choice, from the line.
  // The last choice was a narrow way, or past what is near first (PassPlan): either holds
  // while under way, as when it was found standing.
  bool narrow_going = false;
  bool one_at_a_time_going = false;
  bool free_space_going = false;  // The last choice was a way in the free space.
  // A way in the free space may be looked for this time (the controller spaces out the looks
  // that find none, while the robot stands or barely moves: the world is the same).
  bool free_space_allowed = true;
  // The laser's free space (nav_core/laser/local_grid.hpp), when kept: where the way between
  // the walls has none, a way is looked for in it (free_space.hpp), beyond the wall lines too.
  const LocalGrid* grid = nullptr;
  const FreeSpaceOptions* free_space = nullptr;
  StoppingModel stopping;
  double set_speed_mps = 0.35;
};

enum class PassSide { kNone, kObstacleLeft, kObstacleRight };

struct PassPlan {
  bool gap = true;                  // A way past exists (also when nothing is in the way).
  double target_m = 0;              // Where to be across the corridor, from the robot (+ = left).
  double from_line_m = 0;           // The same, from the line of travel.
  PassSide side = PassSide::kNone;  // Where what is passed lies, when passing.
  bool blocker_moving = false;      // With no gap: what is in the way is a person walking.
  double free_ahead_m = 1e9;        // Free distance along its own lane, from its centre.
  double nearest_person_m = 1e9;    // From its surface to the nearest moving return ahead.
  int obstacle_points = 0;          // Returns in the stretch planned over that are not walls.
  bool oncoming = false;            // Someone is coming toward the robot: dodge angles apply.
  // Dodge angles apply: someone is coming, or it starts from standing (it turns on the spot
  // first, so it can leave at a steeper angle).
  bool steep = false;
  // The way past is a narrow one (narrow_clearance_m from what stands still): slowly.
  bool narrow = false;
  bool one_at_a_time = false;  // Past what is near first (held standing, a slalom).
  // No way past leaves room for the user beside the robot; this one is for the robot with the
  // user following behind it (the user's body is then where the robot's was).
  bool single_file = false;
  // The fitted walls, from the robot's centre across the corridor (+ = left), where seen.
  std::optional<double> left_wall_m, right_wall_m;
  // The way past was found in the laser's free space (the walls' band had none): it may go
  // beyond the wall lines, at the speed its clearance allows (left_wall_m and right_wall_m are
  // then not set: the way keeps the envelope clear of them itself).
  bool free_space = false;
  bool free_space_looked = false;  // A way in the free space was looked for.
  double clearance_speed_mps = 1e9;
};

// Which returns are the corridor's walls: within band_m of a fitted wall, or beyond it (an open
// door, a side corridor).
std::vector<bool> WallReturns(const std::vector<cv::Point2d>& points,
                              const CorridorEstimate& corridor, double band_m);

// Where the line of travel lies from the corridor's middle (+ = left) in a corridor width_m
// wide: the middle, or, where the user beside the robot would come within min_clearance_m
// (and a little) of their wall, as far toward the other wall as it takes, when the robot's own
// side margin allows that (else the middle: too narrow for the two side by side, single file).
// A guide dog walks off the middle in a narrow corridor so that its handler has room.
double UserRoomShift(double width_m, const RobotShape& robot, const PassingOptions& o);

// The gap choice, one scan: pure.
PassPlan ChooseWayPast(const PassInputs& in, const RobotShape& robot, const PassingOptions& o);

// The speed limit a plan sets: from the free distance ahead in the robot's lane, short of the
// envelope's standstill length and the stop margin, and from the nearest person, by the
// envelope's own stopping model (so that the planner slows where the envelope would brake).
double PlanSpeedLimit(const PassPlan& plan, const RobotShape& robot, const PassingOptions& o,
                      const StoppingModel& stopping);

}  // namespace idog::nav
