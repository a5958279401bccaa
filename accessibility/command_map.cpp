#include "accessibility/command_map.hpp"

namespace idog::access {

const char* ToString(UserAction a) {
  switch (a) {
    case UserAction::kStart:
      return "start";
    case UserAction::kStop:
      return "stop";
    case UserAction::kFaster:
      return "faster";
    case UserAction::kSlower:
      return "slower";
    case UserAction::kMute:
      return "mute";
    case UserAction::kWhy:
      return "why";
    case UserAction::kStatus:
      return "status";
    case UserAction::kRelease:
      return "release";
    case UserAction::kTurnLeft:
      return "turn_left";
    case UserAction::kTurnRight:
      return "turn_right";
    case UserAction::kTurnAround:
      return "turn_around";
    case UserAction::kCheck:
      return "check";
    case UserAction::kNextPlace:
      return "next_place";
    case UserAction::kGoToPlace:
      return "go_to_place";
    case UserAction::kWhereAmI:
      return "where_am_i";
    case UserAction::kLouder:
      return "louder";
    case UserAction::kQuieter:
      return "quieter";
  }
  return "?";
}

std::optional<UserAction> ParseUserAction(const std::string& name) {
  for (const UserAction a : kUserActions) {
    if (name == ToString(a)) return a;
  }
  return std::nullopt;
}

std::optional<Binding> ParseBinding(const std::string& text, std::string* error) {
  const auto dot = text.find('.');
  auto fail = [&](const std::string& why) -> std::optional<Binding> {
    if (error) *error = "'" + text + "' is not a gesture: " + why;
    return std::nullopt;
  };
  if (dot == std::string::npos) return fail("write button.gesture, like main.press or up.click2");
  const std::string b = text.substr(0, dot), g = text.substr(dot + 1);
  Binding out{Button::kMain, GestureKind::kPress, 1};
  if (const std::optional<Button> button = ParseButton(b)) {
    out.button = *button;
  } else {
    return fail("the buttons are main, up, down, left, right and deadman");
  }
  std::string kind = g;
  std::size_t digits = g.find_first_of("0123456789");
  if (digits != std::string::npos) {
    kind = g.substr(0, digits);
    try {
      out.count = std::stoi(g.substr(digits));
    } catch (...) {
      return fail("bad count");
    }
    if (out.count < 1 || out.count > 9) return fail("counts go from 1 to 9");
  }
  if (kind == "press")
    out.kind = GestureKind::kPress;
  else if (kind == "release")
    out.kind = GestureKind::kRelease;
  else if (kind == "click")
    out.kind = GestureKind::kClick;
  else if (kind == "hold")
    out.kind = GestureKind::kHold;
  else
    return fail("the gestures are press, release, clickN and holdN");
  if ((out.kind == GestureKind::kPress || out.kind == GestureKind::kRelease) && out.count != 1) {
    return fail("press and release take no count");
  }
  return out;
}

std::string ToString(const Binding& b) {
  std::string s = std::string(ToString(b.button)) + "." + ToString(b.kind);
  if (b.kind == GestureKind::kClick || b.kind == GestureKind::kHold) s += std::to_string(b.count);
  return s;
}

CommandMap CommandMap::Default() {
  CommandMap m;
  m.Bind({Button::kMain, GestureKind::kPress, 1}, UserAction::kStop);
  m.Bind({Button::kMain, GestureKind::kClick, 1}, UserAction::kStart);
  m.Bind({Button::kMain, GestureKind::kClick, 2}, UserAction::kWhy);
  m.Bind({Button::kMain, GestureKind::kHold, 3}, UserAction::kRelease);
  m.Bind({Button::kUp, GestureKind::kClick, 1}, UserAction::kFaster);
  m.Bind({Button::kDown, GestureKind::kClick, 1}, UserAction::kSlower);
  m.Bind({Button::kUp, GestureKind::kHold, 1}, UserAction::kStatus);
  m.Bind({Button::kDown, GestureKind::kHold, 1}, UserAction::kMute);
  m.Bind({Button::kLeft, GestureKind::kClick, 1}, UserAction::kTurnLeft);
  m.Bind({Button::kRight, GestureKind::kClick, 1}, UserAction::kTurnRight);
  m.Bind({Button::kLeft, GestureKind::kHold, 1}, UserAction::kTurnAround);
  m.Bind({Button::kUp, GestureKind::kHold, 3}, UserAction::kCheck);
  m.Bind({Button::kRight, GestureKind::kHold, 1}, UserAction::kNextPlace);
  m.Bind({Button::kRight, GestureKind::kClick, 2}, UserAction::kGoToPlace);
  m.Bind({Button::kLeft, GestureKind::kClick, 2}, UserAction::kWhereAmI);
  m.Bind({Button::kUp, GestureKind::kClick, 2}, UserAction::kLouder);
  m.Bind({Button::kDown, GestureKind::kClick, 2}, UserAction::kQuieter);
  return m;
}

std::optional<UserAction> CommandMap::Lookup(const Gesture& g) const {
  const auto it = map_.find({g.button, g.kind, g.count});
  if (it == map_.end()) return std::nullopt;
  return it->second;
}

}  // namespace idog::access

namespace idog::access {

std::optional<UserAction> HandleCommands::OnGesture(const Gesture& g, bool moving) {
  if (deadman_ && g.button == Button::kDeadman) {
    if (g.kind == GestureKind::kPress && !moving) return UserAction::kStart;
    if (g.kind == GestureKind::kRelease && moving) return UserAction::kStop;
    return std::nullopt;
  }
  std::optional<UserAction> a = map_.Lookup(g);
  if (deadman_ && a == UserAction::kStart) return std::nullopt;  // Only the dead-man starts.
  if (g.kind == GestureKind::kPress) press_stopped_[g.button] = false;
  if (!a) return std::nullopt;
  if (*a == UserAction::kStop) {
    if (!moving) return std::nullopt;
    if (g.kind == GestureKind::kPress) press_stopped_[g.button] = true;
    return a;
  }
  if (*a == UserAction::kStart) {
    if (moving) return std::nullopt;
    if (g.kind == GestureKind::kClick && g.count == 1 && press_stopped_[g.button]) {
      press_stopped_[g.button] = false;  // This click's press was the stop.
      return std::nullopt;
    }
  }
  return a;
}

}  // namespace idog::access
