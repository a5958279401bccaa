#include "devices/create/create_driver.hpp"

#include "devices/create/crash_stop.hpp"

#include <algorithm>

#include "devices/common/serial.hpp"

namespace idog::devices::create {
namespace {
namespace asio = boost::asio;
// The packets streamed: bumps and wheel drops, cliffs, distance and angle (odometry; the
// stream resets them every frame), voltage, current, charge, capacity, mode.
const std::vector<std::uint8_t> kStreamIds = {7, 9, 10, 11, 12, 19, 20, 22, 23, 25, 26, 35};
}  // namespace

const char* ToString(CreateDriver::EventKind kind) {
  switch (kind) {
    case CreateDriver::EventKind::kReady:
      return "ready";
    case CreateDriver::EventKind::kBump:
      return "bump";
    case CreateDriver::EventKind::kBumpCleared:
      return "bump cleared";
    case CreateDriver::EventKind::kWheelDrop:
      return "wheel drop";
    case CreateDriver::EventKind::kWheelDropCleared:
      return "wheel drop cleared";
    case CreateDriver::EventKind::kCliff:
      return "cliff";
    case CreateDriver::EventKind::kCliffCleared:
      return "cliff cleared";
    case CreateDriver::EventKind::kModeChanged:
      return "mode changed";
    case CreateDriver::EventKind::kBattery:
      return "battery";
    case CreateDriver::EventKind::kWatchdogStop:
      return "watchdog stop";
    case CreateDriver::EventKind::kStale:
      return "stale";
    case CreateDriver::EventKind::kLost:
      return "lost";
    case CreateDriver::EventKind::kOpenFailed:
      return "open failed";
  }
  return "?";
}

CreateDriver::CreateDriver(asio::any_io_executor executor, CreateOptions options,
                           StateCallback on_state, EventCallback on_event)
    : executor_(executor),
      options_(std::move(options)),
      on_state_(std::move(on_state)),
      on_event_(std::move(on_event)),
      port_(executor),
      stream_deadline_(executor),
      watchdog_(executor),
      reopen_timer_(executor),
      ids_(kStreamIds),
      parser_(kStreamIds),
      backoff_(options_.reopen_min) {}

CreateDriver::~CreateDriver() {
  StopNow();
  alive_.reset();
  boost::system::error_code ec;
  if (port_.is_open()) UnregisterCrashStopFd(port_.native_handle());
  port_.close(ec);
}

void CreateDriver::Emit(EventKind kind, std::string message) {
  if (on_event_ && !stopped_) on_event_({kind, std::move(message)});
}

void CreateDriver::Start() {
  stopped_ = false;
  Open();
}

void CreateDriver::Open() {
  if (stopped_) return;
  std::string holder;
  const boost::system::error_code ec = OpenSerial(port_, options_.port, options_.baud, &holder);
  if (ec) {
    Fail(EventKind::kOpenFailed,
         "cannot open the robot base at " + options_.port + ": " +
             (holder.empty() ? ec.message() : "it is in use by " + holder));
    return;
  }
  RegisterCrashStopFd(port_.native_handle());
  parser_ = StreamParser(ids_);
  writes_.Clear();
  ready_ = false;
  ReadNext();
  Bytes start = create::Start();
  for (std::uint8_t b : options_.full_mode ? create::Full() : create::Safe()) start.push_back(b);
  for (std::uint8_t b : create::Drive(0, nav::kRadiusStraight)) start.push_back(b);
  for (std::uint8_t b : Stream(ids_)) start.push_back(b);
  Send(start);
  ArmStreamDeadline();
}

void CreateDriver::Fail(EventKind kind, const std::string& why) {
  if (stopped_) return;
  boost::system::error_code ec;
  if (port_.is_open()) UnregisterCrashStopFd(port_.native_handle());
  port_.close(ec);
  stream_deadline_.cancel();
  watchdog_.cancel();
  ready_ = false;
  moving_ = false;
  Emit(kind, why + "; trying again in " + std::to_string(backoff_.count()) + " ms");
  reopen_timer_.expires_after(backoff_);
  backoff_ = std::min(options_.reopen_max, backoff_ * 2);
  std::weak_ptr<int> alive = alive_;
  reopen_timer_.async_wait([this, alive](const boost::system::error_code& e) {
    if (alive.expired() || e || stopped_) return;
    Open();
  });
}

void CreateDriver::Send(Bytes bytes) {
  if (!port_.is_open()) return;
  writes_.Push(std::move(bytes));
}

void CreateDriver::ReadNext() {
  std::weak_ptr<int> alive = alive_;
  port_.async_read_some(
      asio::buffer(buffer_), [this, alive](const boost::system::error_code& e, std::size_t n) {
        if (alive.expired() || stopped_) return;
        if (e) {
          if (e != asio::error::operation_aborted && port_.is_open()) {
            ++stats_.disconnects;
            Fail(EventKind::kLost, "the robot base went away (" + e.message() + ")");
          }
          return;
        }
        const SensorState before = state_;
        const int frames = parser_.Feed(buffer_.data(), n, state_);
        stats_.bad_checksums = parser_.bad_checksums();
        stats_.bad_frames = parser_.bad_frames();
        stats_.skipped_bytes = static_cast<long>(parser_.skipped_bytes());
        if (frames > 0) {
          stats_.frames += frames;
          OnFrame(before);
          if (!port_.is_open() || stopped_) return;
        }
        ReadNext();
      });
}

void CreateDriver::OnFrame(const SensorState& before) {
  ArmStreamDeadline();
  if (!ready_) {
    ready_ = true;
    ++stats_.opens;
    backoff_ = options_.reopen_min;
    Emit(EventKind::kReady, std::string("OI mode ") + ToString(state_.oi_mode));
  }
  const SensorState& s = state_;
  auto edge = [&](bool was, bool is, EventKind on, EventKind off, const char* what) {
    if (is && !was) Emit(on, what);
    if (was && !is) Emit(off, what);
  };
  edge(
      before.AnyBump(), s.AnyBump(), EventKind::kBump, EventKind::kBumpCleared,
      s.bump_left && s.bump_right ? "front" : (s.bump_left || before.bump_left ? "left" : "right"));
  edge(before.AnyWheelDrop(), s.AnyWheelDrop(), EventKind::kWheelDrop, EventKind::kWheelDropCleared,
       "wheel");
  edge(before.AnyCliff(), s.AnyCliff(), EventKind::kCliff, EventKind::kCliffCleared, "cliff");
  const OiMode want = options_.full_mode ? OiMode::kFull : OiMode::kSafe;
  if (s.oi_mode != before.oi_mode && s.oi_mode != want) {
    Emit(EventKind::kModeChanged,
         std::string("the robot base is in ") + ToString(s.oi_mode) + " mode");
  }
  const auto pct = s.BatteryPercent();
  if (pct && pct != battery_percent_) {
    battery_percent_ = pct;
    Emit(EventKind::kBattery, std::to_string(*pct));
  }
  if (on_state_) on_state_(s);
}

void CreateDriver::ArmStreamDeadline() {
  stream_deadline_.expires_after(options_.stream_timeout);
  std::weak_ptr<int> alive = alive_;
  stream_deadline_.async_wait([this, alive](const boost::system::error_code& e) {
    if (alive.expired() || e || stopped_) return;
    Fail(ready_ ? EventKind::kStale : EventKind::kOpenFailed,
         ready_ ? "no sensor data from the robot base for " +
                      std::to_string(options_.stream_timeout.count()) + " ms"
                : "the robot base at " + options_.port + " does not answer");
  });
}

void CreateDriver::ArmWatchdog() {
  watchdog_.expires_after(options_.watchdog);
  std::weak_ptr<int> alive = alive_;
  watchdog_.async_wait([this, alive](const boost::system::error_code& e) {
    if (alive.expired() || e || stopped_ || !moving_) return;
    moving_ = false;
    ++stats_.watchdog_stops;
    Send(create::Drive(0, nav::kRadiusStraight));
    Emit(EventKind::kWatchdogStop,
         "no drive command for " + std::to_string(options_.watchdog.count()) + " ms: stopped");
  });
}

void CreateDriver::Drive(const nav::DriveCommand& command) {
  if (!ready_ || stopped_) return;
  const OiMode want = options_.full_mode ? OiMode::kFull : OiMode::kSafe;
  if (!command.IsStop() && state_.oi_mode != want) {
    // After a Safe reflex the OI ignores actuator commands until the mode is asked again.
    Send(options_.full_mode ? create::Full() : create::Safe());
  }
  Send(Encode(command));
  ++stats_.drive_commands;
  moving_ = !command.IsStop();
  ArmWatchdog();
}

void CreateDriver::PlaySong(std::uint8_t number, const std::vector<Note>& notes) {
  if (!ready_) return;
  Bytes b = Song(number, notes);
  for (std::uint8_t x : Play(number)) b.push_back(x);
  Send(b);
}

void CreateDriver::ReleaseMotors() {
  if (!ready_) return;
  Bytes b = create::Drive(0, nav::kRadiusStraight);
  for (std::uint8_t x : create::Start()) b.push_back(x);  // Start = Passive.
  Send(b);
  moving_ = false;
}

void CreateDriver::StopNow() {
  if (!port_.is_open()) return;
  // Synchronous: this runs on shutdown paths where the loop may not turn again.
  Bytes b = create::Drive(0, nav::kRadiusStraight);
  for (std::uint8_t x : PauseResume(false)) b.push_back(x);
  boost::system::error_code ec;
  asio::write(port_, asio::buffer(b), ec);
}

void CreateDriver::Stop() {
  if (stopped_) return;
  StopNow();
  stopped_ = true;
  stream_deadline_.cancel();
  watchdog_.cancel();
  reopen_timer_.cancel();
  boost::system::error_code ec;
  if (port_.is_open()) UnregisterCrashStopFd(port_.native_handle());
  port_.close(ec);
  ready_ = false;
  moving_ = false;
  writes_.Clear();
}

}  // namespace idog::devices::create
