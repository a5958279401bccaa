#include "accessibility/gestures.hpp"

namespace idog::access {

const char* ToString(Button b) {
  switch (b) {
    case Button::kMain:
      return "main";
    case Button::kUp:
      return "up";
    case Button::kDown:
      return "down";
    case Button::kLeft:
      return "left";
    case Button::kRight:
      return "right";
    case Button::kDeadman:
      return "deadman";
  }
  return "?";
}

std::optional<Button> ParseButton(const std::string& name) {
  for (const Button b : kButtons) {
    if (name == ToString(b)) return b;
  }
  return std::nullopt;
}

const char* ToString(GestureKind k) {
  switch (k) {
    case GestureKind::kPress:
      return "press";
    case GestureKind::kRelease:
      return "release";
    case GestureKind::kClick:
      return "click";
    case GestureKind::kHold:
      return "hold";
  }
  return "?";
}

std::vector<Gesture> GestureRecognizer::Event(Button button, bool pressed,
                                              std::chrono::nanoseconds now) {
  std::vector<Gesture> out = Tick(now);
  State& s = states_[button];
  if (pressed == s.down) return out;                        // Repeated report of the same state.
  if (now - s.last_change < options_.debounce) return out;  // Contact bounce.
  s.last_change = now;
  s.down = pressed;
  if (pressed) {
    s.down_at = now;
    s.holds = 0;
    out.push_back({button, GestureKind::kPress, 1, now});
  } else {
    s.up_at = now;
    out.push_back({button, GestureKind::kRelease, 1, now});
    if (s.holds == 0) {
      ++s.clicks;  // A hold is not a click.
    } else {
      s.clicks = 0;
    }
  }
  return out;
}

std::vector<Gesture> GestureRecognizer::Tick(std::chrono::nanoseconds now) {
  std::vector<Gesture> out;
  for (auto& [button, s] : states_) {
    if (s.down) {
      const auto held = now - s.down_at;
      const auto next = options_.hold + options_.hold_repeat * s.holds;
      if (held >= next) {
        if (s.clicks > 0) {
          // Clicks before this press were complete: report them before the hold.
          out.push_back({button, GestureKind::kClick, s.clicks, s.down_at});
          s.clicks = 0;
        }
        ++s.holds;
        out.push_back({button, GestureKind::kHold, s.holds, s.down_at + next});
      }
    } else if (s.clicks > 0 && now - s.up_at >= options_.click_window) {
      out.push_back({button, GestureKind::kClick, s.clicks, s.up_at + options_.click_window});
      s.clicks = 0;
    }
  }
  return out;
}

bool GestureRecognizer::pressed(Button button) const {
  const auto it = states_.find(button);
  return it != states_.end() && it->second.down;
}

}  // namespace idog::access
