// The device voice: each device's trouble said once when it begins, again calmly while it
// lasts, "back" only when it works again; a device silent since the start given time to open.
#include "accessibility/device_voice.hpp"

#include <string>

#include <gtest/gtest.h>

namespace idog::access {
namespace {

const MessageCatalogue kEnglish = MessageCatalogue::English();

DeviceVoice::Seen AllExpected(bool camera, bool laser, bool base, bool handle) {
  DeviceVoice::Seen s;
  s.expected = {true, true, true, true};
  s.working = {camera, laser, base, handle};
  return s;
}

// Runs the voice every 0.1 s over [from, to) and joins what it said as "t: text" lines.
std::string Said(DeviceVoice& v, double from, double to, const DeviceVoice::Seen& seen) {
  std::string out;
  for (int i = 0; from + i * 0.1 < to - 1e-9; ++i) {
    const double t = from + i * 0.1;
    for (const Announcement& a : v.Update(t, seen, kEnglish)) {
      char at[16];
      std::snprintf(at, sizeof at, "%.1f: ", t);
      out += at + a.text + "\n";
    }
  }
  return out;
}

TEST(DeviceVoice, ADeviceMissingAtTheStartIsSaidAfterItsTimeToOpenThenCalmlyWhileItLasts) {
  DeviceVoice v;  // 4 s to open, said again every 30 s.
  // The laser and the base never answer; the camera opens at 1 s; the handle at once.
  std::string said = Said(v, 0, 1, AllExpected(false, false, false, true));
  said += Said(v, 1, 70, AllExpected(true, false, false, true));
  EXPECT_EQ(said,
            "4.0: Not answering: laser, robot base. Check their cables.\n"
            "34.0: Still not answering: laser, robot base.\n"
            "64.0: Still not answering: laser, robot base.\n");
  // The first saying is urgent with the fault earcon; the repeats are not urgent.
  DeviceVoice w;
  w.Update(0, AllExpected(true, false, true, true), kEnglish);
  const auto first = w.Update(4, AllExpected(true, false, true, true), kEnglish);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].priority, Priority::kUrgent);
  EXPECT_EQ(first[0].earcon, "fault");
  EXPECT_EQ(first[0].topic, "device.laser");
  const auto again = w.Update(34, AllExpected(true, false, true, true), kEnglish);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].text, "The laser is still not answering.");
  EXPECT_EQ(again[0].priority, Priority::kNormal);
  EXPECT_EQ(w.Down(), std::vector<Device>{Device::kLaser});
}

TEST(DeviceVoice, ADeviceThatStopsIsSaidAtOnceAndBackOnlyWhenItWorksAgain) {
  DeviceVoice v;
  std::string said = Said(v, 0, 2, AllExpected(true, true, true, true));
  EXPECT_EQ(said, "");
  // The base stops answering at 2 s; a reconnect attempt that fails is not it working: still
  // down, no "back", until it really delivers at 45 s.
  said = Said(v, 2, 45, AllExpected(true, true, false, true));
  EXPECT_EQ(said,
            "2.0: The robot base is not answering. Check its cable.\n"
            "32.0: The robot base is still not answering.\n");
  said = Said(v, 45, 50, AllExpected(true, true, true, true));
  EXPECT_EQ(said, "45.0: The robot base is back.\n");
  EXPECT_TRUE(v.Down().empty());
  // Lost again: said again at once, as new trouble.
  said = Said(v, 50, 51, AllExpected(true, true, false, true));
  EXPECT_EQ(said, "50.0: The robot base is not answering. Check its cable.\n");
}

TEST(DeviceVoice, ADeviceTheConfigDoesNotHaveIsNeverSaidAndOneThatOpensInTimeIsNotEither) {
  DeviceVoice v;
  DeviceVoice::Seen s = AllExpected(true, true, true, false);
  s.expected[3] = false;  // [handle] device = "none" or the keyboard.
  EXPECT_EQ(Said(v, 0, 100, s), "");
  // Opening takes 3.9 s: within its time, nothing said, nothing "back".
  DeviceVoice w;
  std::string said = Said(w, 0, 3.9, AllExpected(true, false, true, true));
  said += Said(w, 3.9, 10, AllExpected(true, true, true, true));
  EXPECT_EQ(said, "");
}

TEST(DeviceVoice, TheDevicesAreNamedFromTheCatalogue) {
  MessageCatalogue m = MessageCatalogue::English();
  ASSERT_TRUE(m.ParseOverrides("device_laser = \"Laserscanner\"\n"
                               "device_not_answering = \"Der {device} antwortet nicht.\"\n",
                               "de.toml")
                  .empty());
  DeviceVoice v;
  v.Update(0, AllExpected(true, true, true, true), m);
  const auto said = v.Update(1, AllExpected(true, false, true, true), m);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0].text, "Der Laserscanner antwortet nicht.");
}

}  // namespace
}  // namespace idog::access
