// The LCM bus with the modules as daemons in separate processes (issue: distributed modules):
// they drive the Create emulator in the simulated world; modules are killed mid-run; forged and
// replayed commands are sent; a session recorded with lcm-logger is replayed with lcm-logplayer
// into a controller daemon. Each test runs in its own network namespace (tests/netns-run).
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <future>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <lcm/eventlog.h>

#include "app/lcm/auth.hpp"
#include "app/lcm/convert.hpp"
#include "idog_lcm/signed_t.hpp"
#include "tests/app/lcm_daemons.hpp"
#include "tests/app/lcm_support.hpp"
#include "tests/app/view_client.hpp"
#include "tests/emulators/create_emulator.hpp"
#include "tests/support/spawn.hpp"

namespace idog::app::lcmbus {
namespace {

using namespace test;
namespace asio = boost::asio;
using namespace std::chrono_literals;


TEST_F(Daemons, DriveTheCreateEmulatorAndAKilledModuleStopsIt) {
  asio::io_context io;
  auto work = asio::make_work_guard(io);
  testing::CreateEmulator create(io.get_executor(), {(dir_ / "create").string()});
  ASSERT_TRUE(create.Start());
  std::thread loop([&] { io.run(); });
  auto moving = [&] { return OnLoop(io, [&] { return create.moving(); }); };

  const std::string cfg = Config((dir_ / "create").string());
  RawLcm raw;
  raw.Keep("IDOG_SPEECH");
  raw.Keep("IDOG_BASE");
  Daemon("robot", cfg);
  Daemon("laser", cfg);
  Daemon("vision", cfg);
  Daemon("controller", cfg);
  MillisUntil(moving, 5000ms);
  ASSERT_TRUE(moving()) << Log("controller") << Log("robot");
  const auto rx = OnLoop(io, [&] { return create.received(); });
  EXPECT_EQ(rx[0], 128);                // Start
  EXPECT_EQ(rx[1], 131);                // Safe
  std::this_thread::sleep_for(1500ms);  // Guiding down the simulated corridor.
  EXPECT_TRUE(moving());
  // The robot's odometry (from the emulator's distance and angle) carries the simulated
  // camera and laser down the corridor.
  {
    std::vector<double> xs;
    for (const auto& b : Payloads<idog_lcm::base_t>(raw, "IDOG_BASE")) xs.push_back(b.x_m);
    ASSERT_GT(xs.size(), 50u);
    EXPECT_GT(xs.back() - xs.front(), 0.3) << xs.front() << " -> " << xs.back();
  }

  // The controller dies: the robot module stops the base on its own.
  Stop("controller", SIGKILL);
  const double controller_ms = MillisUntil([&] { return !moving(); }, 2000ms);
  EXPECT_FALSE(moving());
  EXPECT_LT(controller_ms, 450);  // The 0.3 s watchdog, its 50 ms check, a sensor frame.
  std::printf("controller killed -> base stopped: %.0f ms\n", controller_ms);
  std::this_thread::sleep_for(200ms);
  EXPECT_NE(Log("robot").find("no drive command for"), std::string::npos) << Log("robot");

  // It comes back: guiding again.
  Daemon("controller", cfg);
  MillisUntil(moving, 5000ms);
  ASSERT_TRUE(moving()) << Log("controller");

  // The vision daemon dies: the controller stops at the camera's deadline and says why.
  std::this_thread::sleep_for(500ms);
  Stop("vision", SIGKILL);
  const double vision_ms = MillisUntil([&] { return !moving(); }, 2000ms);
  EXPECT_FALSE(moving());
  EXPECT_LT(vision_ms, 600);  // 0.5 s after the last vision result.
  std::printf("vision killed -> base stopped: %.0f ms\n", vision_ms);
  std::this_thread::sleep_for(300ms);
  EXPECT_NE(Log("controller").find("no data from the camera: stopped the base"), std::string::npos)
      << Log("controller");
  EXPECT_NE(Log("controller").find("-> fault: the camera stopped working"), std::string::npos)
      << Log("controller");
  // Back: the fault clears (paused, waiting for the user), and the base stays still.
  Daemon("vision", cfg);
  std::this_thread::sleep_for(1500ms);
  EXPECT_NE(Log("controller").find("fault -> paused"), std::string::npos) << Log("controller");
  EXPECT_FALSE(moving());

  for (const char* m : {"controller", "vision", "laser", "robot"}) EXPECT_EQ(Stop(m), 0) << m;
  EXPECT_FALSE(moving());
  // What was said, by whichever module said it.
  std::string said;
  for (const auto& sp : Payloads<idog_lcm::speech_t>(raw, "IDOG_SPEECH")) said += sp.text + "\n";
  EXPECT_NE(said.find("The guide controller is not working. Stopped."), std::string::npos) << said;
  EXPECT_NE(said.find("The guide controller is back."), std::string::npos) << said;
  EXPECT_NE(said.find("The camera is not answering. Check its cable."), std::string::npos) << said;
  EXPECT_NE(said.find("The camera is back."), std::string::npos) << said;
  work.reset();
  io.stop();
  loop.join();
}

// The live view as a daemon of its own (issue 16): it reads the bus like any module, shows the
// controller's state from another process, and its Stop and tuning reach the controller there.
TEST_F(Daemons, TheViewDaemonShowsTheBusAndItsStopReachesTheController) {
  const std::string cfg = Config("sim");
  const std::string token = (dir_ / "view.token").string();
  ASSERT_TRUE(WriteNewKey(token).ok());
  std::string token_text;
  std::getline(std::ifstream(token), token_text);
  std::ofstream(cfg, std::ios::app)
      << "[view]\nlisten = \"127.0.0.1:0\"\ntoken_file = \"" << token << "\"\n";
  RawLcm raw;
  raw.Keep("IDOG_USER");
  for (const char* m : {"robot", "laser", "vision", "controller", "view"}) Daemon(m, cfg);
  // Its port is in its log.
  unsigned short port = 0;
  MillisUntil(
      [&] {
        const std::string log = Log("view");
        const auto at = log.find("live view at http://127.0.0.1:");
        if (at == std::string::npos) return false;
        port = static_cast<unsigned short>(std::stoi(log.substr(at + 30)));
        return true;
      },
      5000ms);
  ASSERT_NE(port, 0) << Log("view");

  asio::io_context io;
  idog::app::test::Viewer v(io, port);
  v.Connect();
  ASSERT_TRUE(idog::app::test::RunUntil(
      io, [&] { return v.Find("hello") || v.failed; }, 5000ms));
  const auto* hello = v.Find("hello");
  ASSERT_NE(hello, nullptr) << Log("view");
  EXPECT_FALSE((*hello)["pictures_available"].get<bool>());
  // The controller's state, from its own process, over the bus.
  ASSERT_TRUE(idog::app::test::RunUntil(
      io,
      [&] {
        for (const auto& t : v.texts)
          if (t.value("type", "") == "state" && t.value("state", "") == "guiding") return true;
        return false;
      },
      8000ms))
      << Log("controller");
  const std::size_t n = v.texts.size();
  ASSERT_TRUE(idog::app::test::RunUntil(io, [&] { return v.Find("state", n) != nullptr; }));
  const auto& state = *v.Find("state", n);
  EXPECT_GT(state["link"].value("accepted", 0), 0) << state.dump();
  for (const auto& s : state["streams"]) {
    // No handle daemon here: its stream is the one stale.
    EXPECT_EQ(s["stale"].get<bool>(), s["name"] == "handle") << s.dump();
  }

  v.Send({{"type", "auth"}, {"token", token_text}, {"id", 1}});
  v.Send({{"type", "tune"}, {"name", "control.kp"}, {"value", 2.5}, {"id", 2}});
  v.Send({{"type", "command"}, {"command", "stop"}, {"id", 3}});
  ASSERT_TRUE(idog::app::test::RunUntil(io, [&] { return v.Reply(3) != nullptr; }));
  for (int id : {1, 2, 3}) EXPECT_TRUE((*v.Reply(id))["ok"].get<bool>()) << v.Reply(id)->dump();
  ASSERT_TRUE(idog::app::test::RunUntil(
      io,
      [&] {
        for (const auto& t : v.texts)
          if (t.value("type", "") == "change" && t.value("to", "") == "paused") return true;
        return false;
      },
      3000ms))
      << Log("controller");
  std::this_thread::sleep_for(300ms);
  EXPECT_NE(Log("controller").find("guiding -> paused"), std::string::npos) << Log("controller");
  EXPECT_NE(Log("controller").find("tuned control.kp (from the web page)"), std::string::npos)
      << Log("controller");
  bool stop_on_bus = false;
  for (const auto& u : Payloads<idog_lcm::user_t>(raw, "IDOG_USER"))
    stop_on_bus = stop_on_bus || (u.action == "stop" && u.source == "web page");
  EXPECT_TRUE(stop_on_bus);
  for (const char* m : {"view", "controller", "vision", "laser", "robot"})
    EXPECT_EQ(Stop(m), 0) << m;
}

TEST_F(Daemons, ForgedAndReplayedDriveCommandsNeverMoveTheRobot) {
  asio::io_context io;
  auto work = asio::make_work_guard(io);
  testing::CreateEmulator create(io.get_executor(), {(dir_ / "create").string()});
  ASSERT_TRUE(create.Start());
  std::thread loop([&] { io.run(); });
  long drives_seen = 0;
  bool ever_moved = false;
  auto sample = [&] {
    return OnLoop(io, [&] {
      ever_moved = ever_moved || create.moving();
      return create.drive_commands();
    });
  };
  Daemon("robot", Config((dir_ / "create").string()));
  RawLcm raw;
  MillisUntil([&] { return Log("robot").find("robot base: ready") != std::string::npos; }, 3000ms);
  ASSERT_NE(Log("robot").find("robot base: ready"), std::string::npos) << Log("robot");
  const auto forward = nav::DriveFromCurvature(0.3, 0);
  auto burst = [&](auto publish) {
    for (int i = 0; i < 10; ++i) {
      publish(i);
      std::this_thread::sleep_for(20ms);
      drives_seen = sample();
    }
  };

  // Forged: signed with another key, 10 times.
  burst([&](int i) {
    raw.PublishDrive(TestKey(3), "controller/evil", i, msg::NowMicros(), forward);
  });
  EXPECT_FALSE(ever_moved);
  // A genuine command, kept, to be replayed: it moves the robot (so the rest is meaningful).
  raw.Keep("IDOG_DRIVE");
  std::this_thread::sleep_for(50ms);
  raw.PublishDrive(key_, "controller/test", 100, msg::NowMicros(), forward);
  MillisUntil([&] { return OnLoop(io, [&] { return create.moving(); }); }, 500ms);
  EXPECT_TRUE(OnLoop(io, [&] { return create.moving(); })) << Log("robot");
  // Without more commands the watchdog stops it.
  MillisUntil([&] { return !OnLoop(io, [&] { return create.moving(); }); }, 1000ms);
  ASSERT_FALSE(OnLoop(io, [&] { return create.moving(); }));
  ever_moved = false;
  std::vector<std::uint8_t> genuine;
  for (const auto& [t, bytes] : raw.Kept("IDOG_DRIVE")) genuine = bytes;
  ASSERT_FALSE(genuine.empty());
  // Replayed exactly, once older than the allowed 0.5 s, ten times.
  std::this_thread::sleep_for(400ms);
  burst([&](int) { raw.PublishRaw("IDOG_DRIVE", genuine); });
  // The same sequence number again, freshly stamped and correctly signed (a replay within the
  // age window), and an older sequence number never used (out of order).
  burst([&](int) { raw.PublishDrive(key_, "controller/test", 100, msg::NowMicros(), forward); });
  burst([&](int) { raw.PublishDrive(key_, "controller/test", 50, msg::NowMicros(), forward); });
  EXPECT_FALSE(ever_moved);

  EXPECT_EQ(Stop("robot"), 0);
  const std::string log = Log("robot");
  EXPECT_NE(log.find("dropped a message on IDOG_DRIVE: unauthenticated"), std::string::npos) << log;
  EXPECT_NE(log.find("unauthenticated 10"), std::string::npos) << log;
  EXPECT_NE(log.find("too old 10"), std::string::npos) << log;
  // Ten with the used sequence number, then the older one: out of order once, replayed after.
  EXPECT_NE(log.find("replayed 19"), std::string::npos) << log;
  EXPECT_NE(log.find("out of order 1"), std::string::npos) << log;
  (void)drives_seen;
  work.reset();
  io.stop();
  loop.join();
}

TEST_F(Daemons, RefuseAnUnknownModuleAMissingKeyAndAReplayIntoTheRobot) {
  const std::string cfg = Config("sim");
  Spawn("x", {"daemon", "wheels", "--config", cfg}, "x.log");
  EXPECT_EQ(Stop("x", 0), 2);
  EXPECT_NE(Log("x").find("there is no module \"wheels\"; the modules are: speech, robot"),
            std::string::npos)
      << Log("x");
  Spawn("r", {"daemon", "robot", "--replay", "--config", cfg}, "r.log");
  EXPECT_EQ(Stop("r", 0), 2);
  EXPECT_NE(Log("r").find("never takes a replayed session"), std::string::npos) << Log("r");
  fs::remove(key_path_);
  Spawn("k", {"daemon", "robot", "--config", cfg}, "k.log");
  EXPECT_EQ(Stop("k", 0), 1);
  EXPECT_NE(Log("k").find("cannot join the LCM bus: the key file"), std::string::npos) << Log("k");
}

TEST_F(Daemons, TheSelftestChecksTheKeyAndTheBus) {
  const std::string cfg = Config("sim");
  auto selftest = [&](const std::string& name) {
    const std::string json = (dir_ / (name + ".json")).string();
    Spawn(name,
          {"-c", std::string(IDOG_BINARY) + " selftest --daemon --json --config " + cfg + " > " +
                     json},
          name + ".log", "sh");
    const int status = Stop(name, 0);
    std::ifstream in(json);
    std::string line;
    std::getline(in, line);
    return std::make_pair(status, line);
  };
  const auto [ok_status, ok] = selftest("ok");
  EXPECT_EQ(ok_status, 0) << ok << Log("ok");
  EXPECT_NE(ok.find("\"name\":\"lcm\",\"passed\":true"), std::string::npos) << ok;
  ::chmod(key_path_.c_str(), 0644);
  const auto [bad_status, bad] = selftest("bad");
  EXPECT_EQ(bad_status, 1);
  EXPECT_NE(bad.find("\"name\":\"lcm\",\"passed\":false"), std::string::npos) << bad;
  EXPECT_NE(bad.find("may be read by other users"), std::string::npos) << bad;
  // Without --daemon the bus is not checked: `idog run` does not use it.
  const std::string json = (dir_ / "run.json").string();
  Spawn("run", {"-c", std::string(IDOG_BINARY) + " selftest --json --config " + cfg + " > " + json},
        "run.log", "sh");
  EXPECT_EQ(Stop("run", 0), 0);
  std::ifstream in(json);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.find("\"name\":\"lcm\""), std::string::npos) << line;
}

// The drive commands and guide transitions in a session, with their times (microseconds).
struct Session {
  std::vector<std::pair<std::int64_t, nav::DriveCommand>> drives;
  std::vector<std::pair<std::int64_t, std::string>> transitions;  // "guiding -> avoiding"
  std::int64_t first_vision_us = -1;
  void Add(const std::string& channel, std::int64_t t, const std::uint8_t* data, int n) {
    idog_lcm::signed_t s;
    if (s.decode(data, 0, n) != n) return;
    if (channel == "IDOG_VISION" && first_vision_us < 0) first_vision_us = t;
    if (channel == "IDOG_DRIVE") {
      idog_lcm::drive_t d;
      d.decode(s.payload.data(), 0, s.payload_size);
      if (auto m = FromLcm(d)) drives.push_back({t, m->command});
    }
    if (channel == "IDOG_STATUS") {
      idog_lcm::status_t st;
      st.decode(s.payload.data(), 0, s.payload_size);
      if (st.has_transition) transitions.push_back({t, st.from_state + " -> " + st.to_state});
    }
  }
};

TEST_F(Daemons, ASessionRecordedWithLcmLoggerReplaysIntoAControllerWithTheSameCommands) {
  const std::string cfg = Config("sim");
  const std::string file = (dir_ / "session.lcmlog").string();
  Spawn("logger", {"-q", "-f", "--lcm-url", kUrl, file}, "logger.log", "lcm-logger");
  std::this_thread::sleep_for(300ms);
  for (const char* m : {"robot", "laser", "vision", "controller"}) {
    Daemon(m, cfg, {"--duration", "6"});
  }
  for (const char* m : {"robot", "laser", "vision", "controller"}) EXPECT_EQ(Stop(m, 0), 0) << m;
  std::this_thread::sleep_for(200ms);
  Stop("logger", SIGINT);

  Session original;
  lcm_eventlog_t* log = lcm_eventlog_create(file.c_str(), "r");
  ASSERT_NE(log, nullptr);
  while (lcm_eventlog_event_t* e = lcm_eventlog_read_next_event(log)) {
    original.Add(e->channel, e->timestamp, static_cast<const std::uint8_t*>(e->data), e->datalen);
    lcm_eventlog_free_event(e);
  }
  lcm_eventlog_destroy(log);
  ASSERT_GT(original.drives.size(), 50u);
  ASSERT_FALSE(original.transitions.empty());

  // Replay the controller's inputs only into a new controller, and keep what it says.
  RawLcm raw;
  for (const char* c : {"IDOG_DRIVE", "IDOG_STATUS", "IDOG_VISION"}) raw.Keep(c);
  Daemon("controller", cfg, {"--replay"});
  std::this_thread::sleep_for(500ms);
  Spawn("player", {"-e", "IDOG_(VISION|OBSTACLES|BASE|USER)", "-l", kUrl, file}, "player.log",
        "lcm-logplayer");
  EXPECT_EQ(Stop("player", 0), 0);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(Stop("controller"), 0);
  EXPECT_NE(Log("controller").find("replay"), std::string::npos);
  Session replayed;
  for (const char* c : {"IDOG_DRIVE", "IDOG_STATUS", "IDOG_VISION"}) {
    for (const auto& [t, bytes] : raw.Kept(c))
      replayed.Add(c, t, bytes.data(), static_cast<int>(bytes.size()));
  }
  ASSERT_GT(replayed.drives.size(), 50u) << Log("controller");
  ASSERT_GE(replayed.first_vision_us, 0);

  // The same transitions in the same order while the recording lasts (after it, the replayed
  // controller rightly finds its inputs gone and stops with a fault).
  const std::int64_t shift = original.first_vision_us - replayed.first_vision_us;
  const std::int64_t recorded_end = original.drives.back().first;
  std::vector<std::string> a, b;
  for (const auto& [t, x] : original.transitions) a.push_back(x);
  for (const auto& [t, x] : replayed.transitions)
    if (t + shift <= recorded_end) b.push_back(x);
  EXPECT_EQ(a, b);

  // The same commands: each original command during guiding against the replayed one nearest
  // in time (the two sessions aligned on their first vision result). The controller's 10 Hz
  // period starts at a different phase in the replay, so a command may see the previous or next
  // scan; the body motion they ask for must agree closely.
  int compared = 0, same = 0, exactly = 0;
  double worst_forward = 0, worst_yaw = 0;
  std::vector<double> yaw_diffs;
  const std::int64_t start = original.drives.front().first + 1'000'000,
                     end = original.drives.back().first - 300'000;
  for (const auto& [t, c] : original.drives) {
    if (t < start || t > end) continue;
    const auto nearest = std::min_element(
        replayed.drives.begin(), replayed.drives.end(), [&, t = t](const auto& x, const auto& y) {
          return std::llabs(x.first + shift - t) < std::llabs(y.first + shift - t);
        });
    const nav::BodyVelocity o = nav::ToBodyVelocity(c), r = nav::ToBodyVelocity(nearest->second);
    const double df = std::abs(o.forward_mps - r.forward_mps),
                 dy = std::abs(o.yaw_rate_rps - r.yaw_rate_rps);
    worst_forward = std::max(worst_forward, df);
    worst_yaw = std::max(worst_yaw, dy);
    ++compared;
    if (df <= 0.03 && dy <= 0.05) ++same;
    if (c == nearest->second) ++exactly;
  }
  std::printf(
      "replay: %d commands compared, %d agree (%.1f %%), %d identical; worst difference "
      "%.3f m/s, %.3f rad/s\n",
      compared, same, 100.0 * same / std::max(compared, 1), exactly, worst_forward, worst_yaw);
  EXPECT_GT(compared, 30);
  EXPECT_GE(same, compared * 95 / 100);
}

}  // namespace
}  // namespace idog::app::lcmbus
