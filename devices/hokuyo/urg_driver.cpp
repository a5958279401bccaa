#include "devices/hokuyo/urg_driver.hpp"

#include <algorithm>

#include "devices/common/serial.hpp"

namespace idog::devices::hokuyo {
namespace {
namespace asio = boost::asio;
}  // namespace

const char* ToString(UrgDriver::EventKind kind) {
  switch (kind) {
    case UrgDriver::EventKind::kStreaming:
      return "streaming";
    case UrgDriver::EventKind::kStalled:
      return "stalled";
    case UrgDriver::EventKind::kLost:
      return "lost";
    case UrgDriver::EventKind::kOpenFailed:
      return "open failed";
    case UrgDriver::EventKind::kBadScan:
      return "bad scan";
    case UrgDriver::EventKind::kSensorError:
      return "sensor error";
  }
  return "?";
}

UrgDriver::UrgDriver(asio::any_io_executor executor, UrgOptions options, ScanCallback on_scan,
                     EventCallback on_event)
    : executor_(executor),
      options_(std::move(options)),
      on_scan_(std::move(on_scan)),
      on_event_(std::move(on_event)),
      port_(executor),
      deadline_(executor),
      reopen_timer_(executor),
      backoff_(options_.reopen_min) {}

UrgDriver::~UrgDriver() {
  alive_.reset();
  boost::system::error_code ec;
  port_.close(ec);
}

void UrgDriver::Start() {
  stopped_ = false;
  Open();
}

void UrgDriver::Stop() {
  if (stopped_) return;
  stopped_ = true;
  deadline_.cancel();
  reopen_timer_.cancel();
  if (port_.is_open()) {
    // QT stops the measurement and switches the laser off. Written synchronously: the loop
    // may be about to end, and the sensor must not keep its laser on.
    boost::system::error_code ec;
    const std::string qt = QtCommand();
    asio::write(port_, asio::buffer(qt), ec);
    port_.close(ec);
  }
  phase_ = Phase::kIdle;
  writes_.Clear();
}

void UrgDriver::Emit(EventKind kind, std::string message) {
  if (on_event_ && !stopped_) on_event_({kind, std::move(message)});
}

void UrgDriver::Open() {
  if (stopped_) return;
  std::string holder;
  const boost::system::error_code ec = OpenSerial(port_, options_.port, options_.baud, &holder);
  if (ec) {
    Fail(EventKind::kOpenFailed,
         "cannot open the laser scanner at " + options_.port + ": " +
             (holder.empty() ? ec.message() : "it is in use by " + holder));
    return;
  }
  parser_.Clear();
  writes_.Clear();
  ReadNext();
  // Stop whatever the sensor was doing; its answer also tells SCIP 2.0 from SCIP 1.1.
  Expect(Phase::kProbe, QtCommand(), options_.reply_timeout);
}

void UrgDriver::Fail(EventKind kind, const std::string& why) {
  if (stopped_) return;
  boost::system::error_code ec;
  port_.close(ec);
  deadline_.cancel();
  phase_ = Phase::kIdle;
  Emit(kind, why + "; trying again in " + std::to_string(backoff_.count()) + " ms");
  reopen_timer_.expires_after(backoff_);
  backoff_ = std::min(options_.reopen_max, backoff_ * 2);
  std::weak_ptr<int> alive = alive_;
  reopen_timer_.async_wait([this, alive](const boost::system::error_code& e) {
    if (alive.expired() || e || stopped_) return;
    Open();
  });
}

void UrgDriver::Expect(Phase phase, std::string command, std::chrono::milliseconds timeout) {
  phase_ = phase;
  Send(std::move(command));
  ArmDeadline(timeout);
}

void UrgDriver::ArmDeadline(std::chrono::milliseconds timeout) {
  deadline_.expires_after(timeout);
  std::weak_ptr<int> alive = alive_;
  deadline_.async_wait([this, alive](const boost::system::error_code& e) {
    if (alive.expired() || e || stopped_) return;
    if (phase_ == Phase::kStreaming) {
      ++stats_.stalls;
      Fail(EventKind::kStalled,
           "no laser scan for " + std::to_string(options_.stall_timeout.count()) + " ms");
    } else {
      Fail(EventKind::kOpenFailed, "the laser scanner at " + options_.port + " does not answer");
    }
  });
}

void UrgDriver::Send(std::string command) { writes_.Push(std::move(command)); }

void UrgDriver::ReadNext() {
  std::weak_ptr<int> alive = alive_;
  port_.async_read_some(
      asio::buffer(buffer_), [this, alive](const boost::system::error_code& e, std::size_t n) {
        if (alive.expired() || stopped_) return;
        if (e) {
          if (e != asio::error::operation_aborted && port_.is_open()) {
            ++stats_.disconnects;
            Fail(EventKind::kLost, "the laser scanner went away (" + e.message() + ")");
          }
          return;
        }
        parser_.Feed(std::string_view(buffer_.data(), n));
        stats_.dropped_lines = parser_.dropped_lines();
        while (auto reply = parser_.Next()) {
          Handle(*reply);
          if (!port_.is_open() || stopped_) return;
        }
        ReadNext();
      });
}

void UrgDriver::Handle(const Reply& r) {
  const std::string head = r.echo.substr(0, 2);
  switch (phase_) {
    case Phase::kProbe:
      if (head != "QT") return;  // The tail of a running stream: skip until the QT echo.
      if (r.status.size() == 1) {
        // A one-character status is SCIP 1.1 speaking: switch.
        Expect(Phase::kSwitch, Scip20Command(), options_.reply_timeout);
      } else {
        Expect(Phase::kVersion, VvCommand(), options_.reply_timeout);
      }
      return;
    case Phase::kSwitch:
      if (r.echo != "SCIP2.0") return;
      Expect(Phase::kVersion, VvCommand(), options_.reply_timeout);
      return;
    case Phase::kVersion: {
      if (head != "VV") return;
      const auto items = ParseInfo(r);
      identity_.clear();
      for (const char* k : {"PROD", "FIRM", "SERI"}) {
        if (items.count(k)) identity_ += (identity_.empty() ? "" : ", ") + items.at(k);
      }
      Expect(Phase::kParameters, PpCommand(), options_.reply_timeout);
      return;
    }
    case Phase::kParameters: {
      if (head != "PP") return;
      const GeometryResult g = GeometryFromPp(ParseInfo(r));
      if (!g.geometry) {
        Fail(EventKind::kOpenFailed, g.status.message());
        return;
      }
      geometry_ = g.geometry;
      first_step_ = g.geometry->first_step;
      last_step_ = g.last_step;
      Expect(Phase::kStatus, IiCommand(), options_.reply_timeout);
      return;
    }
    case Phase::kStatus: {
      if (head != "II") return;
      const auto items = ParseInfo(r);
      if (items.count("STAT")) identity_ += (identity_.empty() ? "" : "; ") + items.at("STAT");
      Expect(Phase::kStartMd, MdCommand(first_step_, last_step_, 1, 0, 0), options_.reply_timeout);
      return;
    }
    case Phase::kStartMd:
      if (head != "MD") return;
      if (r.status != "00") {
        ++stats_.unexpected;
        Fail(EventKind::kSensorError,
             "the laser scanner refused to measure (status " + r.status + ")");
        return;
      }
      phase_ = Phase::kStreaming;
      ++stats_.opens;
      backoff_ = options_.reopen_min;
      ArmDeadline(options_.stall_timeout);
      Emit(EventKind::kStreaming, identity_);
      return;
    case Phase::kStreaming: {
      if (head != "MD") {
        ++stats_.unexpected;
        return;
      }
      if (r.status != "99") {
        ++stats_.unexpected;
        Emit(EventKind::kSensorError, "the laser scanner reports status " + r.status);
        return;
      }
      const int n = ReadingCount(first_step_, last_step_, 1);
      const ScanDecode d = DecodeScan(r, n, 3);
      if (!d.block) {
        ++stats_.bad_scans;
        if (!bad_burst_) Emit(EventKind::kBadScan, "a laser scan was dropped: " + d.error);
        bad_burst_ = true;
        return;
      }
      bad_burst_ = false;
      ++stats_.scans;
      ArmDeadline(options_.stall_timeout);
      nav::LaserScan scan;
      scan.geometry = *geometry_;
      scan.ranges_mm = d.block->ranges_mm;
      scan.stamp = std::chrono::steady_clock::now().time_since_epoch();
      if (on_scan_) on_scan_(scan);
      return;
    }
    case Phase::kIdle:
      return;
  }
}

}  // namespace idog::devices::hokuyo
