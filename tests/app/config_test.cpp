#include "app/config.hpp"

#include <sys/wait.h>

#include <unistd.h>

#include <filesystem>
#include <numbers>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "app/commands/config_command.hpp"
#include "devices/sim/scenario.hpp"

namespace idog::app {
namespace {

TEST(Config, EveryShippedFileIsValid) {
  int n = 0;
  for (const auto& f : std::filesystem::directory_iterator(IDOG_CONFIG_DIR)) {
    if (f.path().extension() != ".toml") continue;
    ++n;
    const ConfigLoad load = LoadConfig(f.path().string());
    EXPECT_TRUE(load.config) << f.path() << ": " << (load.errors.empty() ? "" : load.errors[0]);
  }
  EXPECT_EQ(n, 2);
}

TEST(Config, TheDefaultIsTheSimulatedWorld) {
  const ConfigLoad load = LoadConfig(std::string(IDOG_CONFIG_DIR) + "/idog.toml");
  ASSERT_TRUE(load.config);
  EXPECT_EQ(load.config->camera.source, "sim");
  EXPECT_EQ(load.config->lidar.port, "sim");
  EXPECT_EQ(load.config->robot.port, "sim");
  EXPECT_TRUE(load.config->guide.autostart);
  const ConfigLoad empty = ParseConfig("", "empty.toml");  // Every key has a default.
  ASSERT_TRUE(empty.config);
  EXPECT_EQ(empty.config->vision.method, nav::VpMethod::kRobust);
  EXPECT_FALSE(empty.config->guide.autostart);
}

TEST(Config, TheWayPastIsTheCaregiversToSet) {
  const ConfigLoad load = ParseConfig(
      "[guide]\nuser_side = \"left\"\nkeep_side = \"left\"\nuser_width_m = 0.6\n"
      "blocked_after_s = 8\nuser_beside_m = 0.5\nuser_behind_m = 0.1\n"
      "[safety]\npass_clearance_m = 0.4\nmin_clearance_m = 0.15\n",
      "way.toml");
  ASSERT_TRUE(load.config) << (load.errors.empty() ? "" : load.errors[0]);
  EXPECT_EQ(load.config->control.passing.user_side, +1);
  EXPECT_EQ(load.config->control.passing.keep_side, +1);
  EXPECT_DOUBLE_EQ(load.config->control.passing.user_width_m, 0.6);
  EXPECT_DOUBLE_EQ(load.config->control.passing.blocked_after_s, 8);
  EXPECT_DOUBLE_EQ(load.config->control.passing.pass_clearance_m, 0.4);
  EXPECT_DOUBLE_EQ(load.config->control.passing.user_beside_m, 0.5);
  EXPECT_DOUBLE_EQ(load.config->control.passing.user_behind_m, 0.1);
  EXPECT_DOUBLE_EQ(load.config->control.passing.min_clearance_m, 0.15);
  // The least room for the user is at most what the robot keeps when it goes around.
  EXPECT_FALSE(ParseConfig("[safety]\nmin_clearance_m = 0.5\n", "room.toml").config);
  const ConfigLoad defaults = ParseConfig("", "empty.toml");
  ASSERT_TRUE(defaults.config);
  EXPECT_EQ(defaults.config->control.passing.user_side, -1);  // Right.
  EXPECT_EQ(defaults.config->control.passing.keep_side, -1);
  const ConfigLoad bad = ParseConfig(
      "[guide]\nuser_side = \"behind\"\nblocked_after_s = 0\n[safety]\npass_clearance_m = 3\n",
      "bad.toml");
  EXPECT_FALSE(bad.config);
  EXPECT_EQ(bad.errors.size(), 3u);
  for (const auto& e : bad.errors) EXPECT_NE(e.find("bad.toml:"), std::string::npos) << e;
}

// Real or simulated is one choice for the whole robot (issue 43): a real base is never steered
// by a simulated camera or laser, unless each is named on purpose (a bench test).
TEST(Config, ARealBaseWithASimulatedSensorIsRefusedUnlessNamedOnPurpose) {
  const ConfigLoad base_only = ParseConfig("[robot]\nport = \"/dev/ttyUSB0\"\n", "real.toml");
  ASSERT_FALSE(base_only.config);
  std::string all;
  for (const auto& e : base_only.errors) all += e + "\n";
  EXPECT_NE(all.find("the laser is simulated"), std::string::npos) << all;
  EXPECT_NE(all.find("the camera is simulated"), std::string::npos) << all;
  EXPECT_NE(all.find("simulated_on_purpose = [\"lidar\"]"), std::string::npos) << all;
  EXPECT_NE(all.find("real.toml:"), std::string::npos) << all;  // Where.
  // One sensor real: the other still refused.
  const ConfigLoad one = ParseConfig(
      "[lidar]\nport = \"/dev/ttyACM0\"\n[robot]\nport = \"/dev/ttyUSB0\"\n", "one.toml");
  ASSERT_FALSE(one.config);
  ASSERT_EQ(one.errors.size(), 1u);
  EXPECT_NE(one.errors[0].find("the camera is simulated"), std::string::npos) << one.errors[0];
  // Named on purpose: accepted.
  const ConfigLoad bench = ParseConfig(
      "[robot]\nport = \"/dev/ttyUSB0\"\nsimulated_on_purpose = [\"camera\", \"lidar\"]\n",
      "bench.toml");
  ASSERT_TRUE(bench.config) << (bench.errors.empty() ? "" : bench.errors[0]);
  EXPECT_FALSE(ParseConfig("[robot]\nsimulated_on_purpose = [\"base\"]\n", "x.toml").config);
  // All real, or all simulated: fine.
  EXPECT_TRUE(ParseConfig("[camera]\nsource = \"/dev/video0\"\n[lidar]\nport = \"/dev/ttyACM0\"\n"
                          "[robot]\nport = \"/dev/ttyUSB0\"\n",
                          "real.toml")
                  .config);
  EXPECT_TRUE(ParseConfig("", "sim.toml").config);
}

TEST(Config, EveryErrorNamesKeyLineColumnAndWhatIsAllowed) {
  const ConfigLoad load = ParseConfig(
      "[camera]\n"
      "fps = \"fast\"\n"
      "[robot]\n"
      "max_speed_mps = 2.0\n"
      "wheels = 3\n"
      "[audio]\n"
      "rate_wpm = 1000\n"
      "[handle.keys]\n"
      "main = \"KEY_NOPE\"\n"
      "[handle.gestures]\n"
      "\"main.wiggle\" = \"stop\"\n"
      "\"up.click1\" = \"fly\"\n"
      "[vision]\n"
      "method = \"magic\"\n"
      "[colour]\n"
      "x = 1\n",
      "bad.toml");
  EXPECT_FALSE(load.config);
  auto has = [&](const std::string& s) {
    for (const auto& e : load.errors) {
      if (e.find(s) != std::string::npos) return true;
    }
    return false;
  };
  EXPECT_GE(load.errors.size(), 8u);  // All of them, not just the first.
  EXPECT_TRUE(has("bad.toml:2:7: 'camera.fps' must be a number"));
  EXPECT_TRUE(has("bad.toml:4:17: 'robot.max_speed_mps' is 2; allowed: 0.05 to 0.5"));
  EXPECT_TRUE(
      has("bad.toml:5:10: 'robot.wheels' is not a known key; known: port, model, max_speed_mps, "
          "full_mode"));
  EXPECT_TRUE(has("'audio.rate_wpm' is 1000; allowed: 80 to 450"));
  EXPECT_TRUE(has("'handle.keys.main' is not a key name"));
  EXPECT_TRUE(has("'handle.gestures.main.wiggle'"));
  EXPECT_TRUE(has("'handle.gestures.up.click1' must name an action"));
  EXPECT_TRUE(has("'vision.method' is \"magic\"; allowed: \"robust\", \"paper\""));
  EXPECT_TRUE(has("'colour' is not a known key"));
}

TEST(Config, TheLcmBusKeys) {
  const ConfigLoad good = ParseConfig(
      "[lcm]\nurl = \"udpm://239.255.76.67:7700?ttl=1\"\nkey_file = \"/etc/idog/lcm.key\"\n"
      "max_age_s = 0.3\n[safety]\nbase_stale_s = 0.4\n[lidar]\nfilter = \"average\"\n"
      "filter_window = 5\n",
      "l.toml");
  ASSERT_TRUE(good.config) << good.errors[0];
  EXPECT_EQ(good.config->lcm.url, "udpm://239.255.76.67:7700?ttl=1");
  EXPECT_EQ(good.config->lcm.key_file, "/etc/idog/lcm.key");
  EXPECT_EQ(good.config->lcm.max_age_s, 0.3);
  EXPECT_EQ(good.config->safety.base_stale_s, 0.4);
  EXPECT_EQ(good.config->lidar.filter, "average");
  EXPECT_EQ(good.config->lidar.filter_window, 5);
  const ConfigLoad bad = ParseConfig(
      "[lcm]\nurl = \"tcp://robot:80\"\nmax_age_s = 60\nport = 3\n"
      "[lidar]\nfilter_window = 4\n",
      "b.toml");
  ASSERT_FALSE(bad.config);
  std::string all;
  for (const auto& e : bad.errors) all += e + "\n";
  EXPECT_NE(all.find("'lcm.url' is \"tcp://robot:80\""), std::string::npos) << all;
  EXPECT_NE(all.find("'lcm.max_age_s'"), std::string::npos) << all;
  EXPECT_NE(all.find("'lcm.port'"), std::string::npos) << all;
  EXPECT_NE(all.find("'lidar.filter_window' is 4"), std::string::npos) << all;
}

// Issue 11: a rule on a value or between two keys names the line the caregiver wrote, as a
// range error does.
TEST(Config, RulesBetweenKeysNameTheirLine) {
  auto first_error = [](const std::string& text) {
    const ConfigLoad load = ParseConfig(text, "x.toml");
    EXPECT_FALSE(load.config) << text;
    return load.errors.empty() ? std::string() : load.errors[0];
  };
  std::string e = first_error("[robot]\nmax_speed_mps = 0.3\n\n[control]\nset_speed_mps = 0.4\n");
  EXPECT_EQ(e, "x.toml:5:17: 'control.set_speed_mps' (0.4) is above 'robot.max_speed_mps' (0.3)");
  // The robot's limit alone, set below the default speed: its line.
  e = first_error("# speeds\n[robot]\nmax_speed_mps = 0.2\n");
  EXPECT_EQ(e.rfind("x.toml:3:", 0), 0u) << e;
  e = first_error("[lidar]\nfilter = \"median\"\nfilter_window = 4\n");
  EXPECT_EQ(e, "x.toml:3:17: 'lidar.filter_window' is 4; allowed: an odd number of beams");
  e = first_error(
      "[vision]\nmethod = \"robust\"\nband_top_fraction = 0.8\nband_bottom_fraction = 0.5\n");
  EXPECT_EQ(e.rfind("x.toml:3:", 0), 0u) << e;
  e = first_error("[handle]\ndevice = \"/dev/input/event3\"\ndeadman = true\n");
  EXPECT_EQ(e.rfind("x.toml:3:", 0), 0u) << e;
  EXPECT_NE(e.find("'handle.keys.deadman' names no key"), std::string::npos) << e;
  e = first_error("[lcm]\n\nurl = \"tcp://robot:80\"\n");
  EXPECT_EQ(e.rfind("x.toml:3:", 0), 0u) << e;
  e = first_error("[view]\nlisten = \"robot.local:80\"\n");
  EXPECT_EQ(e.rfind("x.toml:2:", 0), 0u) << e;
}

// Issue 14: segments found on a reduced frame (400 wide by default), or at full width (0), for
// an engineer to try on a robot's own camera.
TEST(Config, SegmentsFoundOnAReducedFrame) {
  const ConfigLoad good = ParseConfig("[vision]\nsegment_detection_width_px = 0\n", "v.toml");
  ASSERT_TRUE(good.config) << good.errors[0];
  EXPECT_EQ(good.config->vision.segment_detection_width_px, 0);
  EXPECT_EQ(ParseConfig("", "d.toml").config->vision.segment_detection_width_px, 400);
  const ConfigLoad bad =
      ParseConfig("[vision]\nmethod = \"robust\"\nsegment_detection_width_px = 40\n", "v.toml");
  ASSERT_FALSE(bad.config);
  EXPECT_EQ(bad.errors[0].rfind("v.toml:3:", 0), 0u) << bad.errors[0];
  EXPECT_NE(bad.errors[0].find("segment_detection_width_px"), std::string::npos) << bad.errors[0];
}

// What a caregiver gets wrong, each said with its line and what to write instead, in the order
// of the file's lines.
TEST(Config, TheMistakesACaregiverMakesAreCaught) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("idog_cfg_m_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string messages = (dir / "de.toml").string();
  std::ofstream(messages) << "ready = \"Bereit.\"\nguidng = \"Ich führe.\"\n";
  const ConfigLoad load = ParseConfig(
      "[handle.gestures]\n"
      "\"main.tripleclick\" = \"start\"\n"
      "\"main.click3\" = \"dance\"\n"
      "[lidar]\nport = \"dev/idog-lidar\"\n"
      "[robot]\nport = \"ttyUSB0\"\nsimulated_on_purpose = [\"camera\"]\n"
      "[handle]\ndevice = \"input/idog-handle\"\n"
      "[audio]\nvoice = \"martian\"\nfallback = \"/var/lib/idog/speech.wav\"\n"
      "sink = \"speech.wav\"\nmessages = \"" +
          messages + "\"\n",
      "m.toml");
  std::filesystem::remove_all(dir);
  ASSERT_FALSE(load.config);
  std::string all;
  for (const auto& e : load.errors) all += e + "\n";
  const std::string expected[] = {
      "m.toml:2:22: 'handle.gestures.main.tripleclick' is not a gesture: the gestures are press, "
      "release, clickN and holdN",
      "m.toml:3:17: 'handle.gestures.main.click3' must name an action: \"start\", \"stop\", "
      "\"faster\", \"slower\", \"mute\", \"why\", \"status\", \"release\", \"turn_left\", "
      "\"turn_right\", \"turn_around\", \"check\", \"next_place\", \"go_to_place\", "
      "\"where_am_i\", \"louder\" or \"quieter\"",
      "m.toml:5:8: 'lidar.port' is \"dev/idog-lidar\", not a path from the root; "
      "allowed: \"sim\" or the laser's serial port (/dev/idog-lidar) (did you mean "
      "\"/dev/idog-lidar\"?)",
      "m.toml:7:8: 'robot.port' is \"ttyUSB0\", not a path from the root",
      "(did you mean \"/dev/ttyUSB0\"?)",
      "m.toml:10:10: 'handle.device' is \"input/idog-handle\"",
      "(did you mean \"/dev/input/idog-handle\"?)",
      "m.toml:12:9: 'audio.voice' is \"martian\": espeak-ng has no voice \"martian\"",
      "m.toml:13:12: 'audio.fallback' is \"/var/lib/idog/speech.wav\", which looks like a file: a "
      "WAV file is written \"wav:/var/lib/idog/speech.wav\"",
      "m.toml:14:8: 'audio.sink' is \"speech.wav\", which looks like a file",
      "m.toml:15:12: 'audio.messages': " + messages + ":2: 'guidng' is not a message name",
  };
  std::size_t at = 0;
  for (const std::string& e : expected) {
    const std::size_t p = all.find(e, at);
    EXPECT_NE(p, std::string::npos) << "missing, or out of the file's order: " << e << "\n" << all;
    if (p != std::string::npos) at = p;
  }
  // The laser's path is wrong, the camera simulated on purpose: nothing else.
  EXPECT_EQ(load.errors.size(), 9u) << all;
  // Right ones pass: the example's voices, a variant, a WAV fallback, an ALSA device.
  for (const char* ok : {"[audio]\nvoice = \"de\"\nfallback = \"wav:/tmp/s.wav\"\n",
                         "[audio]\nvoice = \"en+f3\"\nsink = \"plughw:1,0\"\n",
                         "[audio]\nvoice = \"German\"\nfallback = \"\"\n"}) {
    const ConfigLoad good = ParseConfig(ok, "ok.toml");
    EXPECT_TRUE(good.config) << ok << (good.errors.empty() ? "" : good.errors[0]);
  }
}

// The calibration keys: read, in range, used (the laser's mount, the lens); the field of view's
// old place says where it went.
TEST(Config, TheCalibrationKeys) {
  const ConfigLoad load = ParseConfig(
      "[camera]\nhfov_deg = 72\n[lidar]\nmount_x_m = 0.12\nmount_y_m = -0.02\n"
      "mount_yaw_deg = 3\n[robot]\nodometry_scale = 1.02\nwheel_base_m = 0.262\n",
      "cal.toml");
  ASSERT_TRUE(load.config) << load.errors[0];
  const Config& c = *load.config;
  EXPECT_EQ(c.control.camera_hfov_deg, 72);
  EXPECT_NEAR(c.lidar.Mount().yaw_rad, 3 * std::numbers::pi / 180, 1e-12);
  EXPECT_EQ(c.lidar.Mount().x_m, 0.12);
  EXPECT_EQ(c.lidar.Mount().y_m, -0.02);
  EXPECT_EQ(c.robot.odometry_scale, 1.02);
  EXPECT_EQ(c.robot.wheel_base_m, 0.262);
  const ConfigLoad bad = ParseConfig(
      "[control]\ncamera_hfov_deg = 60\n[lidar]\nmount_yaw_deg = 200\n[robot]\n"
      "odometry_scale = 2\n",
      "bad.toml");
  std::string all;
  for (const auto& e : bad.errors) all += e + "\n";
  EXPECT_NE(all.find("bad.toml:2:19: 'control.camera_hfov_deg' has moved to the camera's "
                     "section: write it as [camera] hfov_deg = 60"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("'lidar.mount_yaw_deg' is 200; allowed: -180 to 180"), std::string::npos)
      << all;
  EXPECT_NE(all.find("'robot.odometry_scale' is 2; allowed: 0.8 to 1.2"), std::string::npos) << all;
}

// TOML's syntax errors said for the person who wrote the file, the parser's words after.
TEST(Config, SyntaxErrorsAreSaidInWords) {
  const std::pair<const char*, const char*> cases[] = {
      {"[audio]\nvoice = en\n", "s.toml:2:9: a value must be a number, true or false, a list in "
                                 "[ ], or text in double quotes"},
      {"[audio]\nvoice = \"en\"\nvoice = \"de\"\n",
       "s.toml:3:9: this key is already set above: keep one line for it"},
      {"[audio\nvoice = \"en\"\n",
       "s.toml:1:7: a section's name ends with ']' on the same line, as in [audio]"},
      {"[camera]\nfps = 15,\n", "s.toml:2:9: only a note (# ...) may follow a value on its line"},
      {"[camera]\nfps = 3\n[camera]\nwidth = 320\n",
       "s.toml:3:1: this section is already in the file: put all its keys under one heading"},
      {"[audio]\nvoice = \"en\n", "s.toml:2:"},
  };
  for (const auto& [text, said] : cases) {
    const ConfigLoad load = ParseConfig(text, "s.toml");
    ASSERT_EQ(load.errors.size(), 1u) << text;
    EXPECT_EQ(load.errors[0].rfind(said, 0), 0u) << load.errors[0];
    EXPECT_NE(load.errors[0].find("(TOML: "), std::string::npos) << load.errors[0];
  }
}

// A file that sets nothing is refused: every default is the simulated robot, and an empty
// /etc/idog/idog.toml is a copy that went wrong, not a choice.
TEST(ConfigCheck, AFileThatSetsNothingIsRefused) {
  const auto path =
      std::filesystem::temp_directory_path() / ("idog_cfg_e_" + std::to_string(getpid()) + ".toml");
  for (const char* text : {"", "\n\n", "# just a note\n"}) {
    std::ofstream(path) << text;
    std::ostringstream out, err;
    EXPECT_EQ(RunConfigCheck(path.string(), out, err), 2) << text;
    EXPECT_NE(err.str().find("the config file sets nothing"), std::string::npos) << err.str();
  }
  std::filesystem::remove(path);
}

TEST(Config, SyntaxErrorsSayWhere) {
  const ConfigLoad load = ParseConfig("[camera]\nfps = = 3\n", "s.toml");
  ASSERT_EQ(load.errors.size(), 1u);
  EXPECT_EQ(load.errors[0].rfind("s.toml:2:", 0), 0u) << load.errors[0];
}

TEST(ConfigCheck, ExitStatusesAndAReadableReport) {
  std::ostringstream out, err;
  EXPECT_EQ(RunConfigCheck(std::string(IDOG_CONFIG_DIR) + "/real-robot.example.toml", out, err), 0);
  EXPECT_NE(out.str().find("valid"), std::string::npos);
  std::ostringstream out2, err2;
  EXPECT_EQ(RunConfigCheck("/nonexistent/idog.toml", out2, err2), 2);
  EXPECT_NE(err2.str().find("cannot open"), std::string::npos);
  const int rc = std::system(
      (std::string(IDOG_BINARY) + " config check " + IDOG_CONFIG_DIR "/idog.toml >/dev/null")
          .c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 0);
}

// Issue 15: each of these was called valid. A directory read as an empty file (all defaults:
// the simulated world would have run); an empty device path made `idog run` retry for ever; a
// NUL inside a path was cut there by the C calls.
TEST(ConfigCheck, ADirectoryIsNotAConfig) {
  std::ostringstream out, err;
  EXPECT_EQ(RunConfigCheck(IDOG_CONFIG_DIR, out, err), 2);
  EXPECT_NE(err.str().find("it is a directory"), std::string::npos) << err.str();
  std::ostringstream out2, err2;
  EXPECT_EQ(RunConfigCheck("/dev/null", out2, err2), 2);
  EXPECT_NE(err2.str().find("not a regular file"), std::string::npos) << err2.str();
}

TEST(Config, EmptyDevicePathsAndNulsAreRefused) {
  const std::string text =
      "[camera]\nsource = \"\"\n"
      "[lidar]\nport = \"\"\n"
      "[robot]\nport = \"/dev/ttyUSB0\\u0000/etc/passwd\"\n"
      "[handle]\ndevice = \"\"\n"
      "[audio]\nsink = \"\"\nmessages = \"a\\u0000b\"\n";
  const ConfigLoad load = ParseConfig(text, "e.toml");
  EXPECT_FALSE(load.config);
  std::string all;
  for (const auto& e : load.errors) all += e + "\n";
  EXPECT_NE(all.find("e.toml:2:10: 'camera.source' is empty"), std::string::npos) << all;
  EXPECT_NE(all.find("'lidar.port' is empty"), std::string::npos) << all;
  EXPECT_NE(all.find("'robot.port' holds a NUL"), std::string::npos) << all;
  EXPECT_NE(all.find("'handle.device' is empty"), std::string::npos) << all;
  EXPECT_NE(all.find("'audio.sink' is empty"), std::string::npos) << all;
  EXPECT_NE(all.find("'audio.messages' holds a NUL"), std::string::npos) << all;
  EXPECT_EQ(load.errors.size(), 6u) << all;
  // What may be empty still may: no message file, no fallback, no LCM key.
  EXPECT_TRUE(ParseConfig("[audio]\nmessages = \"\"\nfallback = \"\"\n", "ok.toml").config);
}

}  // namespace
}  // namespace idog::app

namespace idog::app {
namespace {

// A device, a folder or an oversized file where a file is named is refused before anything
// reads it ("/dev/zero" as the scenario used to be read until memory ran out), and the live
// view's token may not be the bus's key (it would go to every browser that authenticates).
TEST(Config, FilesMustBeFilesAndTheTokenIsNotTheBusKey) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("idog_cfg_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string key = (dir / "lcm.key").string();
  std::ofstream(key) << std::string(64, 'a') << "\n";
  const std::string big = (dir / "big.toml").string();
  std::ofstream(big) << std::string(2 << 20, '#');
  const ConfigLoad bad = ParseConfig("[sim]\nscenario = \"/dev/zero\"\n[audio]\nmessages = \"" +
                                         dir.string() + "\"\n[lcm]\nkey_file = \"" + key +
                                         "\"\n[view]\ntoken_file = \"" + key + "\"\n",
                                     "c.toml");
  ASSERT_FALSE(bad.config);
  std::string all;
  for (const auto& e : bad.errors) all += e + "\n";
  EXPECT_NE(all.find("c.toml:2:12: 'sim.scenario': /dev/zero: the scenario file must be a file; "
                     "this is a device, a pipe or a socket"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("'audio.messages': " + dir.string() +
                     ": the message file must be a file; "
                     "this is a folder"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("'view.token_file' is the LCM bus's key file"), std::string::npos) << all;
  const ConfigLoad large = ParseConfig("[sim]\nscenario = \"" + big + "\"\n", "c.toml");
  ASSERT_FALSE(large.config);
  EXPECT_NE(large.errors[0].find("bytes; at most 1048576 are allowed"), std::string::npos)
      << large.errors[0];
  // The scenario loader itself refuses them too, for `idog sim --scenario /dev/zero`.
  const auto z = devices::sim::LoadScenario("/dev/zero");
  ASSERT_FALSE(z.errors.empty());
  EXPECT_NE(z.errors[0].find("must be a file"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// The earcons are looked for by the check, as the run would: a folder that is not there, or
// one without every earcon, is a mistake said with the key's line.
TEST(ConfigCheck, TheEarconsMustBeThere) {
  const auto dir = std::filesystem::temp_directory_path() / "idog-earcons-check";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "some");
  std::filesystem::copy(std::filesystem::path(IDOG_CONFIG_DIR) / "../sounds/start.wav",
                        dir / "some/start.wav");
  const ConfigLoad none = ParseConfig("[audio]\nearcons = \"nowhere\"\n", "c.toml", dir);
  ASSERT_FALSE(none.config);
  ASSERT_EQ(none.errors.size(), 1u);
  EXPECT_NE(none.errors[0].find("c.toml:2:"), std::string::npos) << none.errors[0];
  EXPECT_NE(none.errors[0].find("there is no such folder"), std::string::npos) << none.errors[0];
  const ConfigLoad some = ParseConfig("[audio]\nearcons = \"some\"\n", "c.toml", dir);
  ASSERT_FALSE(some.config);
  ASSERT_EQ(some.errors.size(), 1u);
  EXPECT_NE(some.errors[0].find("cannot read the earcon " + (dir / "some").string() + "/stop.wav"),
            std::string::npos)
      << some.errors[0];
  const ConfigLoad shipped = ParseConfig("", "c.toml", dir);  // The shipped earcons.
  EXPECT_TRUE(shipped.config) << shipped.errors.front();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace idog::app
