// The handle's buttons as Linux input events. The pure part: decoding `struct input_event`
// records from bytes (as read from /dev/input/eventN, or from a pipe in tests), key names to
// codes, and encoding force-feedback rumble effects (FF_RUMBLE, for EVIOCSFF). What the keys
// and the rumbles mean is accessibility's business (accessibility/button_map, haptics).
#pragma once

#include <linux/input.h>

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace idog::devices::handle {

struct KeyChange {
  std::uint16_t code = 0;
  bool pressed = false;            // value 1 (and autorepeat 2) = down, 0 = up.
  bool repeat = false;             // Autorepeat (value 2): not a new press.
  std::chrono::nanoseconds at{0};  // From the event's own time stamp.
};

// Reassembles input_event records from a byte stream (reads may split them) and keeps the key
// events; EV_SYN, EV_MSC and the rest are skipped.
class InputEventDecoder {
 public:
  std::vector<KeyChange> Feed(const void* data, std::size_t size);

 private:
  std::vector<std::uint8_t> pending_;
};

// The code of a kernel key name ("KEY_ENTER", "BTN_SOUTH"), looked up with libevdev.
std::optional<std::uint16_t> KeyCodeFromName(const std::string& name);

// One vibration pulse on the two rumble motors.
struct Rumble {
  double strong = 0;  // 0..1, the strong (low-frequency) motor.
  double weak = 0;    // 0..1, the weak (high-frequency) motor.
  int start_ms = 0;   // Delay from the start of the pattern.
  int length_ms = 0;
};

// One rumble effect per pulse: its own length and start delay, so it ends by itself.
ff_effect EncodeRumble(const Rumble& pulse, std::int16_t id = -1);

}  // namespace idog::devices::handle
