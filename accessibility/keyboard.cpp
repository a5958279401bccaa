#include "accessibility/keyboard.hpp"

namespace idog::access {
namespace {
// No key's escape sequence is longer (F12 with modifiers: ESC [ 2 4 ; 8 ~).
constexpr std::size_t kMaxSequence = 16;
}  // namespace

std::vector<KeyboardCommand> KeyboardDecoder::Feed(const std::string& bytes) {
  using K = KeyboardCommand;
  std::vector<KeyboardCommand> out;
  pending_ += bytes;
  std::size_t i = 0;
  while (i < pending_.size()) {
    const char c = pending_[i];
    if (c == '\x1b') {
      // An escape sequence (arrows: ESC [ A or ESC O A, others ESC [ params final), or a lone
      // escape. Only a started sequence waits for more bytes: a key after a lone escape (or
      // Alt+key, which sends ESC key) is handled at once, above all `x`, stop at once.
      if (pending_.size() - i < 2) break;
      const char kind = pending_[i + 1];
      if (kind != '[' && kind != 'O') {
        ++i;  // A lone escape: drop it, the next key is a key.
        continue;
      }
      std::size_t end = i + 2;
      if (kind == '[') {
        // Parameter and intermediate bytes (0x20..0x3f), then a final byte (0x40..0x7e).
        while (end < pending_.size() && end - i <= kMaxSequence && pending_[end] >= 0x20 &&
               pending_[end] <= 0x3f) {
          ++end;
        }
      }
      if (end - i > kMaxSequence) {
        i = end;  // Not a sequence any terminal sends: drop it.
        continue;
      }
      if (end >= pending_.size()) break;  // Wait for the rest of the sequence.
      const char a = pending_[end];
      if (end == i + 2) {
        if (a == 'A') out.push_back({K::Kind::kOverride, K::Direction::kForward});
        if (a == 'B') out.push_back({K::Kind::kOverride, K::Direction::kBack});
        if (a == 'C') out.push_back({K::Kind::kOverride, K::Direction::kRight});
        if (a == 'D') out.push_back({K::Kind::kOverride, K::Direction::kLeft});
      }
      // A byte that cannot end a sequence (a control character, DEL) ends it unread.
      i = (a >= 0x40 && a <= 0x7e) ? end + 1 : end;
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
      case '<':
      case ',':
        out.push_back({K::Kind::kButton, {}, Button::kLeft});
        break;
      case '>':
      case '.':
        out.push_back({K::Kind::kButton, {}, Button::kRight});
        break;
      case 'w':
        out.push_back({K::Kind::kAction, {}, Button::kMain, UserAction::kWhy});
        break;
      case 's':
        out.push_back({K::Kind::kAction, {}, Button::kMain, UserAction::kStatus});
        break;
      case 'c':
        out.push_back({K::Kind::kAction, {}, Button::kMain, UserAction::kCheck});
        break;
      case 'm':
        out.push_back({K::Kind::kAction, {}, Button::kMain, UserAction::kMute});
        break;
      case 'x':
        out.push_back({K::Kind::kAction, {}, Button::kMain, UserAction::kStop});
        break;
      case 'n':
        out.push_back({K::Kind::kAction, {}, Button::kMain, UserAction::kNextPlace});
        break;
      case 'g':
        out.push_back({K::Kind::kAction, {}, Button::kMain, UserAction::kGoToPlace});
        break;
      case 'l':
        out.push_back({K::Kind::kAction, {}, Button::kMain, UserAction::kWhereAmI});
        break;
      case ']':
        out.push_back({K::Kind::kAction, {}, Button::kMain, UserAction::kLouder});
        break;
      case '[':
        out.push_back({K::Kind::kAction, {}, Button::kMain, UserAction::kQuieter});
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
