// The keyboard fallback for developers at a terminal (paper 3.5: the arrow-key override, plus
// keys for the handle's buttons). Pure: bytes from a terminal in raw mode in, commands out;
// escape sequences split across reads are put back together.
//
//   arrows .......... drive override: forward, back, turn left, turn right (while held/repeated)
//   space ........... the main button (a click: start; when guiding, stop)
//   + / - ........... the up / down buttons (faster / slower)
//   w ............... why did you stop?        s .... battery and speed
//   m ............... mute                     x .... stop at once
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "accessibility/command_map.hpp"
#include "accessibility/gestures.hpp"

namespace idog::access {

struct KeyboardCommand {
  enum class Kind { kOverride, kButton, kAction };
  enum class Direction { kForward, kBack, kLeft, kRight };
  Kind kind;
  Direction direction = Direction::kForward;  // kOverride.
  Button button = Button::kMain;              // kButton: a press and release.
  UserAction action = UserAction::kStop;      // kAction.
  bool operator==(const KeyboardCommand&) const = default;
};

class KeyboardDecoder {
 public:
  std::vector<KeyboardCommand> Feed(const std::string& bytes);

 private:
  std::string pending_;
};

}  // namespace idog::access
