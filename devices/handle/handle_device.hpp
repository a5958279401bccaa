// The tactile handle: a Linux input device (a keypad or gamepad in the handle) read with
// libevdev on the caller's Boost.Asio executor, and its rumble motors driven with evdev force
// feedback. It reports key changes of the mapped buttons, notices when the device goes away
// (unplugged: ENODEV) and reopens it when it comes back (polling every reopen_interval), and
// plays haptic patterns by uploading one FF_RUMBLE effect per pulse (EVIOCSFF) and starting
// them with EV_FF writes; each effect carries its own length, so nothing keeps vibrating if a
// message is lost.
//
// Threading: every method and callback runs on the executor's thread.
// Tested here only through its pure parts (input_events): this machine has no /dev/input.
#pragma once

#include <utility>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <boost/asio.hpp>

#include "devices/handle/input_events.hpp"
#include "nav_core/common/status.hpp"

struct libevdev;

namespace idog::devices::handle {

struct HandleOptions {
  std::string device;               // /dev/input/eventN or a /dev/input/by-id/... name.
  std::vector<std::uint16_t> keys;  // The key codes that are buttons; others are ignored.
  std::chrono::milliseconds reopen_interval{1000};
  // Take the device for iDog alone (EVIOCGRAB): its presses reach no other program (a desktop
  // would take a keypad handle's keys as typing), and a second iDog is refused it.
  bool grab = true;
};

class HandleDevice {
 public:
  enum class EventKind { kConnected, kLost, kOpenFailed };
  struct Event {
    EventKind kind;
    std::string message;  // For kConnected: the device's name and whether it vibrates.
  };
  using KeyCallback = std::function<void(const KeyChange&)>;
  using EventCallback = std::function<void(const Event&)>;

  HandleDevice(boost::asio::any_io_executor executor, HandleOptions options, KeyCallback on_key,
               EventCallback on_event);
  ~HandleDevice();
  HandleDevice(const HandleDevice&) = delete;
  HandleDevice& operator=(const HandleDevice&) = delete;

  void Start();
  void Stop();
  bool connected() const { return dev_ != nullptr; }
  bool can_vibrate() const { return can_vibrate_; }
  // Plays a pattern; false (and nothing happens) when the device cannot vibrate.
  bool Vibrate(const std::vector<Rumble>& pattern);

 private:
  void Open();
  void Close();
  void Wait();
  void Drain();
  void Retry(const std::string& why, EventKind kind);

  boost::asio::any_io_executor executor_;
  HandleOptions options_;
  KeyCallback on_key_;
  EventCallback on_event_;
  boost::asio::posix::stream_descriptor fd_;
  boost::asio::steady_timer reopen_;
  libevdev* dev_ = nullptr;
  bool can_vibrate_ = false, stopped_ = true;
  std::vector<std::int16_t> effect_ids_;  // Uploaded slots, reused.
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);
};

}  // namespace idog::devices::handle
