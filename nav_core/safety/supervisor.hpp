// The supervisor: every rule that stops the robot or lets it start, in one place (DESIGN.md,
// run time and safety rules). The shape of PX4's failsafe and nav2's collision
// monitor: the latest facts and the time come in, a decision goes out, the most restrictive
// rule wins, and changes are reported once. Pure: no clock, no I/O; times are seconds on the
// clock of whoever calls (the real one in `idog run`, a virtual one in a test).
//
// Two users, one set of rules:
//  - the controller asks Update() each control period and whenever a stream's deadline passes
//    (what is stale, lost, back; the ready gate; autostart; the battery), and passes every
//    command it would send, its own or the arrow keys', through Gate() first;
//  - the robot module keeps a BaseGuard: the command watchdog and the refusal to move while a
//    bumper, cliff or wheel-drop sensor is active, right at the base.
//
// The rules (each has a test in tests/nav_core/safety/supervisor_test.cpp):
//   hazard (bump, cliff, wheel drop) ........ stop; nothing that moves passes while it lasts
//   a stream stale (camera 0.5 s, laser 0.3 s, base 0.5 s, after its first message) ... stop
//   the handle module silent (1 s) .......... stop guiding, as if the user had pressed stop
//   the brake: forward motion with anything inside the envelope (at the speed asked) ... stop,
//       at once and for as long as it is there; a spin in place or a move back may pass
//   forward motion without any scan yet ..... stop (never blind)
//   ready gate: no start before the camera, laser and base have each delivered and the base
//       says it is ready; autostart starts once, at that moment
//   battery: "low" once at or below 15 %, again only after it rose to 25 %
//   arrow keys (paper 3.5): only when not guiding, only while held, slow, never forward with
//       a return within 0.4 m or without a fresh scan, never during a hazard or with the base
//       stale (a stale camera or laser alone still lets them turn or back the robot)
//   watchdog: the base stops when no drive command has come for 0.3 s
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "nav_core/common/drive_command.hpp"
#include "nav_core/guide/guide_state.hpp"
#include "nav_core/safety/safety_envelope.hpp"
#include "nav_core/common/status.hpp"

namespace idog::nav {

enum class Stream { kCamera, kLaser, kBase, kHandle };
inline constexpr std::array<Stream, 4> kStreams = {Stream::kCamera, Stream::kLaser, Stream::kBase,
                                                   Stream::kHandle};
const char* ToString(Stream stream);  // "camera", "laser", "robot base", "handle"

// The arrow-key override (paper 3.5), deliberately slow: for moving the robot by hand while
// debugging, not for guiding.
struct ManualOptions {
  double forward_mps = 0.15;  // m/s, 0.05..0.3.
  double back_mps = 0.10;     // m/s, 0.05..0.3.
  double spin_mps = 0.10;     // Wheel speed, m/s, 0.05..0.3.
  double hold_s = 0.4;        // A key's autorepeat (~30 Hz) keeps it going; s, 0.1..2.
  double clear_m = 0.40;      // Forward is refused with a return closer than this, m, >= 0.2.
};

struct SupervisorOptions {
  double camera_stale_s = 0.5;   // DESIGN: 0.5 s. 0.1..5.
  double lidar_stale_s = 0.3;    // DESIGN: 0.3 s. 0.1..5.
  double base_stale_s = 0.5;     // The base's sensor reports. 0.05..5.
  double handle_stale_s = 1.0;   // The handle module's heartbeat (5 Hz). 0.3..10.
  int battery_low_percent = 15;  // "Battery low" at or below, once. 1..50.
  int battery_ok_percent = 25;   // ... and again only after it rose to this. > low.
  bool autostart = false;        // Start guiding by itself once ready.
  ManualOptions manual;
  EnvelopeOptions envelope;  // The brake's envelope (paper 3.3).

  Status Validate() const;
};

// The latest facts. Times are when each stream last delivered, on the caller's clock.
struct SupervisorInputs {
  std::optional<double> camera_s, laser_s, base_s, handle_s;
  bool base_ready = false;
  bool bump = false, cliff = false, wheel_drop = false;
  std::optional<int> battery_percent;
  std::vector<cv::Point2d> points_in_robot_frame;  // The latest filtered scan.

  bool hazard() const { return bump || cliff || wheel_drop; }
};

enum class Veto {
  kNone,
  kHazard,
  kStale,     // A sensor stream is stale.
  kEnvelope,  // Forward motion with something inside the envelope: the brake.
  kBlind,     // Forward motion with no scan yet.
  kGuiding,   // Arrow keys while guiding.
  kTooClose,  // Arrow key forward with a return within clear_m.
  kNotHeld,   // Arrow key released (its hold ran out).
};
const char* ToString(Veto veto);

struct GateDecision {
  DriveCommand command;  // What may be sent.
  Veto veto = Veto::kNone;
};

struct SupervisorReport {
  bool ready = false;              // The gate is open: every stream delivered, the base ready.
  bool became_ready = false;       // ... and it opened in this update (say "ready" once).
  bool autostart = false;          // Start guiding now (once, as the gate opens, when configured).
  std::array<bool, 4> stale{};     // By Stream: silent past its deadline after delivering.
  std::vector<Stream> lost, back;  // Changes since the last update, to log and say once.
  bool handle_stop = false;        // The handle went silent in this update: stop guiding.
  bool battery_low = false;        // Fell to the threshold in this update: say so once.
  GuideEvents events;              // Hazards and staleness for the state machine.
  bool stale_any() const { return stale[0] || stale[1] || stale[2] || stale[3]; }
};

class Supervisor {
 public:
  explicit Supervisor(SupervisorOptions options = {}) : options_(options) {}

  SupervisorReport Update(double now_s, const SupervisorInputs& in);

  // The command that may be sent instead of `proposed`: the most restrictive rule wins. Uses
  // only the facts given and the staleness known from the last Update(), so that a scan's
  // arrival can brake at once, between control periods.
  // A command from the arrow keys (`manual`) is not stopped by a stale camera or laser alone:
  // the engineer may still turn or back the robot by hand; forward still needs a fresh scan.
  GateDecision Gate(double now_s, const SupervisorInputs& in, const DriveCommand& proposed,
                    bool manual = false) const;

  // The arrow keys: the command for a held direction (forward, back, turn left or right), or a
  // veto. `held_until_s` is when the last key's hold runs out.
  enum class Direction { kForward, kBack, kLeft, kRight };
  GateDecision Manual(double now_s, const SupervisorInputs& in, Direction direction,
                      double held_until_s, bool guiding) const;

  const SupervisorOptions& options() const { return options_; }
  // Live tuning: the brake's envelope from now on (the controller's, kept the same).
  void set_envelope(const EnvelopeOptions& envelope) { options_.envelope = envelope; }
  // The stream has delivered and is now silent past its deadline.
  bool Stale(Stream s, double now_s, const SupervisorInputs& in) const;

 private:
  SupervisorOptions options_;
  std::array<bool, 4> stale_{};
  bool ready_ = false, handle_silent_ = false, battery_low_said_ = false;
};

// The base's own layer, in the robot module: it holds even when the controller is gone.
class BaseGuard {
 public:
  explicit BaseGuard(double watchdog_s = 0.3) : watchdog_s_(watchdog_s) {}

  struct Applied {
    DriveCommand command;  // What to send to the base.
    bool refused = false;  // A moving command refused for a hazard.
    bool resumed = false;  // Commands arrive again after the watchdog stopped the base.
  };
  // A drive command arrives at `now_s`.
  Applied OnDrive(double now_s, const DriveCommand& command, bool hazard);
  // Called periodically: true once when no command has come for the watchdog time (stop the
  // base then). `silent_s` says for how long.
  bool WatchdogExpired(double now_s, double* silent_s = nullptr);
  // The start of time for the watchdog (the module's start).
  void Reset(double now_s) { last_drive_s_ = now_s; }

 private:
  double watchdog_s_;
  double last_drive_s_ = 0;
  bool stopped_ = false;
};

}  // namespace idog::nav
