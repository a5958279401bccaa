#include "tests/emulators/create_emulator.hpp"

#include <numbers>
#include <cmath>

namespace idog::testing {
namespace {

namespace asio = boost::asio;
using devices::create::OiMode;

// Data bytes after an opcode; -1 = variable (decided from the bytes so far), -2 = unknown.
int DataBytes(const std::vector<std::uint8_t>& c) {
  switch (c[0]) {
    case 128:
    case 130:
    case 131:
    case 132:
    case 134:
    case 135:
    case 143:
    case 153:
    case 154:
      return 0;
    case 129:
    case 136:
    case 138:
    case 141:
    case 142:
    case 147:
    case 150:
    case 151:
    case 155:
    case 158:
      return 1;
    case 156:
    case 157:
      return 2;
    case 139:
    case 144:
      return 3;
    case 137:
    case 145:
      return 4;
    case 140:
      return c.size() >= 3 ? 2 + 2 * c[2] : -1;  // Song: number, length, notes.
    case 148:
    case 149:
    case 152:
      return c.size() >= 2 ? 1 + c[1] : -1;  // N, then N bytes.
    default:
      return -2;
  }
}

std::int16_t S16(std::uint8_t hi, std::uint8_t lo) {
  return static_cast<std::int16_t>((hi << 8) | lo);
}

}  // namespace

CreateEmulator::CreateEmulator(asio::any_io_executor executor, CreateEmulatorOptions options)
    : executor_(executor),
      options_(std::move(options)),
      pty_(executor),
      retry_(executor),
      stream_timer_(executor) {
  state_.voltage_mv = 15850;
  state_.current_ma = -1290;
  state_.temperature_c = 27;
  state_.charge_mah = 2650;
  state_.capacity_mah = 2702;
}

bool CreateEmulator::Start() {
  if (!pty_.Open(options_.link)) return false;
  Read();
  return true;
}

std::string CreateEmulator::path() const {
  return options_.link.empty() ? pty_.slave_path() : options_.link;
}

void CreateEmulator::Read() {
  const int gen = generation_;
  pty_.master().async_read_some(
      asio::buffer(buffer_), [this, gen](const boost::system::error_code& e, std::size_t n) {
        if (gen != generation_) return;
        if (e) {
          if (e == asio::error::operation_aborted || !pty_.is_open()) return;
          retry_.expires_after(std::chrono::milliseconds(10));
          retry_.async_wait([this, gen](const boost::system::error_code& te) {
            if (!te && gen == generation_) Read();
          });
          return;
        }
        for (std::size_t i = 0; i < n; ++i) {
          received_.push_back(buffer_[i]);
          pending_.push_back(buffer_[i]);
        }
        Consume();
        Read();
      });
}

void CreateEmulator::Consume() {
  std::size_t pos = 0;
  while (pos < pending_.size()) {
    std::vector<std::uint8_t> cmd(pending_.begin() + static_cast<std::ptrdiff_t>(pos),
                                  pending_.end());
    int need = DataBytes(cmd);
    if (need == -2) {  // Not an opcode: the robot ignores it.
      ++pos;
      continue;
    }
    if (need == -1) break;  // Wait for the length byte.
    if (cmd.size() < static_cast<std::size_t>(need) + 1) break;
    cmd.resize(static_cast<std::size_t>(need) + 1);
    Execute(cmd);
    pos += cmd.size();
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(pos));
}

void CreateEmulator::Execute(const std::vector<std::uint8_t>& c) {
  const bool actuators = state_.oi_mode == OiMode::kSafe || state_.oi_mode == OiMode::kFull;
  const bool awake = state_.oi_mode != OiMode::kOff;
  switch (c[0]) {
    case 128:
      state_.oi_mode = OiMode::kPassive;
      break;
    case 130:
    case 131:
      if (awake) state_.oi_mode = OiMode::kSafe;
      break;
    case 132:
      if (awake) state_.oi_mode = OiMode::kFull;
      break;
    case 137:
    case 145:
      ++drive_commands_;
      if (!actuators) {
        ++drives_ignored_;
        break;
      }
      direct_ = c[0] == 145;
      if (direct_) {
        right_ = S16(c[1], c[2]);
        left_ = S16(c[3], c[4]);
      } else {
        velocity_ = S16(c[1], c[2]);
        radius_ = S16(c[3], c[4]);
      }
      state_.requested_velocity_mm_s = static_cast<std::int16_t>(velocity_);
      state_.requested_radius_mm = static_cast<std::int16_t>(radius_);
      drives_.push_back({direct_, velocity_, radius_, right_, left_});
      Reflex();
      break;
    case 142:
      if (awake) Write(devices::create::EncodePacket(c[1], state_));
      break;
    case 149:
      if (awake) {
        std::vector<std::uint8_t> out;
        for (std::size_t i = 2; i < c.size(); ++i) {
          for (std::uint8_t b : devices::create::EncodePacket(c[i], state_)) out.push_back(b);
        }
        Write(out);
      }
      break;
    case 148:
      if (awake) {
        stream_ids_.assign(c.begin() + 2, c.end());
        streaming_ = !stream_ids_.empty();
        paused_ = false;
        stream_timer_.cancel();
        if (streaming_) {
          stream_timer_.expires_after(options_.frame_period);
          Tick();
        }
      }
      break;
    case 150:
      paused_ = c[1] == 0;
      if (!paused_ && streaming_) {
        stream_timer_.cancel();
        stream_timer_.expires_after(options_.frame_period);
        Tick();
      }
      break;
    default:
      break;  // LEDs, songs and the rest change nothing the tests look at.
  }
}

void CreateEmulator::Reflex() {
  // Safe mode (spec 2): a wheel drop, or a cliff while driving forward, stops the motors and
  // drops the OI to Passive. Bumps do not.
  if (state_.oi_mode != OiMode::kSafe) return;
  const bool forward = direct_ ? (right_ + left_ > 0) : velocity_ > 0;
  if (state_.AnyWheelDrop() || (state_.AnyCliff() && forward)) {
    velocity_ = right_ = left_ = 0;
    state_.oi_mode = OiMode::kPassive;
  }
}

void CreateEmulator::Write(std::vector<std::uint8_t> bytes) { writes_.Push(std::move(bytes)); }

void CreateEmulator::Tick() {
  const int gen = generation_;
  stream_timer_.async_wait([this, gen](const boost::system::error_code& e) {
    if (e || gen != generation_ || !streaming_ || paused_) return;
    stream_timer_.expires_at(stream_timer_.expiry() + options_.frame_period);
    Integrate(std::chrono::duration<double>(options_.frame_period).count());
    if (!silent_) Write(devices::create::EncodeStreamFrame(stream_ids_, state_));
    // Streaming resets the distance and angle counters every frame.
    state_.distance_mm = 0;
    state_.angle_deg = 0;
    Tick();
  });
}

void CreateEmulator::Integrate(double dt_s) {
  constexpr double kWheelBaseMm = 258;
  const auto mode = state_.oi_mode;
  if (mode != devices::create::OiMode::kSafe && mode != devices::create::OiMode::kFull) return;
  double forward = 0, yaw_rate = 0;  // mm/s, rad/s.
  if (direct_) {
    forward = (right_ + left_) / 2.0;
    yaw_rate = (right_ - left_) / kWheelBaseMm;
  } else if (radius_ == 1 || radius_ == -1) {
    yaw_rate = radius_ * velocity_ / (kWheelBaseMm / 2);
  } else if (radius_ == -32768 || radius_ == 32767) {
    forward = velocity_;
  } else {
    forward = velocity_;
    yaw_rate = velocity_ / static_cast<double>(radius_);
  }
  odometry_mm_ += forward * dt_s;
  odometry_deg_ += yaw_rate * dt_s * 180 / std::numbers::pi;
  const double mm = std::trunc(odometry_mm_), deg = std::trunc(odometry_deg_);
  odometry_mm_ -= mm;
  odometry_deg_ -= deg;
  state_.distance_mm = static_cast<std::int16_t>(state_.distance_mm + mm);
  state_.angle_deg = static_cast<std::int16_t>(state_.angle_deg + deg);
}

void CreateEmulator::SetBump(bool left, bool right) {
  state_.bump_left = left;
  state_.bump_right = right;
}

void CreateEmulator::SetWheelDrop(bool dropped) {
  state_.wheel_drop_left = state_.wheel_drop_right = dropped;
  Reflex();
}

void CreateEmulator::SetCliff(bool cliff) {
  state_.cliff_front_left = state_.cliff_front_right = cliff;
  Reflex();
}

void CreateEmulator::SetBattery(std::uint16_t charge, std::uint16_t capacity) {
  state_.charge_mah = charge;
  state_.capacity_mah = capacity;
}

void CreateEmulator::InjectGarbage(const std::vector<std::uint8_t>& bytes) { Write(bytes); }

void CreateEmulator::SilenceStream(bool silent) { silent_ = silent; }

void CreateEmulator::HangUp() {
  ++generation_;
  streaming_ = false;
  stream_timer_.cancel();
  retry_.cancel();
  writes_.Clear();
  pending_.clear();
  pty_.Close();
  state_.oi_mode = OiMode::kOff;  // As if the cable were pulled and the robot power-cycled.
  velocity_ = right_ = left_ = 0;
}

bool CreateEmulator::Reappear() { return Start(); }

}  // namespace idog::testing
