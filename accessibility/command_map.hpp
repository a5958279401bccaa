// What the user's gestures mean: a configurable mapping from (button, gesture, count) to a user
// action, with a default a user learns in a minute (three buttons on the handle):
//
//   main button, press ........ stop at once (on the press, for safety)
//   main button, click ........ start (a click whose press just stopped the robot does not)
//   main button, double click .. "why did you stop?" / "where am I?"
//   main button, held 3 s ...... stop and release the motors
//   up button, click ........... faster (0.05 m/s, spoken)
//   down button, click ......... slower (0.05 m/s, spoken)
//   up button, held 1 s ........ battery and speed
//   down button, held 1 s ...... mute or unmute speech
//
// In the config a binding reads "main.press", "main.click2", "up.hold1" (button, gesture,
// count) and an action name: "start", "stop", "faster", "slower", "mute", "why", "status",
// "release". HandleCommands applies the map with the one rule that needs state.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "accessibility/gestures.hpp"

namespace idog::access {

// kTurnLeft, kTurnRight: take the next opening on that side (again: cancel); kTurnAround:
// turn on the spot, all the way round (issue 13).
enum class UserAction {
  kStart,
  kStop,
  kFaster,
  kSlower,
  kMute,
  kWhy,
  kStatus,
  kRelease,
  kTurnLeft,
  kTurnRight,
  kTurnAround,
  kCheck,  // A check of the devices, said: which work and which do not.
  // Places on the floor plan (issue 45): the next one said, going to the one said, and the
  // nearest one and which way it is.
  kNextPlace,
  kGoToPlace,
  kWhereAmI,
  // The speech's loudness, a step up or down (the speech module's).
  kLouder,
  kQuieter,
};
inline constexpr UserAction kUserActions[] = {
    UserAction::kStart,     UserAction::kStop,      UserAction::kFaster,     UserAction::kSlower,
    UserAction::kMute,      UserAction::kWhy,       UserAction::kStatus,     UserAction::kRelease,
    UserAction::kTurnLeft,  UserAction::kTurnRight, UserAction::kTurnAround, UserAction::kCheck,
    UserAction::kNextPlace, UserAction::kGoToPlace, UserAction::kWhereAmI,   UserAction::kLouder,
    UserAction::kQuieter};
const char* ToString(UserAction action);
std::optional<UserAction> ParseUserAction(const std::string& name);

struct Binding {
  Button button;
  GestureKind kind;
  int count;
  bool operator<(const Binding& o) const {
    return std::tie(button, kind, count) < std::tie(o.button, o.kind, o.count);
  }
};
// "main.press", "up.click2", "main.hold3"; nullopt with *error set when it is not one.
std::optional<Binding> ParseBinding(const std::string& text, std::string* error);
std::string ToString(const Binding& binding);

class CommandMap {
 public:
  static CommandMap Default();
  // Replaces or adds a binding.
  void Bind(const Binding& binding, UserAction action) { map_[binding] = action; }
  void Clear() { map_.clear(); }
  // The action of a gesture, if any. A click with no binding for its count does nothing.
  std::optional<UserAction> Lookup(const Gesture& g) const;
  const std::map<Binding, UserAction>& bindings() const { return map_; }

 private:
  std::map<Binding, UserAction> map_;
};

// Turns gestures into actions with a CommandMap, knowing whether the robot is moving: a stop
// when it is already stopped, or a start when it is already moving, is dropped, and so is the
// start of a click whose own press stopped the robot (press = stop, release = click).
class HandleCommands {
 public:
  // With `deadman`, guiding needs the dead-man button held: its press starts, its release
  // stops (DESIGN.md, safety rules), whatever the map says.
  explicit HandleCommands(CommandMap map = CommandMap::Default(), bool deadman = false)
      : map_(std::move(map)), deadman_(deadman) {}
  std::optional<UserAction> OnGesture(const Gesture& gesture, bool moving);
  const CommandMap& map() const { return map_; }

 private:
  CommandMap map_;
  bool deadman_ = false;
  std::map<Button, bool> press_stopped_;
};

}  // namespace idog::access
