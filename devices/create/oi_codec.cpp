#include "devices/create/oi_codec.hpp"

#include <algorithm>
#include <array>

namespace idog::devices::create {
namespace {

std::uint8_t Hi(int v) {
  return static_cast<std::uint8_t>((static_cast<std::uint16_t>(v) >> 8) & 0xFF);
}
std::uint8_t Lo(int v) { return static_cast<std::uint8_t>(static_cast<std::uint16_t>(v) & 0xFF); }
std::int16_t S16(const std::uint8_t* p) { return static_cast<std::int16_t>((p[0] << 8) | p[1]); }
std::uint16_t U16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }
// Appends byte by byte: GCC 12's -Warray-bounds misfires on vector::insert after a short
// initialiser list.
void Append(Bytes& to, const Bytes& from) {
  to.reserve(to.size() + from.size());
  for (std::uint8_t b : from) to.push_back(b);
}
void Append(Bytes& to, const std::vector<std::uint8_t>::const_iterator first,
            const std::vector<std::uint8_t>::const_iterator last) {
  for (auto it = first; it != last; ++it) to.push_back(*it);
}
void Put16(Bytes& b, int v) {
  b.push_back(Hi(v));
  b.push_back(Lo(v));
}

// Sizes of packets 0..42 (spec 4).
constexpr std::array<int, 43> kSizes = {26, 10, 6, 10, 14, 12, 52, 1, 1, 1, 1, 1, 1, 1, 1,
                                        1,  1,  1, 1,  2,  2,  1,  2, 2, 1, 2, 2, 2, 2, 2,
                                        2,  2,  1, 2,  1,  1,  1,  1, 1, 2, 2, 2, 2};
// Members of the group packets.
std::pair<int, int> GroupRange(std::uint8_t id) {
  switch (id) {
    case 0:
      return {7, 26};
    case 1:
      return {7, 16};
    case 2:
      return {17, 20};
    case 3:
      return {21, 26};
    case 4:
      return {27, 34};
    case 5:
      return {35, 42};
    case 6:
      return {7, 42};
    default:
      return {0, -1};
  }
}

}  // namespace

const char* ToString(OiMode mode) {
  switch (mode) {
    case OiMode::kOff:
      return "off";
    case OiMode::kPassive:
      return "passive";
    case OiMode::kSafe:
      return "safe";
    case OiMode::kFull:
      return "full";
  }
  return "?";
}

Bytes Start() { return {opcode::kStart}; }
Bytes Safe() { return {opcode::kSafe}; }
Bytes Full() { return {opcode::kFull}; }

Bytes Drive(int velocity_mm_s, int radius_mm) {
  const int v = std::clamp(velocity_mm_s, -nav::kMaxVelocityMmS, nav::kMaxVelocityMmS);
  int r = radius_mm;
  const bool special = r == nav::kRadiusStraight || r == 32768 || r == 32767 || r == 1 || r == -1;
  if (!special) r = std::clamp(r, -nav::kMaxRadiusMm, nav::kMaxRadiusMm);
  Bytes b = {opcode::kDrive};
  Put16(b, v);
  Put16(b, r);
  return b;
}

Bytes DriveDirect(int right_mm_s, int left_mm_s) {
  Bytes b = {opcode::kDriveDirect};
  Put16(b, std::clamp(right_mm_s, -500, 500));
  Put16(b, std::clamp(left_mm_s, -500, 500));
  return b;
}

Bytes Encode(const nav::DriveCommand& c) {
  if (c.kind == nav::DriveCommand::Kind::kDirect) return DriveDirect(c.right_mm_s, c.left_mm_s);
  return Drive(c.velocity_mm_s, c.radius_mm);
}

Bytes Leds(std::uint8_t bits, std::uint8_t colour, std::uint8_t intensity) {
  return {opcode::kLeds, bits, colour, intensity};
}

Bytes Song(std::uint8_t number, const std::vector<Note>& notes) {
  const std::size_t n = std::min<std::size_t>(notes.size(), 16);
  Bytes b = {opcode::kSong, static_cast<std::uint8_t>(number & 0x0F), static_cast<std::uint8_t>(n)};
  for (std::size_t i = 0; i < n; ++i) {
    b.push_back(std::clamp<std::uint8_t>(notes[i].midi, 31, 127));
    b.push_back(notes[i].sixtyfourths);
  }
  return b;
}

Bytes Play(std::uint8_t number) {
  return {opcode::kPlay, static_cast<std::uint8_t>(number & 0x0F)};
}
Bytes Sensors(std::uint8_t id) { return {opcode::kSensors, id}; }

Bytes QueryList(const std::vector<std::uint8_t>& ids) {
  Bytes b = {opcode::kQueryList, static_cast<std::uint8_t>(ids.size())};
  Append(b, ids.begin(), ids.end());
  return b;
}

Bytes Stream(const std::vector<std::uint8_t>& ids) {
  Bytes b = {opcode::kStream, static_cast<std::uint8_t>(ids.size())};
  Append(b, ids.begin(), ids.end());
  return b;
}

Bytes PauseResume(bool resume) {
  return {opcode::kPauseResume, static_cast<std::uint8_t>(resume ? 1 : 0)};
}

std::optional<int> PacketSize(std::uint8_t id) {
  if (id >= kSizes.size()) return std::nullopt;
  return kSizes[id];
}

std::optional<int> SensorState::BatteryPercent() const {
  if (capacity_mah == 0) return std::nullopt;
  return std::clamp(static_cast<int>((100L * charge_mah + capacity_mah / 2) / capacity_mah), 0,
                    100);
}

bool ApplyPacket(std::uint8_t id, const std::uint8_t* d, std::size_t size, SensorState& s) {
  const auto expected = PacketSize(id);
  if (!expected || static_cast<std::size_t>(*expected) != size) return false;
  const auto [first, last] = GroupRange(id);
  if (first > 0) {
    SensorState copy = s;
    std::size_t off = 0;
    for (int m = first; m <= last; ++m) {
      const auto n = static_cast<std::size_t>(kSizes[static_cast<std::size_t>(m)]);
      ApplyPacket(static_cast<std::uint8_t>(m), d + off, n, copy);
      off += n;
    }
    s = copy;
    return true;
  }
  switch (id) {
    case 7:
      s.bump_right = d[0] & 1;
      s.bump_left = d[0] & 2;
      s.wheel_drop_right = d[0] & 4;
      s.wheel_drop_left = d[0] & 8;
      s.wheel_drop_caster = d[0] & 16;
      break;
    case 8:
      s.wall = d[0];
      break;
    case 9:
      s.cliff_left = d[0];
      break;
    case 10:
      s.cliff_front_left = d[0];
      break;
    case 11:
      s.cliff_front_right = d[0];
      break;
    case 12:
      s.cliff_right = d[0];
      break;
    case 13:
      s.virtual_wall = d[0];
      break;
    case 14:
      s.overcurrents = d[0];
      break;
    case 17:
      s.ir = d[0];
      break;
    case 18:
      s.buttons = d[0];
      break;
    case 19:
      s.distance_mm = S16(d);
      break;
    case 20:
      s.angle_deg = S16(d);
      break;
    case 21:
      s.charging_state = d[0];
      break;
    case 22:
      s.voltage_mv = U16(d);
      break;
    case 23:
      s.current_ma = S16(d);
      break;
    case 24:
      s.temperature_c = static_cast<std::int8_t>(d[0]);
      break;
    case 25:
      s.charge_mah = U16(d);
      break;
    case 26:
      s.capacity_mah = U16(d);
      break;
    case 35:
      s.oi_mode = static_cast<OiMode>(std::min<std::uint8_t>(d[0], 3));
      break;
    case 39:
      s.requested_velocity_mm_s = S16(d);
      break;
    case 40:
      s.requested_radius_mm = S16(d);
      break;
    case 41:
      s.requested_right_mm_s = S16(d);
      break;
    case 42:
      s.requested_left_mm_s = S16(d);
      break;
    default:
      break;  // Signals and inputs the guide does not use (15, 16, 27-34, 36-38).
  }
  return true;
}

Bytes EncodePacket(std::uint8_t id, const SensorState& s) {
  Bytes b;
  const auto [first, last] = GroupRange(id);
  if (first > 0) {
    for (int m = first; m <= last; ++m) {
      const Bytes part = EncodePacket(static_cast<std::uint8_t>(m), s);
      Append(b, part);
    }
    return b;
  }
  switch (id) {
    case 7:
      b.push_back(static_cast<std::uint8_t>(s.bump_right | s.bump_left << 1 |
                                            s.wheel_drop_right << 2 | s.wheel_drop_left << 3 |
                                            s.wheel_drop_caster << 4));
      break;
    case 8:
      b.push_back(s.wall);
      break;
    case 9:
      b.push_back(s.cliff_left);
      break;
    case 10:
      b.push_back(s.cliff_front_left);
      break;
    case 11:
      b.push_back(s.cliff_front_right);
      break;
    case 12:
      b.push_back(s.cliff_right);
      break;
    case 13:
      b.push_back(s.virtual_wall);
      break;
    case 14:
      b.push_back(s.overcurrents);
      break;
    case 17:
      b.push_back(s.ir);
      break;
    case 18:
      b.push_back(s.buttons);
      break;
    case 19:
      Put16(b, s.distance_mm);
      break;
    case 20:
      Put16(b, s.angle_deg);
      break;
    case 21:
      b.push_back(s.charging_state);
      break;
    case 22:
      Put16(b, s.voltage_mv);
      break;
    case 23:
      Put16(b, s.current_ma);
      break;
    case 24:
      b.push_back(static_cast<std::uint8_t>(s.temperature_c));
      break;
    case 25:
      Put16(b, s.charge_mah);
      break;
    case 26:
      Put16(b, s.capacity_mah);
      break;
    case 35:
      b.push_back(static_cast<std::uint8_t>(s.oi_mode));
      break;
    case 39:
      Put16(b, s.requested_velocity_mm_s);
      break;
    case 40:
      Put16(b, s.requested_radius_mm);
      break;
    case 41:
      Put16(b, s.requested_right_mm_s);
      break;
    case 42:
      Put16(b, s.requested_left_mm_s);
      break;
    default: {
      const auto n = PacketSize(id);
      b.assign(static_cast<std::size_t>(n.value_or(0)), 0);
      break;
    }
  }
  return b;
}

Bytes EncodeStreamFrame(const std::vector<std::uint8_t>& ids, const SensorState& s) {
  Bytes payload;
  for (std::uint8_t id : ids) {
    payload.push_back(id);
    const Bytes data = EncodePacket(id, s);
    Append(payload, data);
  }
  Bytes frame = {19, static_cast<std::uint8_t>(payload.size())};
  Append(frame, payload);
  unsigned sum = 0;
  for (std::uint8_t b : frame) sum += b;
  frame.push_back(static_cast<std::uint8_t>((256 - (sum & 0xFF)) & 0xFF));
  return frame;
}

StreamParser::StreamParser(std::vector<std::uint8_t> ids) : ids_(std::move(ids)) {
  for (std::uint8_t id : ids_) payload_size_ += 1 + PacketSize(id).value_or(0);
  frame_size_ = payload_size_ + 3;
}

int StreamParser::Feed(const std::uint8_t* data, std::size_t size, SensorState& state) {
  buffer_.insert(buffer_.end(), data, data + size);
  int applied = 0;
  std::size_t pos = 0;
  const auto frame = static_cast<std::size_t>(frame_size_);
  while (buffer_.size() - pos >= 2) {
    if (buffer_[pos] != 19 || buffer_[pos + 1] != payload_size_) {
      ++pos;
      ++skipped_bytes_;
      continue;
    }
    if (buffer_.size() - pos < frame) break;  // Wait for the rest.
    unsigned sum = 0;
    for (std::size_t i = 0; i < frame; ++i) sum += buffer_[pos + i];
    if ((sum & 0xFF) != 0) {
      ++bad_checksums_;
      ++pos;  // Perhaps a 19 inside data: look again from the next byte.
      ++skipped_bytes_;
      continue;
    }
    // Walk the payload: each id must be the expected one, with its data.
    SensorState next = state;
    std::size_t off = pos + 2;
    bool ok = true;
    for (std::uint8_t id : ids_) {
      const auto n = static_cast<std::size_t>(PacketSize(id).value_or(0));
      if (buffer_[off] != id || !ApplyPacket(id, &buffer_[off + 1], n, next)) {
        ok = false;
        break;
      }
      off += 1 + n;
    }
    if (!ok) {
      ++bad_frames_;
      ++pos;
      ++skipped_bytes_;
      continue;
    }
    state = next;
    ++applied;
    pos += frame;
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(pos));
  if (buffer_.size() > 4 * frame + 64) {  // Never grow without bound on garbage.
    skipped_bytes_ += buffer_.size() - frame;
    buffer_.erase(buffer_.begin(), buffer_.end() - static_cast<std::ptrdiff_t>(frame));
  }
  return applied;
}

}  // namespace idog::devices::create
