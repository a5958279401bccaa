// The Hokuyo URG-04LX driver: SCIP 2.0 over a serial port (USB CDC-ACM on the real sensor), on
// the caller's Boost.Asio executor. It owns no thread. Start-up follows the spec's checklist
// (../shared/specs/scip2.md, section 7): QT to stop any running measurement and to tell SCIP 1.1
// from 2.0 (switching with SCIP2.0 when needed), VV and II for the log, PP for the scan geometry
// (never hard-coded), then continuous MD over the whole range. Each scan is delivered with the
// host time of its arrival. A block with a bad line is dropped and counted; a stream that goes
// quiet is reported within `stall_timeout` and the port reopened; a vanished port (unplugged)
// is reported and reopened with exponential backoff until it returns. Stop() sends QT.
//
// Threading: every method and callback runs on the executor's thread (one io_context thread).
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

#include "devices/hokuyo/scip_codec.hpp"
#include "nav_core/laser/laser_scan.hpp"

namespace idog::devices::hokuyo {

struct UrgOptions {
  std::string port = "/dev/ttyACM0";  // Or a /dev/serial/by-id name.
  unsigned baud = 115200;             // Irrelevant on USB; RS-232C needs 115200 for 10 Hz.
  std::chrono::milliseconds stall_timeout{300};   // DESIGN.md: LIDAR stale after 0.3 s.
  std::chrono::milliseconds reply_timeout{1000};  // For each start-up reply.
  std::chrono::milliseconds reopen_min{200};      // Backoff after a failure, doubling...
  std::chrono::milliseconds reopen_max{5000};     // ...up to this.
};

struct UrgStats {
  long scans = 0;
  long bad_scans = 0;   // Blocks dropped: bad sum, wrong count, bad characters.
  long unexpected = 0;  // Replies with unexpected echoes or status codes.
  long stalls = 0;
  long disconnects = 0;
  long opens = 0;         // Successful start-ups.
  int dropped_lines = 0;  // Oversized garbage lines.
};

class UrgDriver {
 public:
  enum class EventKind {
    kStreaming,    // Start-up done; scans follow. Message: model, firmware, serial.
    kStalled,      // No scan for stall_timeout; reopening.
    kLost,         // The port failed or vanished; reopening with backoff.
    kOpenFailed,   // The port could not be opened or the sensor did not answer.
    kBadScan,      // A block was dropped (the first of each burst is reported).
    kSensorError,  // The sensor answered with an error status.
  };
  struct Event {
    EventKind kind;
    std::string message;
  };
  using ScanCallback = std::function<void(const nav::LaserScan&)>;
  using EventCallback = std::function<void(const Event&)>;

  UrgDriver(boost::asio::any_io_executor executor, UrgOptions options, ScanCallback on_scan,
            EventCallback on_event);
  ~UrgDriver();
  UrgDriver(const UrgDriver&) = delete;
  UrgDriver& operator=(const UrgDriver&) = delete;

  void Start();
  // Sends QT (so the laser goes off) and closes the port; no callbacks after it returns.
  void Stop();

  bool streaming() const { return phase_ == Phase::kStreaming; }
  const UrgStats& stats() const { return stats_; }
  std::optional<nav::ScanGeometry> geometry() const { return geometry_; }

 private:
  enum class Phase { kIdle, kProbe, kSwitch, kVersion, kParameters, kStatus, kStartMd, kStreaming };

  void Open();
  void Fail(EventKind kind, const std::string& why);
  void Send(std::string command);
  void ReadNext();
  void Handle(const Reply& reply);
  void Expect(Phase phase, std::string command, std::chrono::milliseconds timeout);
  void ArmDeadline(std::chrono::milliseconds timeout);
  void Emit(EventKind kind, std::string message);

  boost::asio::any_io_executor executor_;
  UrgOptions options_;
  ScanCallback on_scan_;
  EventCallback on_event_;
  boost::asio::serial_port port_;
  boost::asio::steady_timer deadline_, reopen_timer_;
  std::array<char, 4096> buffer_{};
  devices::WriteQueue<boost::asio::serial_port, std::string> writes_{
      port_, [this](const boost::system::error_code& e) {
        if (stopped_) return;
        ++stats_.disconnects;
        Fail(EventKind::kLost, "writing to the laser scanner failed: " + e.message());
      }};
  ReplyParser parser_;
  Phase phase_ = Phase::kIdle;
  bool stopped_ = true;
  std::chrono::milliseconds backoff_;
  std::optional<nav::ScanGeometry> geometry_;
  int first_step_ = 44, last_step_ = 725;
  std::string identity_;
  bool bad_burst_ = false;
  UrgStats stats_;
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);  // Handlers check it.
};

const char* ToString(UrgDriver::EventKind kind);

}  // namespace idog::devices::hokuyo
