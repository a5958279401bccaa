// The iRobot Create (original) Open Interface (../shared/specs/create_oi.md) as pure functions:
// command bytes out, sensor bytes in. The driver and the emulator share it; the tests check it
// byte for byte against the spec's worked examples.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "nav_core/common/drive_command.hpp"

namespace idog::devices::create {

using Bytes = std::vector<std::uint8_t>;

namespace opcode {
constexpr std::uint8_t kStart = 128, kBaud = 129, kSafe = 131, kFull = 132, kDrive = 137,
                       kLeds = 139, kSong = 140, kPlay = 141, kSensors = 142, kDriveDirect = 145,
                       kStream = 148, kQueryList = 149, kPauseResume = 150;
}  // namespace opcode

enum class OiMode : std::uint8_t { kOff = 0, kPassive = 1, kSafe = 2, kFull = 3 };
const char* ToString(OiMode mode);

Bytes Start();
Bytes Safe();
Bytes Full();
// Velocity clamped to -500..500 mm/s; radius clamped to -2000..2000 mm except the special
// values (straight 0x8000 / 0x7FFF, spin +1 / -1), which pass unchanged.
Bytes Drive(int velocity_mm_s, int radius_mm);
Bytes DriveDirect(int right_mm_s, int left_mm_s);  // Each clamped to -500..500.
Bytes Encode(const nav::DriveCommand& command);    // Drive or Drive Direct.
Bytes Leds(std::uint8_t bits, std::uint8_t power_colour, std::uint8_t power_intensity);
struct Note {
  std::uint8_t midi;          // 31..127.
  std::uint8_t sixtyfourths;  // Duration in 1/64 s.
};
Bytes Song(std::uint8_t number, const std::vector<Note>& notes);  // At most 16 notes.
Bytes Play(std::uint8_t number);
Bytes Sensors(std::uint8_t packet_id);
Bytes QueryList(const std::vector<std::uint8_t>& ids);
Bytes Stream(const std::vector<std::uint8_t>& ids);
Bytes PauseResume(bool resume);

// Data bytes of a sensor packet id (0..42); nullopt for unknown ids.
std::optional<int> PacketSize(std::uint8_t id);

// Everything the driver tracks from the sensor packets.
struct SensorState {
  bool bump_left = false, bump_right = false;
  bool wheel_drop_left = false, wheel_drop_right = false, wheel_drop_caster = false;
  bool cliff_left = false, cliff_front_left = false, cliff_front_right = false, cliff_right = false;
  bool wall = false, virtual_wall = false;
  std::uint8_t overcurrents = 0;
  std::uint8_t ir = 255;
  std::uint8_t buttons = 0;
  std::int16_t distance_mm = 0;  // Since the previous reading.
  std::int16_t angle_deg = 0;    // Since the previous reading, counter-clockwise.
  std::uint8_t charging_state = 0;
  std::uint16_t voltage_mv = 0;
  std::int16_t current_ma = 0;
  std::int8_t temperature_c = 0;
  std::uint16_t charge_mah = 0, capacity_mah = 0;
  OiMode oi_mode = OiMode::kOff;
  std::int16_t requested_velocity_mm_s = 0, requested_radius_mm = 0;
  std::int16_t requested_right_mm_s = 0, requested_left_mm_s = 0;

  bool AnyBump() const { return bump_left || bump_right; }
  bool AnyWheelDrop() const { return wheel_drop_left || wheel_drop_right || wheel_drop_caster; }
  bool AnyCliff() const {
    return cliff_left || cliff_front_left || cliff_front_right || cliff_right;
  }
  // Charge over capacity, 0..100; nullopt while the capacity is unknown.
  std::optional<int> BatteryPercent() const;
  bool operator==(const SensorState&) const = default;
};

// Decodes packet `id` from its data bytes into `state` (groups 0..6 included). False when the
// id is unknown or the size is wrong; `state` is then unchanged.
bool ApplyPacket(std::uint8_t id, const std::uint8_t* data, std::size_t size, SensorState& state);
// Encodes packet `id` of `state` (for the emulator).
Bytes EncodePacket(std::uint8_t id, const SensorState& state);

// A stream frame [19][n][id data...]...[checksum] whose bytes, header included, sum to 0 mod
// 256 (the rule real Create 1 firmware follows; spec 5).
Bytes EncodeStreamFrame(const std::vector<std::uint8_t>& ids, const SensorState& state);

// Reads stream frames out of a byte stream for a known list of packet ids: looks for the
// header 19 followed by the expected length, checks the checksum, resynchronises after
// garbage by moving one byte on. Counts what it throws away.
class StreamParser {
 public:
  explicit StreamParser(std::vector<std::uint8_t> ids);

  // Feeds bytes; each complete valid frame is applied to `state`, and the number of frames
  // applied is returned.
  int Feed(const std::uint8_t* data, std::size_t size, SensorState& state);
  int Feed(const Bytes& bytes, SensorState& state) {
    return Feed(bytes.data(), bytes.size(), state);
  }

  int bad_checksums() const { return bad_checksums_; }
  int bad_frames() const { return bad_frames_; }  // Right checksum, wrong ids or sizes.
  std::size_t skipped_bytes() const { return skipped_bytes_; }
  int frame_size() const { return frame_size_; }

 private:
  std::vector<std::uint8_t> ids_;
  int payload_size_ = 0;  // n-bytes.
  int frame_size_ = 0;    // Header, n, payload, checksum.
  Bytes buffer_;
  int bad_checksums_ = 0, bad_frames_ = 0;
  std::size_t skipped_bytes_ = 0;
};

}  // namespace idog::devices::create
