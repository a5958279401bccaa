// The iRobot Create driver: the Open Interface over a serial port (57600 8N1), on the caller's
// Boost.Asio executor; it owns no thread. Start-up: Start, then Safe (or Full when asked), then
// a sensor stream (every 15 ms) of the packets the guide needs: bumps and wheel drops, the four
// cliffs, OI mode, voltage, current, charge and capacity. Every frame updates the state; every
// change that matters (a bump, a wheel drop, a cliff, the mode, the battery percent) is an
// event. A watchdog sends a stop when no drive command has come for `watchdog` (the OI has
// none of its own), and every shutdown path stops the wheels. A vanished port is reported and
// reopened with backoff. After a Safe-mode reflex (cliff, wheel drop) drops the robot to
// Passive, the next drive command re-enters Safe first.
#pragma once

#include <utility>  // Before Asio under C++20 with Boost 1.74.

#include <array>
#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <boost/asio.hpp>

#include "devices/common/write_queue.hpp"

#include "devices/create/oi_codec.hpp"
#include "nav_core/common/drive_command.hpp"

namespace idog::devices::create {

struct CreateOptions {
  std::string port = "/dev/ttyUSB0";
  unsigned baud = 57600;
  bool full_mode = false;                         // Full turns the safety reflexes off.
  std::chrono::milliseconds watchdog{300};        // DESIGN.md: stop after 0.3 s without a command.
  std::chrono::milliseconds stream_timeout{300};  // No sensor frame for this long: stale.
  std::chrono::milliseconds reopen_min{200};
  std::chrono::milliseconds reopen_max{5000};
};

struct CreateStats {
  long frames = 0;
  long bad_checksums = 0;
  long bad_frames = 0;
  long skipped_bytes = 0;
  long watchdog_stops = 0;
  long disconnects = 0;
  long opens = 0;
  long drive_commands = 0;
};

class CreateDriver {
 public:
  enum class EventKind {
    kReady,  // Start-up done, sensors streaming.
    kBump,
    kBumpCleared,
    kWheelDrop,
    kWheelDropCleared,
    kCliff,
    kCliffCleared,
    kModeChanged,   // The OI mode is not the one asked for (a Safe reflex, a button).
    kBattery,       // The battery percent changed (message: the percent).
    kWatchdogStop,  // No drive command for `watchdog`: stopped.
    kStale,         // No sensor frame for `stream_timeout`; reopening.
    kLost,          // The port failed or vanished; reopening with backoff.
    kOpenFailed,
  };
  struct Event {
    EventKind kind;
    std::string message;
  };
  using StateCallback = std::function<void(const SensorState&)>;
  using EventCallback = std::function<void(const Event&)>;

  CreateDriver(boost::asio::any_io_executor executor, CreateOptions options, StateCallback on_state,
               EventCallback on_event);
  ~CreateDriver();  // Stops the wheels.
  CreateDriver(const CreateDriver&) = delete;
  CreateDriver& operator=(const CreateDriver&) = delete;

  void Start();
  // Sends the command now (re-entering Safe/Full first if the robot fell to Passive) and re-arms
  // the watchdog. Ignored while not connected.
  void Drive(const nav::DriveCommand& command);
  void PlaySong(std::uint8_t number, const std::vector<Note>& notes);
  // Stops and puts the OI in Passive mode: the motors are released and the robot can be pushed.
  // The next drive command re-enters Safe (or Full).
  void ReleaseMotors();
  // Stops the wheels, pauses the stream, closes the port; no callbacks after it returns.
  void Stop();

  bool ready() const { return ready_; }
  const SensorState& state() const { return state_; }
  const CreateStats& stats() const { return stats_; }

 private:
  void Open();
  void Fail(EventKind kind, const std::string& why);
  void Send(Bytes bytes);
  void ReadNext();
  void OnFrame(const SensorState& before);
  void ArmStreamDeadline();
  void ArmWatchdog();
  void Emit(EventKind kind, std::string message);
  void StopNow();  // Synchronous stop bytes, for shutdown paths.

  boost::asio::any_io_executor executor_;
  CreateOptions options_;
  StateCallback on_state_;
  EventCallback on_event_;
  boost::asio::serial_port port_;
  boost::asio::steady_timer stream_deadline_, watchdog_, reopen_timer_;
  std::array<std::uint8_t, 1024> buffer_{};
  devices::WriteQueue<boost::asio::serial_port, Bytes> writes_{
      port_, [this](const boost::system::error_code& e) {
        if (stopped_) return;
        ++stats_.disconnects;
        Fail(EventKind::kLost, "writing to the robot base failed: " + e.message());
      }};
  std::vector<std::uint8_t> ids_;
  StreamParser parser_;
  SensorState state_;
  bool stopped_ = true, ready_ = false, moving_ = false;
  std::optional<int> battery_percent_;
  std::chrono::milliseconds backoff_;
  CreateStats stats_;
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);
};

const char* ToString(CreateDriver::EventKind kind);

}  // namespace idog::devices::create
