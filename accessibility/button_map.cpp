#include "accessibility/button_map.hpp"

namespace idog::access {

ButtonMap ButtonMap::Default() {
  ButtonMap m;
  std::string ignored;
  for (const auto& [name, button] :
       std::vector<std::pair<const char*, Button>>{{"KEY_ENTER", Button::kMain},
                                                   {"BTN_SOUTH", Button::kMain},
                                                   {"KEY_UP", Button::kUp},
                                                   {"BTN_NORTH", Button::kUp},
                                                   {"KEY_DOWN", Button::kDown},
                                                   {"BTN_EAST", Button::kDown},
                                                   {"KEY_LEFT", Button::kLeft},
                                                   {"BTN_WEST", Button::kLeft},
                                                   {"BTN_TL", Button::kLeft},
                                                   {"KEY_RIGHT", Button::kRight},
                                                   {"BTN_TR", Button::kRight}}) {
    m.Add(name, button, &ignored);
  }
  return m;
}

bool ButtonMap::Add(const std::string& name, Button button, std::string* error) {
  const auto code = devices::handle::KeyCodeFromName(name);
  if (!code) {
    if (error) *error = "'" + name + "' is not a key name (like KEY_ENTER or BTN_SOUTH)";
    return false;
  }
  map_[*code] = button;
  return true;
}

std::optional<Button> ButtonMap::Lookup(std::uint16_t code) const {
  const auto it = map_.find(code);
  if (it == map_.end()) return std::nullopt;
  return it->second;
}

std::vector<std::uint16_t> ButtonMap::codes() const {
  std::vector<std::uint16_t> c;
  for (const auto& [k, v] : map_) c.push_back(k);
  return c;
}

std::vector<devices::handle::Rumble> ToRumble(const std::vector<Pulse>& pattern) {
  std::vector<devices::handle::Rumble> out;
  for (const Pulse& p : pattern) out.push_back({p.strong, p.weak, p.start_ms, p.length_ms});
  return out;
}

}  // namespace idog::access
