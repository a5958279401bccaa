// A way past in the laser's free space (nav_core/laser/local_grid.hpp), for where the way
// between the corridor's two fitted walls has none: a box at a crossroads with the side
// corridor's mouth open beside it, a thing in a niche's mouth, a hall's corner. Beyond the
// paper (section 3.4 only brakes and spins).
//
// A lattice in the corridor's frame at the robot, as a lane-change planner's: stations every
// `step_m` along the corridor's direction to `horizon_m`, places every `across_m` across it
// within `reach_m` of the robot, anywhere the grid is free (beyond the wall lines too). From
// one station to the next the robot may move across at most the steepest angle allowed. A
// place is possible when
//  - the robot's disc there is `clearance` from every thing and every person's sweep;
//  - the user's disc, where the handle holds them (beside and behind the robot), is
//    min_clearance_m (and a little) from everything, or, in single file, the robot's own path
//    leaves the user's wider disc that room as they follow along it;
//  - it has been seen free, this near ahead (`must_see_m`): what the laser has not seen is no
//    way on.
// The best path (dynamic programming over the stations: a path on a lattice that only goes
// forward is a shortest path in a layered graph) costs least: the distance from the line of
// travel, room short of a comfortable clearance for the robot and the user, moving across, and
// ending away from the line. The clearance asked for falls with the speed (clearance by speed):
// pass_clearance_m at the set speed, down to min_clearance_m at a crawl (the robot: its side
// margin at least, as wide as the safety envelope), the margin beyond the
// least being the distance the robot needs to stop in (the one stopping model), so the robot
// goes as fast as the room it finds lets it stop.
#pragma once

#include <optional>
#include <vector>

#include "nav_core/common/geometry.hpp"
#include "nav_core/common/status.hpp"
#include "nav_core/guide/passing.hpp"
#include "nav_core/laser/local_grid.hpp"
#include "nav_core/safety/stopping_model.hpp"

namespace idog::nav {

struct FreeSpaceOptions {
  double step_m = 0.2;      // Between stations along the corridor (1 place across: 14 degrees).
  double across_m = 0.05;   // Between places across it.
  double reach_m = 2.5;     // Farthest across, either side of the robot.
  double horizon_m = 4.0;   // Planned this far along.
  double must_see_m = 1.5;  // Places this near ahead must have been seen.
  double crawl_mps = 0.1;   // The speed at the least clearance.
  Status Validate() const;
};

struct FreeSpaceQuery {
  Pose2d pose;             // The robot, odometry frame.
  double heading_rad = 0;  // The corridor's direction relative to the robot (+ = left).
  double line_m = 0;       // The line of travel, across the corridor from the robot (+ = left).
  double tan_steepest = 0.58;  // The steepest the path may go across (tan of the angle).
  // Where the corridor's fitted walls leave the robot room, across from it (+ = left), when
  // seen: the way past ends between them, back in the corridor (a side corridor's mouth is a
  // place to pass in, not a way on: turning into it is the user's to ask for).
  std::optional<double> end_min_m, end_max_m;
};

struct FreeSpacePath {
  std::vector<double> across_m;  // Per station (i x step_m ahead), from the robot (+ = left).
  double clearance_m = 0;        // What the robot keeps from everything along it.
  double speed_limit_mps = 0;    // The fastest at that clearance.
  bool single_file = false;      // The user follows behind the robot along its path.
  // Where the path leaves the line of travel most within the next two metres, from the line.
  double farthest_from_line_m = 0;
  // Across, at `ahead_m` along it, from the robot.
  double AcrossAt(double ahead_m, double step_m) const;
};

// The fastest speed at which `clearance_m` is enough (clearance by speed).
double SpeedForClearance(double clearance_m, const PassingOptions& passing,
                         const FreeSpaceOptions& o, const StoppingModel& stopping,
                         double set_speed_mps);

// The safety envelope (the robot's width and side margins) is sampled along its middle as discs
// of its half width, from kEnvelopeFirstM ahead of the robot's centre every kEnvelopeStepM (less
// than the half width, so that the discs cover it): clear to one sample, it is clear to the
// next less a little.
inline constexpr double kEnvelopeFirstM = 0.2;
inline constexpr double kEnvelopeStepM = 0.2;

// How far ahead of `from` (odometry frame) along unit `direction` the envelope is clear, up to
// longest_m: the last sample clear before the first that meets something.
double EnvelopeFreeAlong(const LocalGrid& grid, cv::Point2d from, cv::Point2d direction,
                         const RobotShape& robot, double longest_m);

// The best path, with the user beside the robot where any leaves them room, else in single
// file; none when the robot cannot pass with min_clearance_m.
std::optional<FreeSpacePath> PlanInFreeSpace(const LocalGrid& grid, const FreeSpaceQuery& q,
                                             const RobotShape& robot, const PassingOptions& passing,
                                             const FreeSpaceOptions& o,
                                             const StoppingModel& stopping, double set_speed_mps);

}  // namespace idog::nav
