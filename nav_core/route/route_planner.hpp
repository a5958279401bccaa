// The way to a place on the building's floor plan: a path over the plan's free floor from where
// iDog is to where the user asked to go, kept to the middle of corridors where it can be (a
// guide walks its user down the middle, not along a wall), and what the guide is to do along
// it: the turns (where the way changes direction, and to which side), and the arrival. The turns
// are asked of the guide's own turn machinery as a user's click would ask them; the straight
// stretches between them are the guide's line of travel, down the corridor it follows. Pure.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "nav_core/common/status.hpp"
#include "nav_core/localize/floor_plan.hpp"

namespace idog::nav {

struct RouteOptions {
  // The least room from the way's centre line to anything not free floor (a wall, unmapped
  // space): the robot's half width and a margin, metres (0.1 to 1). A way narrower than twice
  // this is no way.
  double clearance_m = 0.35;
  // Nearer a wall than prefer_m (metres, clearance_m to 3) a cell costs more, up to
  // 1 + centre_weight times a free cell's at clearance_m (0 to 20): the way keeps to the
  // middle of corridors up to prefer_m * 2 wide.
  double prefer_m = 1.0;
  double centre_weight = 4.0;
  // The way is straightened to within simplify_m (metres, 0.05 to 2) of the path; where its
  // direction then changes by at least turn_deg (20 to 170), there is a turn.
  double simplify_m = 0.5;
  double turn_deg = 40;
  Status Validate() const;
};

// One turn of the way: where its corner is, by how much and to which side it turns.
struct RouteTurn {
  cv::Point2d at_m;      // The corner, map frame.
  double along_m = 0;    // How far along the way from its start.
  double angle_rad = 0;  // + = to the left.
  bool left() const { return angle_rad > 0; }
};

struct Route {
  bool found = false;
  std::string why;                     // When not found: in words a person can act on.
  std::vector<cv::Point2d> path_m;     // Cell centres, start to goal, each beside the last.
  std::vector<cv::Point2d> corners_m;  // The straightened way: start, each corner, goal.
  std::vector<RouteTurn> turns;
  double length_m = 0;  // Along the path.
};

class RoutePlanner {
 public:
  // Options must have passed Validate().
  RoutePlanner(std::shared_ptr<const FloorPlan> plan, const RouteOptions& options);

  // The way from `from_m` to `to_m` (map frame): A* over the free cells with room, 8-connected,
  // each step costing its length times its cell's cost. An end not on such a cell is joined to
  // the nearest one within 1 m.
  Route Plan(cv::Point2d from_m, cv::Point2d to_m) const;

  // Metres from the cell holding p to the nearest cell that is not free floor.
  double RoomAt(cv::Point2d p) const;

 private:
  std::ptrdiff_t NearestWalkable(cv::Point2i cell) const;

  std::shared_ptr<const FloorPlan> plan_;
  RouteOptions options_;
  std::vector<float> room_m_;  // Per cell, row 0 = the bottom.
  std::vector<float> cost_;    // Per cell; 0 = not walkable.
};

// The path straightened (Douglas-Peucker to within tolerance_m) and its turns of at least
// turn_rad: the route's corners and turns from a path of points.
void StraightenAndTurns(const std::vector<cv::Point2d>& path, double tolerance_m, double turn_rad,
                        std::vector<cv::Point2d>& corners, std::vector<RouteTurn>& turns);

}  // namespace idog::nav
