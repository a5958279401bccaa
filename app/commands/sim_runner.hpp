// `idog sim`: the shipped program in the simulated world, in virtual time (issue 11). The very
// modules of `idog run` (vision, laser, controller with the supervisor, robot; the handle when
// the scenario scripts presses) run on one io_context with one bus and the caregiver's config,
// on a virtual clock (app/clock.hpp) that moves 1 ms at a time as soon as everything due has
// run: as fast as the CPU allows, and the same run every time. Only the devices are simulated:
// the world renders for the camera, is ray-cast for the laser, and moves the base. Speech
// requests are kept with their time, not synthesised. Reports what a test or an engineer needs
// to judge the run.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "app/config.hpp"
#include "devices/sim/scenario.hpp"
#include "devices/sim/user_body.hpp"
#include "nav_core/guide/guide_controller.hpp"
#include "nav_core/vision/vanishing_point.hpp"

namespace idog::app {

struct SimTraceSample {
  double t_s;
  devices::sim::RobotPose pose;
  nav::GuideState state;
  double speed_mps;
  cv::Point2d user_m;  // The user's centre (UserBody).
  bool single_file;    // The user walks behind the robot.
  double user_clearance_m;  // From the user's body to the nearest wall, thing or person.
};

// Where iDog believed it was on the floor plan ([localization] scenarios), against the
// truth: every estimate once it was first trusted (converged), the distance driven until
// then, and how long it was not trusted after that.
struct SimLocalization {
  int estimates = 0;  // After the first trusted one.
  double rms_m = 0, max_m = 0, heading_rms_deg = 0;
  std::optional<double> converged_after_m;
  double lost_s = 0;
  // Trusted and more than 0.5 m wrong: what a route could not be planned from.
  int sure_and_wrong = 0;
};

struct SimResult {
  std::string scenario;
  bool reached_goal = false;
  double duration_s = 0;              // Simulated time run.
  double distance_m = 0;              // Path length driven.
  int collisions = 0;                 // Contacts begun (bumper closing).
  double min_clearance_m = 1e9;       // Robot body to the nearest obstacle surface.
  double min_clearance_t_s = 0;       // When, and where the robot was.
  cv::Point2d min_clearance_at_m;
  double min_wall_clearance_m = 1e9;  // Robot body to the walls (corridor) or facades.
  // The user, a disc of user_width_m held by the handle beside the robot (or following behind
  // it when asked: devices/sim/user_body.hpp): to the nearest wall, obstacle or person;
  // overlaps begun; and how long they walked in single file.
  double min_user_clearance_m = 1e9;
  double min_user_clearance_t_s = 0;  // When, and where the user was.
  cv::Point2d min_user_clearance_at_m;
  int user_collisions = 0;
  double single_file_s = 0;
  // Map worlds: the robot's centre to the goal's at the end, and the shortest path there from
  // the start on the floor plan for the robot's disc with 0.1 m to spare (8-connected cells,
  // so up to 8% longer than the true shortest path); nullopt where there is none.
  std::optional<double> goal_distance_m;
  // The turns iDog made (issue 13): when, which way ("left", "right", "around"), from where.
  struct Turn {
    double t_s;
    std::string side;
    double x_m, y_m;
  };
  std::vector<Turn> turns;
  std::optional<double> shortest_path_m;
  std::optional<double> time_to_parallel_s;  // First heading error under 2 degrees.
  // First time both the heading error is under 2 degrees and the lateral offset under 10 cm,
  // for at least 1 s: the start-up transient is over.
  std::optional<double> time_to_settle_s;
  double heading_rms_deg = 0;  // After settling: the steady-state heading error.
  // After settling: the steady-state distance from the line of travel (the middle, or off it
  // where the user needs the room beside the robot).
  double lateral_rms_m = 0;
  int stops = 0;                  // Times it stopped or turned away: avoiding, paused or fault.
  double vision_found_ratio = 0;  // Frames with a vanishing point.
  int frames = 0;
  double wall_time_s = 0;
  std::vector<nav::GuideTransition> transitions;
  std::vector<SimTraceSample> trace;  // One per control period.
  using Localization = SimLocalization;
  std::optional<Localization> localization;
  // A named place as the goal: its name, and whether iDog said it had arrived.
  std::string place;
  bool arrival_said = false;
  struct Said {
    double t_s;
    std::string text;
  };
  std::vector<Said> speech;  // Everything asked to be said, in order.

  // A journey through several worlds (SimRunOptions::then, loop_s).
  int worlds_completed = 0;  // Goals reached (each world's, in turn).
  // The robot made no headway for a world's whole duration_s: the journey ends there.
  bool stuck = false;
  int faults = 0;       // Changes to the fault state.
  int stale_stops = 0;  // Of which a stream was late: a missed deadline.
  int said = 0;         // Announcements asked for (all of them, kept or not).
  // The program's resident memory (this process), every SimRunOptions::memory_every_s.
  struct Memory {
    double t_s;
    double rss_mb;
  };
  std::vector<Memory> memory;
  // The log: lines logged, and each line that came again within 2 s of itself (a flapping
  // message), with how often.
  int log_lines = 0;
  std::map<std::string, int> quick_repeats;
  std::vector<Said> log;  // Each line logged, "module: text", when (kept with the trace).
};

struct SimRunOptions {
  bool realtime = false;  // Pace the virtual clock to the wall clock (a demo to watch).
  // Called with each camera frame and its vision report (for --video); may be empty.
  std::function<void(const cv::Mat&, const nav::VpReport&)> on_frame;
  bool keep_edges = false;  // Ask the estimator for edges (for overlays).
  // Keep the config's calibration ([camera] hfov_deg, tilt_deg, [lidar] mount_*) instead of
  // taking the scenario's hardware as known: what idog calibrate measures against.
  bool keep_calibration = false;
  // More worlds after the scenario's, in order. At each world's goal the next is laid down
  // ahead of the robot, with its start where the robot is (its x; the robot keeps its lateral
  // place and heading, and the swap waits until that place is well inside the new world):
  // the corridor changes around it, and time, odometry and every module go on. Only the
  // worlds are taken from these; camera, vision and speed stay the first scenario's.
  std::vector<devices::sim::Scenario> then;
  // Above zero: go round the worlds (the scenario's, then `then`) until this much simulated
  // time has passed, instead of ending at the first goal (the soak).
  double loop_s = 0;
  // Keep the trace, transitions and speech (a long run keeps only their counts).
  bool keep_trace = true;
  double memory_every_s = 600;
  // Called after each memory sample of a journey, with the figures so far (progress).
  std::function<void(const SimResult&)> on_progress;
};

// The config `idog sim` uses without --config: every default, and autostart on, as in the
// shipped config/idog.toml (a scenario without presses has no one to press start).
Config SimDefaultConfig();

// Runs the scenario through the modules with `config` (its devices are made "sim"; the
// scenario's camera, vision method and speed, where it gives them, stand for the hardware).
SimResult RunScenario(const devices::sim::Scenario& scenario,
                      const Config& config = SimDefaultConfig(), const SimRunOptions& options = {});

// The run seen from above: walls, doors, obstacles (moving ones with their track), the path
// coloured by state, where it stopped or turned, and a scale. Lateral distances are stretched
// to be readable; the plot says by how much.
cv::Mat PlotRun(const devices::sim::Scenario& scenario, const SimResult& result);

}  // namespace idog::app
