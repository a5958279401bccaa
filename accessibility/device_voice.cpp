#include "accessibility/device_voice.hpp"

namespace idog::access {

const char* ToString(Device device) {
  switch (device) {
    case Device::kCamera:
      return "camera";
    case Device::kLaser:
      return "laser";
    case Device::kBase:
      return "base";
    case Device::kHandle:
      return "handle";
  }
  return "?";
}

const std::string& DeviceWords(Device device, const MessageCatalogue& messages) {
  switch (device) {
    case Device::kCamera:
      return messages.Text(MessageId::kDeviceCamera);
    case Device::kLaser:
      return messages.Text(MessageId::kDeviceLaser);
    case Device::kBase:
      return messages.Text(MessageId::kDeviceBase);
    case Device::kHandle:
      break;
  }
  return messages.Text(MessageId::kDeviceHandle);
}

std::vector<Announcement> DeviceVoice::Update(double now_s, const Seen& seen,
                                              const MessageCatalogue& messages) {
  if (!start_s_) start_s_ = now_s;
  std::vector<Announcement> say;
  std::vector<Device> down, still;  // Newly not answering; again while it lasts.
  for (std::size_t i = 0; i < kDevices.size(); ++i) {
    Track& t = tracks_[i];
    const Device d = kDevices[i];
    if (!seen.expected[i] || seen.working[i]) {
      if (t.said_down && seen.working[i]) {
        say.push_back({messages.Format(MessageId::kDeviceBack,
                                       {{"device", DeviceWords(d, messages)}}),
                       Priority::kNormal, std::string("device.") + ToString(d), "start", {}});
      }
      t.said_down = false;
      t.ever_worked = t.ever_worked || seen.working[i];
      continue;
    }
    // Not working. One that never has gets its time to open; one that worked is said at once.
    if (!t.ever_worked && now_s - *start_s_ < options_.start_grace_s) continue;
    if (!t.said_down) {
      down.push_back(d);
      t.said_down = true;
      t.said_at_s = now_s;
    } else if (now_s - t.said_at_s >= options_.repeat_s) {
      still.push_back(d);
      t.said_at_s = now_s;
    }
  }
  // One sentence for one device; several found at once are one list, not a sentence each.
  const auto tell = [&](const std::vector<Device>& devices, MessageId one, MessageId many,
                        Priority priority, const char* earcon) {
    if (devices.empty()) return;
    if (devices.size() == 1) {
      say.push_back({messages.Format(one, {{"device", DeviceWords(devices[0], messages)}}),
                     priority, std::string("device.") + ToString(devices[0]), earcon, {}});
      return;
    }
    std::string list;
    for (const Device d : devices) list += (list.empty() ? "" : ", ") + DeviceWords(d, messages);
    say.push_back({messages.Format(many, {{"devices", list}}), priority, "devices", earcon, {}});
  };
  tell(down, MessageId::kDeviceNotAnswering, MessageId::kDevicesNotAnswering, Priority::kUrgent,
       "fault");
  tell(still, MessageId::kDeviceStillNotAnswering, MessageId::kDevicesStillNotAnswering,
       Priority::kNormal, "");
  return say;
}

Announcement DeviceVoice::Check(const Seen& seen, const MessageCatalogue& messages) {
  std::string down, up;
  for (std::size_t i = 0; i < kDevices.size(); ++i) {
    if (!seen.expected[i]) continue;
    const std::map<std::string, std::string> name = {{"device", DeviceWords(kDevices[i], messages)}};
    std::string& to = seen.working[i] ? up : down;
    to += (to.empty() ? "" : " ") +
          messages.Format(seen.working[i] ? MessageId::kDeviceWorks : MessageId::kDeviceNotAnswering,
                          name);
  }
  const std::string text = down + (down.empty() || up.empty() ? "" : " ") + up;
  return {text, down.empty() ? Priority::kNormal : Priority::kUrgent, "check",
          down.empty() ? "start" : "fault", {}};
}

std::vector<Device> DeviceVoice::Down() const {
  std::vector<Device> down;
  for (std::size_t i = 0; i < kDevices.size(); ++i) {
    if (tracks_[i].said_down) down.push_back(kDevices[i]);
  }
  return down;
}

}  // namespace idog::access
