// A simulator scenario: the world, where the robot starts, the goal, and the few settings a
// scenario may change, read from a TOML file (config/scenarios/). Every error names the key
// and its line; unknown keys are errors; all errors are reported, not just the first.
//
//   name = "..."            duration_s = 60
//   [world]  kind = "corridor" | "sidewalk", width_m, length_m, wall_height_m, texture_seed,
//            lighting (0.05..2), setback_m (sidewalk: distance to the facades)
//   [world]  kind = "map", map = "FILE.yaml" (a ROS map_server occupancy map, relative to the
//            scenario file), wall_height_m, texture_seed, lighting: a floor plan, in its frame
//            (x east, y north, metres; heading counter-clockwise from +x, as ROS REP 103)
//   [start]  x_m, y_m (lateral offset, + left), heading_deg (+ = turned left)
//   [[obstacles]] x_m, y_m, and radius_m (a cylinder, e.g. a person) or size_m = [dx, dy]
//            (a box); optional height_m, vx_mps, vy_mps, shade (0..255)
//   [goal]   x_m (corridor, sidewalk: reached on passing it); map: x_m, y_m, radius_m
//            (reached when the robot's centre is within radius_m, default 0.5), or place =
//            "NAME" (a place of [localization] places, asked for at the start)
//   [camera] fps, hfov_deg, height_m, tilt_deg      [vision] method = "robust"|"paper", outdoor
//   [lidar]  mount_x_m, mount_y_m, mount_yaw_deg: where the laser really is on the robot
//   [control] set_speed_mps
//   [[presses]] t_s or at_x_m, at_y_m, within_m (presses at places in the order listed);
//            button ("main", "up", "down", "left", "right", "deadman"); gesture ("press",
//            "release", "clickN", "holdN")
//   Obstacles may also have walks_after_s (stands until then) and yields = true (a walker
//   who stops while the robot is in their way).
//   [odometry] x_m, y_m, heading_deg: where the base's odometry has its origin; and its errors:
//            scale (its distances, 0.9..1.1), turn_scale (its turns), slip_m (metres of random
//            error a metre run, as a random walk), turn_slip_deg (degrees a metre run), seed
//   [localization] (map worlds) start = "known" | "unknown" | "place:NAME", places = "FILE":
//            iDog is given the floor plan ([map] of its config) and finds itself on it
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "devices/sim/sim_camera.hpp"
#include "devices/sim/world.hpp"
#include "nav_core/common/geometry.hpp"
#include "nav_core/laser/laser_scan.hpp"

namespace idog::devices::sim {

// The user's hand on the handle, scripted: at t_s, on `button` ("main", "up", "down",
// "deadman"), a `gesture` as in the config: "press", "release", "clickN" or "holdN" (N 1..9).
// The simulator turns it into the button changes a hand would make and feeds them to the real
// handle module, whose gesture recogniser and command map decide what it means.
// Or where the user would give it (issue 13): when the robot's centre first comes within
// within_m of (at_x_m, at_y_m), after the presses at places listed before it.
struct ScriptedPress {
  double t_s = 0;
  std::string button = "main";
  std::string gesture = "click1";
  std::optional<cv::Point2d> at_m;
  double within_m = 1.0;
};

// How the simulated base's odometry errs, as a real one does: distances and turns off by a
// scale, and slip that grows as a random walk with the distance run.
struct OdometryErrors {
  double scale = 1.0;
  double turn_scale = 1.0;
  double slip_m = 0;         // Standard deviation after 1 m run (sqrt of the distance beyond).
  double turn_slip_deg = 0;  // Of the heading, after 1 m run.
  std::uint64_t seed = 1;
  bool any() const { return scale != 1 || turn_scale != 1 || slip_m > 0 || turn_slip_deg > 0; }
};

struct Scenario {
  std::string name;
  double duration_s = 60;
  World world;
  RobotPose start;
  std::optional<double> goal_x_m;
  std::optional<cv::Point2d> goal_xy_m;  // Map worlds: the goal's place and radius.
  // Map worlds: a named place of the places file ([localization] places) as the goal, which
  // the user asks to be taken to at the start.
  std::optional<std::string> goal_place;
  double goal_radius_m = 0.5;
  CameraModel camera;
  double camera_fps = 10;
  nav::LaserMount lidar_mount;  // The simulated laser's place on the robot (the truth).
  std::string vision_method = "robust";
  bool outdoor = false;
  std::optional<double> set_speed_mps;
  std::vector<ScriptedPress> presses;  // In time order.
  // Where the simulated base's odometry has its origin, in the world's frame (a Create's
  // begins wherever it was switched on); none: the world's own frame. The guide sees only
  // odometry, so that what it does must not depend on this (issue 13).
  std::optional<RobotPose> odometry_origin;
  OdometryErrors odometry_errors;
  // Map worlds: the floor plan's YAML file as found (the world's map_file, from this file's
  // folder); and, when the scenario gives iDog the plan to find itself on, how it starts
  // ("known": at the start; "unknown"; "place:NAME") and the places file (found likewise).
  std::string map_path;
  std::optional<std::string> localization_start;
  std::string places_path;
};

// A pose in the world's frame as the simulated base's odometry reads it, and back: the
// simulated sensors and the run's figures take the world's pose from the base's reading.
RobotPose OdometryPose(const Scenario& s, const RobotPose& world);
RobotPose WorldPose(const Scenario& s, const RobotPose& odometry);

struct ScenarioLoad {
  std::optional<Scenario> scenario;
  std::vector<std::string> errors;  // "FILE:LINE: message", one per problem.
};

// A map world's `map` is read relative to the folder of `path` (ParseScenario: of
// `source_name`).
// A scenario file is a page of settings: anything larger is not one.
inline constexpr std::uintmax_t kMaxScenarioBytes = 1 << 20;
ScenarioLoad LoadScenario(const std::string& path);
// The scenario as a file ParseScenario reads back to the same scenario (numbers to the
// millimetre and the millisecond), with `comment` as its opening lines (a generated world
// saved to become a test). The camera, vision and control tables are written when they
// differ from the defaults.
std::string ScenarioToml(const Scenario& scenario, const std::string& comment = {});
ScenarioLoad ParseScenario(const std::string& toml_text, const std::string& source_name);

}  // namespace idog::devices::sim
