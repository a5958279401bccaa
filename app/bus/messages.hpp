// The typed messages the modules exchange (paper 3.1: modules talk only through messages, so
// that each can run in its own process). These are plain values: the in-process bus passes them
// as they are, the LCM transport (app/lcm) converts them to and from the generated LCM types at
// its boundary. Every message carries the wall-clock time it was made (microseconds since the
// Unix epoch), so that receivers on other machines can tell its age; deadlines inside one
// module still use that module's steady clock.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "accessibility/announcer.hpp"
#include "accessibility/command_map.hpp"
#include "accessibility/haptics.hpp"
#include "app/bus/journal.hpp"
#include "app/clock.hpp"
#include "nav_core/common/drive_command.hpp"
#include "nav_core/guide/guide_state.hpp"

namespace idog::app::msg {

// A message's time stamp, in microseconds. In real time: since the Unix epoch (the system's
// wall clock, which every process on the robot shares: LCM's age check compares stamps across
// processes, the live view times its link by it). In virtual time (`idog sim`): the virtual
// clock's, the same in every run of a scenario.
std::int64_t NowMicros();
// The stamp of a moment on the app's clock (a frame's capture, a scan's): now's stamp less how
// long ago it was.
std::int64_t MicrosAt(AppClock::time_point t);
// How old a stamp is, in seconds; never below 0 (a stamp a little ahead of this clock, another
// computer's over LCM, counts as now: the LCM bus refuses any further ahead than its max age).
double AgeS(std::int64_t t_us);

// One camera frame's vision result (paper 3.2).
struct Vision {
  static constexpr const char* kChannel = "IDOG_VISION";
  std::int64_t t_us = 0;
  std::int64_t frame = 0;
  bool found = false;
  std::optional<int> deviation;  // Buffered deviation 0..255 (paper 3.2); none = no VP.
  double vp_x = 0, vp_y = 0;     // The buffered VP in pixels, when found.
  double confidence = 0;
  double ms = 0;    // Processing time.
  std::string why;  // Why no VP, when none.
};

// One raw laser scan (paper 3.3), as the driver or the simulator delivered it: millimetres,
// with the URG's error codes (< 20) left in.
struct Scan {
  static constexpr const char* kChannel = "IDOG_SCAN";
  std::int64_t t_us = 0;
  std::int64_t seq = 0;
  int first_step = 44, front_step = 384, steps_per_revolution = 1024;  // nav::ScanGeometry.
  int min_range_mm = 20, max_range_mm = 5600;
  std::vector<std::uint16_t> ranges_mm;
};

// The filtered returns in the robot's frame (x forward, y left, metres): what the controller's
// envelope and wall centering use (paper 3.3).
struct Obstacles {
  static constexpr const char* kChannel = "IDOG_OBSTACLES";
  std::int64_t t_us = 0;
  std::int64_t seq = 0;
  std::vector<cv::Point2d> points;
};

// A drive command for the base (paper 3.5), with who sent it and why.
struct Drive {
  static constexpr const char* kChannel = "IDOG_DRIVE";
  std::int64_t t_us = 0;
  nav::DriveCommand command;
  bool manual = false;  // From the arrow-key override.
};

// What the base reports: hazards, battery, and its pose (odometry; the truth in the simulator,
// which the simulated camera and laser render from).
struct Base {
  static constexpr const char* kChannel = "IDOG_BASE";
  std::int64_t t_us = 0;
  bool ready = false;  // Connected, in a mode that moves.
  bool bump = false, cliff = false, wheel_drop = false;
  std::optional<int> battery_percent;
  double x_m = 0, y_m = 0, yaw_rad = 0;  // Odometry, its own frame: what iDog knows.
  double sim_time_s = 0;  // The simulated world's clock (moving people), when simulated.
  bool simulated = false;
  // A simulated base's true place in the simulated world, which the simulated camera and
  // laser look from (its odometry may drift from it, as a real base's does). Unset for a real
  // base: nothing but the simulator may know it.
  bool world_known = false;
  double world_x_m = 0, world_y_m = 0, world_yaw_rad = 0;
};

// Where iDog is on the building's floor plan (config [map]; nav_core/localize), after each scan
// weighed: the estimate in the plan's frame and how far it can be trusted.
struct Localization {
  static constexpr const char* kChannel = "IDOG_LOCALIZATION";
  std::int64_t t_us = 0;
  bool converged = false;  // The pose can be used (one place, tight, the scans fit).
  double x_m = 0, y_m = 0, yaw_rad = 0;
  double std_xy_m = 0, std_yaw_rad = 0;
  double fit = 0;  // 0 to 1: how well the recent scans fit the plan from the pose.
  int particles = 0;
};

// Where the user asked to be taken (issue 45): a place of the config's places file, by name;
// an empty name cancels the way asked for.
struct Destination {
  static constexpr const char* kChannel = "IDOG_DESTINATION";
  std::int64_t t_us = 0;
  std::string place;
  std::string source;  // "handle", "view", "scenario", ...
};

// A command from the user: a button action, or the arrow-key override (paper 3.5).
struct User {
  static constexpr const char* kChannel = "IDOG_USER";
  enum class Kind { kAction, kManual };
  enum class Direction { kForward, kBack, kLeft, kRight };
  std::int64_t t_us = 0;
  Kind kind = Kind::kAction;
  access::UserAction action = access::UserAction::kStop;
  Direction direction = Direction::kForward;
  std::string source;  // "handle", "keyboard", "selftest", ...
};

// The guide's state, every control period (so that its silence can be noticed), with the
// transition when there was one.
struct Status {
  static constexpr const char* kChannel = "IDOG_STATUS";
  std::int64_t t_us = 0;
  nav::GuideState state = nav::GuideState::kIdle;
  std::optional<nav::GuideReason> reason;
  std::optional<nav::GuideTransition> transition;
  double set_speed_mps = 0;
  double speed_mps = 0;
  double heading_error_rad = 0;
  double curvature_per_m = 0;
  int envelope_points = 0;
  // The user is asked to walk behind the robot (single file), not beside it.
  bool single_file = false;
};

// Something to be said or played (speech module).
struct Speech {
  static constexpr const char* kChannel = "IDOG_SPEECH";
  enum class Kind { kSay, kEarcon };
  std::int64_t t_us = 0;
  Kind kind = Kind::kSay;
  access::Announcement announcement;  // kSay.
  std::string earcon;                 // kEarcon.
};

// A vibration pattern for the handle.
struct Haptic {
  static constexpr const char* kChannel = "IDOG_HAPTIC";
  std::int64_t t_us = 0;
  access::HapticCue cue = access::HapticCue::kAck;
};

// The handle module is alive (5 Hz), and whether its device is there. The user's only way to
// stop the robot must not go silent unnoticed.
struct Handle {
  static constexpr const char* kChannel = "IDOG_HANDLE";
  std::int64_t t_us = 0;
  bool connected = false;  // A device (or a terminal) to read; false with device = "none".
  std::string device;
};

// A camera picture with the vision overlay drawn on it, as JPEG, for the live view (app/view):
// made only while a viewer asks for pictures (ViewWanted), a few a second.
struct Frame {
  static constexpr const char* kChannel = "IDOG_FRAME";
  std::int64_t t_us = 0;
  std::int64_t frame = 0;
  int width = 0, height = 0;
  std::vector<std::uint8_t> jpeg;
};

// The live view has someone watching the camera: pictures are wanted for the next few seconds.
struct ViewWanted {
  static constexpr const char* kChannel = "IDOG_VIEW_WANTED";
  std::int64_t t_us = 0;
  double frames_per_s = 4;
};

// A live change of one of the controller's settings (app/tunables.hpp), from the live view.
// The controller checks it against the table's range again before it applies it.
struct Tune {
  static constexpr const char* kChannel = "IDOG_TUNE";
  std::int64_t t_us = 0;
  std::string name;  // "control.kp"
  double value = 0;
  std::string source;
};

// A line for the log: a device's event, a fault, a module's state. The program that runs the
// module prints it; a recording keeps it.
struct Event {
  static constexpr const char* kChannel = "IDOG_EVENT";
  std::int64_t t_us = 0;
  std::string module;
  std::string text;
  LogLevel level = LogLevel::kInfo;
};

}  // namespace idog::app::msg
