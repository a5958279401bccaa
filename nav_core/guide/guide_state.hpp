// The guide's state machine (DESIGN.md, safety rules; paper 3.4 for avoiding). Pure: time and
// events come in as arguments, and each transition says why, so that speech can tell the user
// ("Stopped: obstacle ahead", "Path found again") and "why did you stop?" always has an answer.
//
//   idle --start--> guiding <--clear / path back-- avoiding (envelope occupied)
//   guiding/avoiding --stop--> paused --start--> guiding
//   any --bumper, cliff, wheel drop, stale sensor--> fault --cause gone--> paused
//   avoiding --occupied beyond escape_timeout_s, or turned as far as allowed--> paused (blocked)
//   guiding --the max_avoid_episodes-th obstacle within avoid_window_s--> paused (blocked)
//   guiding --no way past what is ahead for blocked_after_s (passing.hpp)--> paused (blocked)
//   guiding --no heading for path_lost_s--> paused (path lost) --heading back--> guiding
//   guiding --the corridor ends just ahead, a way on to a side, nothing asked--> paused
//     (corridor ends)
//   guiding --asked to turn round, no room for the user found within look_m--> paused
//     (no room to turn)
#pragma once

#include <chrono>
#include <deque>
#include <optional>
#include <string>

namespace idog::nav {

enum class GuideState { kIdle, kGuiding, kAvoiding, kPaused, kFault };

enum class GuideReason {
  kUserStart,
  kAutostart,
  kUserStop,
  kObstacleAhead,  // The envelope is occupied: spinning away (paper 3.4).
  kPathClear,      // The envelope cleared: guiding again.
  kBlocked,        // The envelope stayed occupied beyond the escape behaviour.
  kPathLost,       // Neither vision nor walls give a heading.
  kPathFound,      // A heading again after kPathLost.
  kBumper,
  kCliff,
  kWheelDrop,
  kCameraStale,
  kLidarStale,
  kBaseStale,
  kRecovered,  // The fault's cause is gone; waiting for the user to start.
  // The corridor ends ahead, with a way on to a side: waiting to be told which.
  kCorridorEnds,
  // Asked to turn round, and no way round leaves the user beside room, here or a few metres on
  // (turn_round.hpp): it does not sweep them into a wall.
  kNoRoomToTurn,
};
const char* ToString(GuideState state);
const char* ToString(GuideReason reason);

struct GuideTransition {
  std::chrono::nanoseconds at{0};
  GuideState from = GuideState::kIdle;
  GuideState to = GuideState::kIdle;
  GuideReason reason = GuideReason::kUserStop;
};

// What the way past is doing, for the user to hear and feel.
enum class WayEvent {
  kGoingAroundLeft,   // Passing something on the left (the robot moves right).
  kGoingAroundRight,  // Passing something on the right.
  kWaitingForPerson,  // No room: someone walking is in the way; waiting for them.
  kWaitingNoRoom,     // No room past something standing; blocked after blocked_after_s.
  kNarrowWay,         // A way past close to what stands still: slowly (PassPlan::narrow).
  kSingleFile,        // No room for the user beside: they follow behind (PassPlan::single_file).
  kBesideAgain,       // Room again: the user may walk beside.
};
const char* ToString(WayEvent event);

enum class UserCommand { kNone, kStart, kStop };

struct GuideEvents {
  UserCommand command = UserCommand::kNone;
  bool bumper = false, cliff = false, wheel_drop = false;
  bool camera_stale = false, lidar_stale = false, base_stale = false;
  bool envelope_occupied = false;
  bool escape_turn_exhausted = false;  // Avoiding has turned as far as it may (odometry).
  bool heading_available = true;       // Vision or walls give the corridor's direction.
  bool no_way_past = false;            // No gap past what is ahead for blocked_after_s.
  // The corridor's end is just ahead, a way on to a side, and nothing asked.
  bool corridor_ends = false;
  // The same end within a couple of metres: where the vanishing point is lost there, the wall
  // across has filled the camera's view, and the user is asked the way, not told the path is lost.
  bool corridor_end_near = false;
  // Asked to turn round, no room for it with the user was found (turn_round.hpp).
  bool no_room_to_turn = false;
};

struct GuideStateOptions {
  double escape_timeout_s = 8.0;  // Spinning away this long without clearing = blocked.
  double path_lost_s = 1.5;       // No heading this long = path lost.
  double clear_hold_s = 0.3;      // The envelope must stay clear this long to resume.
  // Avoiding this many times within avoid_window_s means there is no way through: blocked.
  int max_avoid_episodes = 4;
  double avoid_window_s = 20.0;
};

class GuideStateMachine {
 public:
  explicit GuideStateMachine(const GuideStateOptions& options = {}) : options_(options) {}

  // Applies this step's events; returns the transition if the state changed. At most one
  // transition a step, the most restrictive cause winning.
  std::optional<GuideTransition> Update(std::chrono::nanoseconds now, const GuideEvents& events);

  GuideState state() const { return state_; }
  // Why the robot is in its state (the last transition's reason); nullopt before any.
  std::optional<GuideReason> reason() const { return reason_; }
  bool Moving() const { return state_ == GuideState::kGuiding || state_ == GuideState::kAvoiding; }

 private:
  std::optional<GuideTransition> Go(std::chrono::nanoseconds now, GuideState to, GuideReason why);

  GuideStateOptions options_;
  GuideState state_ = GuideState::kIdle;
  std::optional<GuideReason> reason_;
  std::chrono::nanoseconds entered_{0};
  std::optional<std::chrono::nanoseconds> clear_since_, heading_lost_since_;
  std::deque<std::chrono::nanoseconds> avoid_entries_;
};

}  // namespace idog::nav
