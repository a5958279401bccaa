#include "devices/handle/handle_device.hpp"

#include <fcntl.h>
#include <libevdev/libevdev.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "devices/common/serial.hpp"

namespace idog::devices::handle {

HandleDevice::HandleDevice(boost::asio::any_io_executor executor, HandleOptions options,
                           KeyCallback on_key, EventCallback on_event)
    : executor_(executor),
      options_(std::move(options)),
      on_key_(std::move(on_key)),
      on_event_(std::move(on_event)),
      fd_(executor),
      reopen_(executor) {}

HandleDevice::~HandleDevice() {
  alive_.reset();
  Close();
}

void HandleDevice::Start() {
  stopped_ = false;
  Open();
}

void HandleDevice::Stop() {
  stopped_ = true;
  reopen_.cancel();
  Close();
}

void HandleDevice::Close() {
  if (dev_) {
    libevdev_free(dev_);
    dev_ = nullptr;
  }
  effect_ids_.clear();
  can_vibrate_ = false;
  boost::system::error_code ec;
  if (fd_.is_open()) fd_.close(ec);
}

void HandleDevice::Retry(const std::string& why, EventKind kind) {
  Close();
  if (stopped_) return;
  if (on_event_) on_event_({kind, why});
  reopen_.expires_after(options_.reopen_interval);
  std::weak_ptr<int> alive = alive_;
  reopen_.async_wait([this, alive](const boost::system::error_code& e) {
    if (!alive.expired() && !e && !stopped_) Open();
  });
}

void HandleDevice::Open() {
  // Read-write for force feedback; read-only still gives the buttons.
  int fd = ::open(options_.device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) fd = ::open(options_.device.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    Retry("cannot open the handle " + options_.device + ": " + std::strerror(errno),
          EventKind::kOpenFailed);
    return;
  }
  const int rc = libevdev_new_from_fd(fd, &dev_);
  if (rc < 0) {
    ::close(fd);
    dev_ = nullptr;
    Retry(options_.device + " is not an input device: " + std::strerror(-rc),
          EventKind::kOpenFailed);
    return;
  }
  fd_.assign(fd);
  int mapped = 0;
  for (std::uint16_t code : options_.keys) mapped += libevdev_has_event_code(dev_, EV_KEY, code);
  if (mapped == 0) {
    Retry(std::string("the handle ") + libevdev_get_name(dev_) +
              " has none of the configured buttons",
          EventKind::kOpenFailed);
    return;
  }
  if (options_.grab) {
    if (const int g = libevdev_grab(dev_, LIBEVDEV_GRAB); g < 0) {
      const std::string who = devices::SerialPortHolder(options_.device);
      Retry(
          "cannot take the handle " + options_.device + " for iDog alone (EVIOCGRAB): " +
              (g == -EBUSY ? "it is held by " + (who.empty() ? std::string("another program") : who)
                           : std::string(std::strerror(-g))),
          EventKind::kOpenFailed);
      return;
    }
  }
  can_vibrate_ = libevdev_has_event_code(dev_, EV_FF, FF_RUMBLE) == 1;
  if (on_event_) {
    on_event_({EventKind::kConnected, std::string(libevdev_get_name(dev_)) + ", " +
                                          std::to_string(mapped) + " buttons" +
                                          (can_vibrate_ ? ", vibrates" : ", no vibration")});
  }
  Wait();
}

void HandleDevice::Wait() {
  std::weak_ptr<int> alive = alive_;
  fd_.async_wait(boost::asio::posix::stream_descriptor::wait_read,
                 [this, alive](const boost::system::error_code& e) {
                   if (alive.expired() || e || stopped_ || !dev_) return;
                   Drain();
                 });
}

void HandleDevice::Drain() {
  input_event ev;
  int rc;
  unsigned flags = LIBEVDEV_READ_FLAG_NORMAL;
  while ((rc = libevdev_next_event(dev_, flags, &ev)) >= 0) {
    if (rc == LIBEVDEV_READ_STATUS_SYNC) flags = LIBEVDEV_READ_FLAG_SYNC;  // Catch up after a drop.
    if (ev.type != EV_KEY || !on_key_) continue;
    if (std::find(options_.keys.begin(), options_.keys.end(), ev.code) == options_.keys.end())
      continue;
    KeyChange k;
    k.code = ev.code;
    k.pressed = ev.value != 0;
    k.repeat = ev.value == 2;
    k.at =
        std::chrono::seconds(ev.input_event_sec) + std::chrono::microseconds(ev.input_event_usec);
    on_key_(k);
    if (!dev_) return;
  }
  if (rc == -EAGAIN) {
    Wait();
    return;
  }
  Retry("the handle " + options_.device + " went away (" + std::strerror(-rc) + ")",
        EventKind::kLost);
}

bool HandleDevice::Vibrate(const std::vector<Rumble>& pattern) {
  if (!dev_ || !can_vibrate_) return false;
  const int fd = libevdev_get_fd(dev_);
  effect_ids_.resize(std::max(effect_ids_.size(), pattern.size()), -1);
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    ff_effect e = EncodeRumble(pattern[i], effect_ids_[i]);
    if (ioctl(fd, EVIOCSFF, &e) < 0) return false;
    effect_ids_[i] = e.id;
    input_event play{};
    play.type = EV_FF;
    play.code = static_cast<std::uint16_t>(e.id);
    play.value = 1;  // Once.
    if (::write(fd, &play, sizeof play) != static_cast<ssize_t>(sizeof play)) return false;
  }
  return true;
}

}  // namespace idog::devices::handle
