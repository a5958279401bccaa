// Button gestures on the tactile handle, pure and driven by the times of the events (DESIGN.md,
// "Beyond the paper"): press and release (debounced), multi-clicks within a window, and holds
// that repeat. The press is reported at once, before anything else is known, so that a safety
// action (stop) never waits for the release or for a click window to close.
#pragma once

#include <chrono>
#include <map>
#include <optional>
#include <vector>

namespace idog::access {

// The handle's buttons: main, up and down (the paper's), left and right (issue 13: asking for
// the next turn, as CaBot's handle does), and the optional dead-man switch.
enum class Button { kMain, kUp, kDown, kLeft, kRight, kDeadman };
const char* ToString(Button button);
// "main", "up", "down", "left", "right", "deadman"; nullopt for anything else.
std::optional<Button> ParseButton(const std::string& name);
inline constexpr Button kButtons[] = {Button::kMain, Button::kUp,    Button::kDown,
                                      Button::kLeft, Button::kRight, Button::kDeadman};

enum class GestureKind {
  kPress,    // The button went down (debounced). Always first.
  kRelease,  // It came up.
  kClick,    // One or more press-release pairs, `count` of them, each within the window.
  kHold,     // Held for hold_s (count 1), and again every hold_repeat_s (count 2, 3, ...).
};
const char* ToString(GestureKind kind);

struct Gesture {
  Button button;
  GestureKind kind;
  int count = 1;
  std::chrono::nanoseconds at{0};
  bool operator==(const Gesture&) const = default;
};

struct GestureOptions {
  std::chrono::milliseconds debounce{50};  // Changes closer than this to the last are bounce.
  std::chrono::milliseconds click_window{
      250};                              // Next press within this after a release: multi-click.
  std::chrono::milliseconds hold{1000};  // Held this long: a hold.
  std::chrono::milliseconds hold_repeat{1000};  // Then again every this long.
};

class GestureRecognizer {
 public:
  explicit GestureRecognizer(const GestureOptions& options = {}) : options_(options) {}

  // A raw button change. Returns the gestures it completes.
  std::vector<Gesture> Event(Button button, bool pressed, std::chrono::nanoseconds now);
  // Lets time pass: holds and closed click windows. Call at least every 50 ms.
  std::vector<Gesture> Tick(std::chrono::nanoseconds now);
  bool pressed(Button button) const;

 private:
  struct State {
    bool down = false;
    std::chrono::nanoseconds last_change{-1'000'000'000'000};
    std::chrono::nanoseconds down_at{0}, up_at{0};
    int clicks = 0;  // Completed press-release pairs in the current window.
    int holds = 0;   // Hold gestures reported during this press.
  };
  GestureOptions options_;
  std::map<Button, State> states_;
};

}  // namespace idog::access
