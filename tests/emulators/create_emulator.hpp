// An iRobot Create (original) emulator on a pseudo-terminal: it decodes the Open Interface byte
// stream (../shared/specs/create_oi.md), tracks the OI mode as the robot does (actuator commands
// are ignored in Off and Passive; a cliff while driving forward or a wheel drop in Safe mode
// stops the motors and drops to Passive), answers Sensors and Query List, streams the requested
// packets every 15 ms with header-included checksums, and lets a test inject a bump, a wheel
// drop, a cliff, a low battery, garbage, a silent stream and a hang-up. It reports distance and
// angle (packets 19 and 20) from the motion it accepted, as if its wheels turned freely.
#pragma once

#include <utility>

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include <boost/asio.hpp>

#include "devices/common/write_queue.hpp"

#include "devices/create/oi_codec.hpp"
#include "tests/emulators/pty.hpp"

namespace idog::testing {

struct CreateEmulatorOptions {
  std::string link;
  std::chrono::milliseconds frame_period{15};
};

class CreateEmulator {
 public:
  CreateEmulator(boost::asio::any_io_executor executor, CreateEmulatorOptions options);

  bool Start();
  std::string path() const;

  void SetBump(bool left, bool right);
  void SetWheelDrop(bool dropped);
  void SetCliff(bool cliff);
  void SetBattery(std::uint16_t charge_mah, std::uint16_t capacity_mah);
  void InjectGarbage(const std::vector<std::uint8_t>& bytes);
  void SilenceStream(bool silent);
  void HangUp();
  bool Reappear();

  devices::create::OiMode mode() const { return state_.oi_mode; }
  // The motion last commanded and accepted (Drive or Drive Direct).
  int velocity_mm_s() const { return velocity_; }
  int radius_mm() const { return radius_; }
  bool direct() const { return direct_; }
  int right_mm_s() const { return right_; }
  int left_mm_s() const { return left_; }
  bool moving() const { return direct_ ? (right_ != 0 || left_ != 0) : velocity_ != 0; }
  bool streaming() const { return streaming_ && !paused_; }
  const std::vector<std::uint8_t>& received() const { return received_; }
  long drives_ignored() const { return drives_ignored_; }
  long drive_commands() const { return drive_commands_; }
  // Every Drive and Drive Direct the emulator acted on, in order.
  struct DriveRecord {
    bool direct;
    int velocity_mm_s, radius_mm, right_mm_s, left_mm_s;
    bool IsStop() const { return direct ? right_mm_s == 0 && left_mm_s == 0 : velocity_mm_s == 0; }
    // Any motion of the robot's centre forward (a spin in place has none).
    bool Forward() const {
      if (direct) return right_mm_s + left_mm_s > 0;
      return velocity_mm_s > 0 && radius_mm != 1 && radius_mm != -1;
    }
  };
  const std::vector<DriveRecord>& drives() const { return drives_; }

 private:
  void Read();
  void Consume();
  void Execute(const std::vector<std::uint8_t>& cmd);
  void Write(std::vector<std::uint8_t> bytes);
  void Tick();
  void Reflex();
  void Integrate(double dt_s);

  boost::asio::any_io_executor executor_;
  CreateEmulatorOptions options_;
  Pty pty_;
  boost::asio::steady_timer retry_, stream_timer_;
  std::array<std::uint8_t, 512> buffer_{};
  std::vector<std::uint8_t> pending_, received_;
  std::vector<DriveRecord> drives_;
  devices::WriteQueue<boost::asio::posix::stream_descriptor, std::vector<std::uint8_t>> writes_{
      pty_.master(), [this](const boost::system::error_code&) { writes_.Clear(); }};
  devices::create::SensorState state_;
  std::vector<std::uint8_t> stream_ids_;
  bool streaming_ = false, paused_ = false, silent_ = false;
  int velocity_ = 0, radius_ = -32768, right_ = 0, left_ = 0;
  bool direct_ = false;
  long drives_ignored_ = 0, drive_commands_ = 0;
  // Odometry from the accepted motion, with the sub-unit remainders carried from frame to
  // frame (a real Create 1 loses them: the spec's angle pitfall).
  double odometry_mm_ = 0, odometry_deg_ = 0;
  int generation_ = 0;
};

}  // namespace idog::testing
