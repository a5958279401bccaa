#include "accessibility/keyboard.hpp"

namespace idog::access {

std::vector<KeyboardCommand> KeyboardDecoder::Feed(const std::string& bytes) {
  using K = KeyboardCommand;
  std::vector<KeyboardCommand> out;
  pending_ += bytes;
  std::size_t i = 0;
  while (i < pending_.size()) {
    const char c = pending_[i];
    if (c == '\x1b') {
      if (pending_.size() - i < 3) break;  // Wait for the rest of the sequence.
      if (pending_[i + 1] == '[' || pending_[i + 1] == 'O') {
        const char a = pending_[i + 2];
        if (a == 'A') out.push_back({K::Kind::kOverride, K::Direction::kForward});
        if (a == 'B') out.push_back({K::Kind::kOverride, K::Direction::kBack});
        if (a == 'C') out.push_back({K::Kind::kOverride, K::Direction::kRight});
        if (a == 'D') out.push_back({K::Kind::kOverride, K::Direction::kLeft});
        i += 3;
      } else {
        ++i;  // A lone escape.
      }
      continue;
    }
    switch (c) {
      case ' ':
        out.push_back({K::Kind::kButton, {}, Button::kMain});
        break;
      case '+':
      case '=':
        out.push_back({K::Kind::kButton, {}, Button::kUp});
        break;
      case '-':
      case '_':
        out.push_back({K::Kind::kButton, {}, Button::kDown});
        break;
      case 'w':
        out.push_back({K::Kind::kAction, {}, Button::kMain, UserAction::kWhy});
        break;
      case 's':
        out.push_back({K::Kind::kAction, {}, Button::kMain, UserAction::kStatus});
        break;
      case 'm':
        out.push_back({K::Kind::kAction, {}, Button::kMain, UserAction::kMute});
        break;
      case 'x':
        out.push_back({K::Kind::kAction, {}, Button::kMain, UserAction::kStop});
        break;
      default:
        break;
    }
    ++i;
  }
  pending_.erase(0, i);
  return out;
}

}  // namespace idog::access
