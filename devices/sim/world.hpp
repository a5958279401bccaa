// The simulated world: a straight corridor or sidewalk running along +x from x = 0 to
// length_m, centred on y = 0 (y to the left, z up, metres), or a floor plan (an occupancy map,
// in its own frame: x east, y north), with static and moving obstacles. Everything that varies
// (door positions, textures) follows from texture_seed.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "devices/sim/occupancy_map.hpp"

namespace idog::devices::sim {

enum class WorldKind { kCorridor, kSidewalk, kMap };

struct Obstacle {
  enum class Shape { kCylinder, kBox };
  Shape shape = Shape::kCylinder;
  cv::Point2d centre_m;          // At time 0.
  double radius_m = 0.25;        // Cylinders (a person: 0.25).
  cv::Point2d size_m{0.4, 0.4};  // Boxes: extent along x and y.
  double height_m = 1.7;
  cv::Point2d velocity_mps{0, 0};
  int shade = 70;  // Grey level 0..255.
  // A walker stands still until then, and then walks (someone stepping out of a door).
  double walks_after_s = 0;
  // A walker who stops while the robot is in their way, as people do (World::Yield); without,
  // they walk on regardless (issue 12's "does not step aside").
  bool yields = false;
  double held_s = 0;     // How long a yielding walker has stood so far (state of the run).
  double waiting_s = 0;  // How long they have been held this time.
  double aside_m = 0;    // How far they have stepped aside (across the corridor, + = left).

  // Where it is at time t. With a walker who has yielded, valid from the last World::Yield on
  // (the simulation's present), which is when every sensor asks.
  cv::Point2d CentreAt(double t_s) const {
    return centre_m + velocity_mps * std::max(0.0, t_s - walks_after_s - held_s) +
           cv::Point2d(0, aside_m);
  }
  bool Moves() const { return velocity_mps.x != 0 || velocity_mps.y != 0; }
  // The radius of a circle round the centre that holds the whole obstacle.
  double BoundingRadius() const;
  // Distance from point p to the obstacle's surface at time t (negative inside), metres.
  double SurfaceDistance(cv::Point2d p, double t_s) const;
  // Where the ray origin + s * direction (in the ground plane; direction need not be unit)
  // first enters the obstacle centred at `centre`: the ray parameter s > 0, or nullopt.
  std::optional<double> RayEntry(cv::Point2d centre, cv::Point2d origin,
                                 cv::Point2d direction) const;
};

struct Door {
  double x_m;  // Start along the corridor.
  double width_m;
  bool left;  // On the left wall (y > 0).
};

// An obstacle a sensor may see, and where its centre is at the time asked.
struct VisibleObstacle {
  const Obstacle* obstacle;
  cv::Point2d centre_m;
};

// A scenario holds at most this many obstacles (a bound on the work per frame and scan).
inline constexpr std::size_t kMaxObstacles = 2000;

struct World {
  WorldKind kind = WorldKind::kCorridor;
  double width_m = 2.4;  // Between the walls, or the sidewalk's width.
  double length_m = 40.0;
  double wall_height_m = 2.6;  // Corridor ceiling height.
  double setback_m = 4.0;      // Sidewalk: distance from its edge to the building facades.
  double lighting = 1.0;       // 1 = well lit, 0.3 = dim.
  std::uint64_t texture_seed = 1;
  std::vector<Obstacle> obstacles;
  std::vector<Door> doors;  // Filled by Build().
  // kMap: the floor plan (free cells are floor, the rest walls wall_height_m high), and the
  // file it came from as the scenario names it.
  std::shared_ptr<const OccupancyGrid> map;
  std::string map_file;
  // The user holding the handle (the simulator's UserBody, moved every step), seen by the
  // laser as the real one sees its user: an upright cylinder of their width. Not in any
  // clearance: it is the user, not something in their way. Unset: no one at the handle.
  // `laser_sees_user` (the scenario's [world] key) sets it. Not yet the default: seen, the
  // user hides the near jamb of an opening on their side (100-120 degrees), and four of the
  // junction and floor-plan runs then misread a corridor's end.
  bool laser_sees_user = false;
  struct Body {
    cv::Point2d centre_m;
    double radius_m = 0.25;
  };
  std::optional<Body> user;

  // Places doors along the walls from the seed. Call after setting the fields.
  void Build();
  // Nearest distance from a robot disc (centre p, radius r) to any wall or obstacle surface at
  // time t; negative = overlap. `obstacles_only` leaves the walls out.
  double Clearance(cv::Point2d p, double radius_m, double t_s, bool obstacles_only) const;
  // The obstacles that can be within range_m of p at time t_s, and, when `facing` is given (a
  // direction), not wholly behind p: the only ones a sensor at p can hit. One pass over the
  // list, so that a sensor's rays each test a few obstacles, not all of them.
  std::vector<VisibleObstacle> ObstaclesNear(cv::Point2d p, double range_m, double t_s,
                                             std::optional<cv::Point2d> facing = {}) const;
  // Walkers who yield and would come within gap_m of the robot's disc (centre p, radius r)
  // in their next second of walking, nearer than they are now, stand still for this step of
  // dt_s at time t_s; held for more than 2 s, they step aside, away from the robot, at
  // 0.4 m/s as far as the walls let them, as people do when someone is waiting for them too.
  // Call once per step, before the sensors look.
  void Yield(cv::Point2d p, double radius_m, double t_s, double dt_s, double gap_m = 0.4);
  // Distance from a robot disc (centre p, radius r) to the walls or facades; negative = overlap.
  double WallClearance(cv::Point2d p, double radius_m) const;
  // Half the distance between the surfaces the laser sees at the sides: walls for a corridor,
  // facades for a sidewalk (not used for a map).
  double SideWallY() const {
    return kind == WorldKind::kCorridor ? width_m / 2 : width_m / 2 + setback_m;
  }
};

}  // namespace idog::devices::sim
