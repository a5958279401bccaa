// Which input key is which handle button, from the config's key names ("KEY_ENTER",
// "BTN_SOUTH"), and the haptic vocabulary in the handle driver's terms.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "accessibility/gestures.hpp"
#include "accessibility/haptics.hpp"
#include "devices/handle/input_events.hpp"

namespace idog::access {

class ButtonMap {
 public:
  // main = KEY_ENTER or BTN_SOUTH, up = KEY_UP or BTN_NORTH, down = KEY_DOWN or BTN_EAST,
  // left = KEY_LEFT, BTN_WEST or BTN_TL, right = KEY_RIGHT or BTN_TR.
  static ButtonMap Default();
  // False with *error naming the key when it is not a key name.
  bool Add(const std::string& key_name, Button button, std::string* error);
  std::optional<Button> Lookup(std::uint16_t code) const;
  std::vector<std::uint16_t> codes() const;

 private:
  std::map<std::uint16_t, Button> map_;
};

std::vector<devices::handle::Rumble> ToRumble(const std::vector<Pulse>& pattern);

}  // namespace idog::access
