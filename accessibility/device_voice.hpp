// What the user hears about the robot's devices (the camera, the laser, the base, the handle):
// a device's trouble said once, in plain words, when it begins ("The laser is not answering.
// Check its cable."), again at a calm interval while it lasts ("The laser is still not
// answering."), and "back" only when it works again. A device that has not answered since the
// start is given a few seconds to open before it is called missing; one that worked and stops
// is said at once. Pure: the caller says what each device is doing and the time.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "accessibility/announcer.hpp"
#include "accessibility/messages.hpp"

namespace idog::access {

enum class Device { kCamera, kLaser, kBase, kHandle };
inline constexpr std::array<Device, 4> kDevices = {Device::kCamera, Device::kLaser, Device::kBase,
                                                   Device::kHandle};
// The device's name as the user hears it, from the catalogue ("laser").
const std::string& DeviceWords(Device device, const MessageCatalogue& messages);
// "camera", "laser", "base", "handle": for topics and logs.
const char* ToString(Device device);

struct DeviceVoiceOptions {
  double start_grace_s = 4;  // A device silent since the start is missing after this. > 0.
  double repeat_s = 30;      // Said again while it lasts, this often. >= 5.
};

class DeviceVoice {
 public:
  explicit DeviceVoice(DeviceVoiceOptions options = {}) : options_(options) {}

  struct Seen {
    std::array<bool, 4> working{};   // By Device: delivering now.
    std::array<bool, 4> expected{};  // By Device: the config has one (false: never said).
  };
  // What to say now (nothing, most of the time), in the order of kDevices. The first call's
  // time is the start.
  std::vector<Announcement> Update(double now_s, const Seen& seen,
                                   const MessageCatalogue& messages);

  // The devices not working and already said: for "status" and "why".
  std::vector<Device> Down() const;
  // The user's check (the handle's "check" gesture): each device the config has, in plain
  // words: "The camera works. The laser is not answering. Check its cable. ..."; those that do
  // not work first.
  static Announcement Check(const Seen& seen, const MessageCatalogue& messages);

 private:
  struct Track {
    bool ever_worked = false;
    bool said_down = false;
    double said_at_s = 0;
  };
  DeviceVoiceOptions options_;
  std::optional<double> start_s_;
  std::array<Track, 4> tracks_{};
};

}  // namespace idog::access
