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
#include "tests/app/lcm_support.hpp"
#include "tests/app/view_client.hpp"
#include "tests/emulators/create_emulator.hpp"
#include "tests/support/spawn.hpp"

namespace idog::app::lcmbus {
namespace {

using namespace test;
namespace asio = boost::asio;
using namespace std::chrono_literals;

class Daemons : public WithKey {
 protected:
  void TearDown() override {
    for (auto& [name, pid] : pids_) {
      if (pid > 0) {
        kill(pid, SIGKILL);
        waitpid(pid, nullptr, 0);
      }
    }
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string Config(const std::string& robot_port, bool autostart = true) {
    const std::string p = (dir_ / "idog.toml").string();
    std::ofstream(p) << "[robot]\nport = \"" << robot_port
                     << "\"\n[audio]\nsink = \"wav:" << (dir_ / "speech.wav").string()
                     << "\"\nearcons = \"" << IDOG_SOUNDS_DIR
                     << "\"\n[guide]\nautostart = " << (autostart ? "true" : "false")
                     << "\n[sim]\nscenario = \"" << IDOG_SCENARIO_DIR
                     << "/straight_offset.toml\"\n[lcm]\nurl = \"" << kUrl << "\"\nkey_file = \""
                     << key_path_ << "\"\n";
    return p;
  }
  pid_t Spawn(const std::string& name, std::vector<std::string> args, const std::string& log,
              const std::string& program = IDOG_BINARY) {
    args.insert(args.begin(), program);
    const pid_t pid = idog::testing::SpawnWithLog(args, (dir_ / log).string(), true);
    EXPECT_GT(pid, 0) << program;
    pids_[name] = pid;
    return pid;
  }
  pid_t Daemon(const std::string& module, const std::string& config,
               std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"daemon", module, "--config", config};
    args.insert(args.end(), extra.begin(), extra.end());
    return Spawn(module, args, module + ".log");
  }
  int Stop(const std::string& name, int sig = SIGTERM) {
    const pid_t pid = pids_[name];
    if (pid <= 0) return -1;
    if (sig) kill(pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    pids_[name] = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string Log(const std::string& module) {
    std::ifstream in(dir_ / (module + ".log"));
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  std::map<std::string, pid_t> pids_;
};

// Runs `f` on the emulator's thread and waits for its answer.
template <typename F>
auto OnLoop(asio::io_context& io, F f) {
  std::promise<decltype(f())> p;
  asio::post(io, [&] { p.set_value(f()); });
  return p.get_future().get();
}

template <typename F>
double MillisUntil(F done, std::chrono::milliseconds limit) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!done() && std::chrono::steady_clock::now() - t0 < limit) std::this_thread::sleep_for(2ms);
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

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
  EXPECT_NE(said.find("The camera is not working. Stopped."), std::string::npos) << said;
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

// A robot daemon on the Create emulator, driven by signed commands from the test at 10 Hz.
class RobotDaemon : public Daemons {
 protected:
  void SetUp() override {
    Daemons::SetUp();
    create_ = std::make_unique<testing::CreateEmulator>(io_.get_executor(),
                                                       testing::CreateEmulatorOptions{
                                                           (dir_ / "create").string()});
    ASSERT_TRUE(create_->Start());
    loop_ = std::thread([this] { io_.run(); });
    Daemon("robot", Config((dir_ / "create").string()));
    MillisUntil([&] { return Log("robot").find("robot base: ready") != std::string::npos; },
                3000ms);
    ASSERT_NE(Log("robot").find("robot base: ready"), std::string::npos) << Log("robot");
  }
  void TearDown() override {
    StopDriving();
    work_.reset();
    io_.stop();
    if (loop_.joinable()) loop_.join();
    Daemons::TearDown();
  }
  // Signed drives forward at 10 Hz until StopDriving.
  void StartDriving() {
    driver_ = std::thread([this] {
      RawLcm raw;
      const auto forward = nav::DriveFromCurvature(0.3, 0);
      while (!stop_driving_) {
        raw.PublishDrive(key_, "controller/test", sent_++, msg::NowMicros(), forward);
        std::this_thread::sleep_for(100ms);
      }
    });
  }
  void StopDriving() {
    stop_driving_ = true;
    if (driver_.joinable()) driver_.join();
  }
  bool Moving() {
    return OnLoop(io_, [&] { return create_->moving(); });
  }
  pid_t Worker() {
    const std::string log = Log("robot");
    const auto at = log.find("the worker (pid ");
    return at == std::string::npos ? -1 : std::stoi(log.substr(at + 16));
  }
  // A datagram from a plain UDP socket, as anyone on the network may send it.
  static void SendRaw(const std::vector<std::uint8_t>& bytes, const char* to = "239.255.76.67") {
    asio::io_context io;
    asio::ip::udp::socket s(io, asio::ip::udp::v4());
    s.set_option(asio::ip::multicast::hops(0));
    boost::system::error_code ec;
    s.send_to(asio::buffer(bytes), {asio::ip::make_address(to), 7667}, 0, ec);
  }

  asio::io_context io_;
  asio::executor_work_guard<asio::io_context::executor_type> work_ = asio::make_work_guard(io_);
  std::unique_ptr<testing::CreateEmulator> create_;
  std::thread loop_, driver_;
  std::atomic<bool> stop_driving_{false};
  std::atomic<std::int64_t> sent_{0};
};

std::vector<std::uint8_t> Be32(std::initializer_list<std::uint32_t> xs) {
  std::vector<std::uint8_t> v;
  for (std::uint32_t x : xs) {
    for (int sh = 24; sh >= 0; sh -= 8) v.push_back(static_cast<std::uint8_t>(x >> sh));
  }
  return v;
}

// Two unauthenticated datagrams ended any daemon inside liblcm 1.3.1 (a first fragment, then a
// fragment shorter than its header: the copy's size wrapped). Now they are counted and logged,
// and the robot goes on taking genuine commands. Also sent by unicast to this computer's own
// address, which the bus's socket (bound to the group) never sees.
TEST_F(RobotDaemon, TheShortFragmentThatEndedLiblcmIsCountedAndTheRobotDrivesOn) {
  StartDriving();
  MillisUntil([&] { return Moving(); }, 2000ms);
  ASSERT_TRUE(Moving()) << Log("robot");
  std::vector<std::uint8_t> first = Be32({0x4c433033, 1, 1000, 12});
  const std::uint8_t fragment_0_of_2[] = {0, 0, 0, 2};
  first.insert(first.end(), std::begin(fragment_0_of_2), std::end(fragment_0_of_2));
  for (char c : std::string("IDOG_DRIVE")) first.push_back(static_cast<std::uint8_t>(c));
  first.push_back(0);
  first.insert(first.end(), 100, 'x');
  const auto second = Be32({0x4c433033, 1, 1000, 4});
  for (int i = 0; i < 5; ++i) {
    SendRaw(first);
    SendRaw(second);
    SendRaw(first, "127.0.0.1");
    SendRaw(second, "127.0.0.1");
  }
  std::this_thread::sleep_for(1500ms);
  EXPECT_TRUE(Moving()) << Log("robot");
  const long sent_before_stop = sent_;
  StopDriving();
  EXPECT_EQ(Stop("robot"), 0) << Log("robot");
  const std::string log = Log("robot");
  EXPECT_EQ(log.find("no drive command for"), std::string::npos) << log;
  EXPECT_NE(log.find("dropped a message: malformed, a fragment that does not fit its message"),
            std::string::npos)
      << log;
  // Five of each kind by multicast; none of the unicast ones arrive.
  EXPECT_NE(log.find("messages received: accepted "), std::string::npos) << log;
  EXPECT_NE(log.find("malformed 10"), std::string::npos) << log;
  EXPECT_GE(sent_before_stop, 15);
}

// Forged drives as fast as one process can send them, for 5 s, while the controller's signed
// drives come at 10 Hz: every genuine one is taken and the watchdog never stops the base.
TEST_F(RobotDaemon, AFloodOfForgedDrivesStarvesNoGenuineOne) {
  std::atomic<bool> flooding{true};
  std::atomic<long> forged{0};
  std::thread flooder([&] {
    asio::io_context io;
    asio::ip::udp::socket s(io, asio::ip::udp::v4());
    s.set_option(asio::ip::multicast::hops(0));
    const asio::ip::udp::endpoint to(asio::ip::make_address("239.255.76.67"), 7667);
    // A well-formed signed_t with a MAC of zeros: each costs the robot a MAC to refuse.
    idog_lcm::signed_t e;
    e.sender = "controller/evil";
    e.t_us = msg::NowMicros();
    const idog_lcm::drive_t d = ToLcm(msg::Drive{e.t_us, nav::DriveFromCurvature(0.5, 0), false});
    e.payload_size = d.getEncodedSize();
    e.payload.resize(static_cast<std::size_t>(e.payload_size));
    d.encode(e.payload.data(), 0, e.payload_size);
    std::vector<std::uint8_t> datagram = Be32({0x4c433032, 0});
    for (char c : std::string("IDOG_DRIVE")) datagram.push_back(static_cast<std::uint8_t>(c));
    datagram.push_back(0);
    const std::size_t header = datagram.size();
    datagram.resize(header + static_cast<std::size_t>(e.getEncodedSize()));
    e.encode(datagram.data() + header, 0, e.getEncodedSize());
    boost::system::error_code ec;
    // Freshly stamped, with a new sequence number each: none is refused before its MAC.
    for (std::int64_t seq = 0; flooding; ++seq) {
      if (seq % 256 == 0) e.t_us = msg::NowMicros();
      e.seq = seq;
      e.encode(datagram.data() + header, 0, e.getEncodedSize());
      s.send_to(asio::buffer(datagram), to, 0, ec);
      ++forged;
    }
  });
  std::this_thread::sleep_for(200ms);
  StartDriving();
  MillisUntil([&] { return Moving(); }, 2000ms);
  ASSERT_TRUE(Moving()) << Log("robot");
  const std::size_t from = Log("robot").size();
  int still = 0;
  for (int i = 0; i < 100; ++i) {
    std::this_thread::sleep_for(50ms);
    if (!Moving()) ++still;
  }
  const std::string during = Log("robot").substr(from);
  StopDriving();
  flooding = false;
  flooder.join();
  const long genuine = sent_;
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(Stop("robot"), 0);
  const std::string log = Log("robot");
  std::printf("forged datagrams sent: %ld in 5.2 s; genuine drives sent: %ld\n", forged.load(),
              genuine);
  const auto at = log.find("messages received: accepted ");
  ASSERT_NE(at, std::string::npos) << log;
  const long accepted = std::stol(log.substr(at + 28));
  std::printf("%s", log.substr(at).c_str());
  EXPECT_EQ(accepted, genuine) << log;
  // While the genuine drives came, the watchdog never stopped the base.
  EXPECT_EQ(during.find("no drive command for"), std::string::npos) << during;
  EXPECT_EQ(still, 0);
  EXPECT_NE(log.find("unauthenticated"), std::string::npos) << log;
  EXPECT_GT(forged, 10000);
}

// The worker of `idog daemon robot` killed while driving: its guardian stops the base.
TEST_F(RobotDaemon, AKilledOrSegfaultedWorkerLeavesTheBaseStopped) {
  for (int sig : {SIGSEGV, SIGKILL}) {
    SCOPED_TRACE(sig);
    StartDriving();
    MillisUntil([&] { return Moving(); }, 2000ms);
    ASSERT_TRUE(Moving()) << Log("robot");
    const pid_t worker = Worker();
    ASSERT_GT(worker, 0) << Log("robot");
    kill(worker, sig);
    const double ms = MillisUntil([&] { return !Moving(); }, 2000ms);
    EXPECT_FALSE(Moving());
    EXPECT_LT(ms, 300);
    std::printf("idog daemon robot's worker SIG%s -> base stopped: %.1f ms\n", sigabbrev_np(sig),
                ms);
    // The drives go on arriving; nobody is left to act on them, and the base stays still.
    std::this_thread::sleep_for(500ms);
    EXPECT_FALSE(Moving());
    EXPECT_TRUE(OnLoop(io_, [&] { return create_->drives().back().IsStop(); }));
    StopDriving();
    int status = 0;
    waitpid(pids_["robot"], &status, 0);
    pids_["robot"] = -1;
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 128 + sig) << status;
    EXPECT_NE(Log("robot").find(std::string("was ended by SIG") + sigabbrev_np(sig)),
              std::string::npos)
        << Log("robot");
    if (sig == SIGSEGV) {
      // Again, for the next signal: a fresh daemon and fresh drives.
      stop_driving_ = false;
      fs::remove(dir_ / "robot.log");
      Daemon("robot", Config((dir_ / "create").string()));
      MillisUntil([&] { return Log("robot").find("robot base: ready") != std::string::npos; },
                  3000ms);
    }
  }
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
          {"-c", std::string(IDOG_BINARY) + " selftest --json --config " + cfg + " > " + json},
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
