#include "devices/handle/input_events.hpp"

#include <libevdev/libevdev.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace idog::devices::handle {
namespace {
constexpr long long kMaxEventSeconds = 1LL << 32;  // 136 years, and 4.3e18 ns: fits int64.
}  // namespace

std::vector<KeyChange> InputEventDecoder::Feed(const void* data, std::size_t size) {
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  pending_.insert(pending_.end(), bytes, bytes + size);
  std::vector<KeyChange> out;
  std::size_t pos = 0;
  while (pending_.size() - pos >= sizeof(input_event)) {
    input_event ev;
    std::memcpy(&ev, pending_.data() + pos, sizeof ev);
    pos += sizeof ev;
    if (ev.type != EV_KEY) continue;
    KeyChange k;
    k.code = ev.code;
    k.pressed = ev.value != 0;
    k.repeat = ev.value == 2;
    // The kernel's time stamp, when it is one: any bytes may arrive here (a pipe, a broken
    // device), and seconds near 2^63 overflow nanoseconds (found by fuzz_input). Out of
    // range, the time is unknown (0); the handle module times gestures by arrival anyway.
    const auto sec = static_cast<long long>(ev.input_event_sec);
    const auto usec = static_cast<long long>(ev.input_event_usec);
    if (sec >= 0 && sec < kMaxEventSeconds && usec >= 0 && usec < 1'000'000) {
      k.at = std::chrono::seconds(sec) + std::chrono::microseconds(usec);
    }
    out.push_back(k);
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(pos));
  return out;
}

std::optional<std::uint16_t> KeyCodeFromName(const std::string& name) {
  const int code = libevdev_event_code_from_name(EV_KEY, name.c_str());
  if (code < 0) return std::nullopt;
  return static_cast<std::uint16_t>(code);
}

ff_effect EncodeRumble(const Rumble& p, std::int16_t id) {
  ff_effect e;
  std::memset(&e, 0, sizeof e);
  e.type = FF_RUMBLE;
  e.id = id;
  auto mag = [](double v) {
    return static_cast<std::uint16_t>(std::lround(std::clamp(v, 0.0, 1.0) * 0xFFFF));
  };
  e.u.rumble.strong_magnitude = mag(p.strong);
  e.u.rumble.weak_magnitude = mag(p.weak);
  e.replay.length = static_cast<std::uint16_t>(std::clamp(p.length_ms, 0, 0x7FFF));
  e.replay.delay = static_cast<std::uint16_t>(std::clamp(p.start_ms, 0, 0x7FFF));
  return e;
}

}  // namespace idog::devices::handle
