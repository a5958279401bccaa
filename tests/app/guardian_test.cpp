// The base's guardian (app/guardian.hpp) end to end: `idog run` driving the Create emulator on
// the real drivers, its worker killed by SIGSEGV and by SIGKILL (which no handler sees). The base
// must be stopped within 0.3 s, stay stopped, and be left in the config's stop mode; and
// `idog base-stop` does the same from outside.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <regex>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/videoio.hpp>

#include "devices/create/crash_stop.hpp"
#include "devices/sim/synthetic_corridor.hpp"
#include "tests/emulators/create_emulator.hpp"
#include "tests/emulators/urg_emulator.hpp"
#include "tests/support/spawn.hpp"
#include "tests/support/test_dir.hpp"

namespace idog::app {
namespace {

namespace fs = std::filesystem;
namespace asio = boost::asio;
using namespace std::chrono_literals;
using devices::create::OiMode;

template <typename F>
auto OnLoop(asio::io_context& io, F f) {
  std::promise<decltype(f())> p;
  asio::post(io, [&] { p.set_value(f()); });
  return p.get_future().get();
}

// The emulated laser (walls 1.1 m to each side, nothing ahead), the emulated Create, a recorded
// corridor for the camera, and `idog run` on them.
class Guardian : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::FreshTestDir("guardian");
    testing::UrgEmulatorOptions uo;
    uo.link = (dir_ / "urg").string();
    uo.scans = {std::vector<std::uint16_t>(682)};
    for (int i = 0; i < 682; ++i) {
      const double a = (44 + i - 384) * 2 * M_PI / 1024;
      const double side = std::abs(std::sin(a)) > 0.05 ? 1.1 / std::abs(std::sin(a)) : 5.0;
      uo.scans[0][static_cast<std::size_t>(i)] =
          static_cast<std::uint16_t>(std::min(5000.0, side * 1000));
    }
    urg_ = std::make_unique<testing::UrgEmulator>(io_.get_executor(), uo);
    testing::CreateEmulatorOptions co;
    co.link = (dir_ / "create").string();
    create_ = std::make_unique<testing::CreateEmulator>(io_.get_executor(), co);
    ASSERT_TRUE(urg_->Start());
    ASSERT_TRUE(create_->Start());
    loop_ = std::thread([this] { io_.run(); });
    video_ = (dir_ / "walk.avi").string();
    cv::VideoWriter w(video_, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 15, {640, 480});
    for (int i = 0; i < 10; ++i) {
      devices::sim::SyntheticCorridorOptions o;
      o.seed = static_cast<std::uint64_t>(i + 1);
      w.write(devices::sim::DrawSyntheticCorridor(o));
    }
  }
  void TearDown() override {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    work_.reset();
    io_.stop();
    loop_.join();
    fs::remove_all(dir_);
  }
  std::string Config(const std::string& robot_extra = "") {
    const std::string p = (dir_ / "real.toml").string();
    std::ofstream(p) << "[camera]\nsource = \"" << video_ << "\"\n[lidar]\nport = \""
                     << (dir_ / "urg").string() << "\"\n[robot]\nport = \""
                     << (dir_ / "create").string() << "\"\n"
                     << robot_extra << "[audio]\nsink = \"wav:" << (dir_ / "s.wav").string()
                     << "\"\nearcons = \"" IDOG_SOUNDS_DIR "\"\n[guide]\nautostart = true\n";
    return p;
  }
  std::string Log() {
    std::ifstream in(dir_ / "stderr.txt");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  bool Moving() {
    return OnLoop(io_, [&] { return create_->moving(); });
  }
  // The worker's pid, from the guardian's first line.
  pid_t Worker() {
    static const std::regex re("the worker \\(pid ([0-9]+)\\)");
    std::smatch m;
    const std::string log = Log();
    return std::regex_search(log, m, re) ? static_cast<pid_t>(std::stoi(m[1])) : -1;
  }
  // Starts `idog run` and waits until it drives the emulated base forward.
  void StartDriving(const std::string& robot_extra = "") {
    pid_ = testing::SpawnWithLog({IDOG_BINARY, "run", "--config", Config(robot_extra)},
                                 (dir_ / "stderr.txt").string());
    ASSERT_GT(pid_, 0);
    const auto t0 = std::chrono::steady_clock::now();
    while (!Moving() && std::chrono::steady_clock::now() - t0 < 6s) std::this_thread::sleep_for(10ms);
    ASSERT_TRUE(Moving()) << Log();
  }
  // Kills the worker with `sig`; the milliseconds until the base stopped.
  double KillWorkerAndTimeTheStop(int sig) {
    const pid_t worker = Worker();
    EXPECT_GT(worker, 0) << Log();
    EXPECT_NE(worker, pid_);
    if (worker <= 0) return 1e9;
    const std::size_t drives_before = OnLoop(io_, [&] { return create_->drives().size(); });
    const auto t0 = std::chrono::steady_clock::now();
    kill(worker, sig);
    while (Moving() && std::chrono::steady_clock::now() - t0 < 2s) std::this_thread::sleep_for(1ms);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_FALSE(Moving());
    EXPECT_GT(OnLoop(io_, [&] { return create_->drives().size(); }), drives_before);
    return ms;
  }
  // After the stop: nothing moves it again, the guardian exits as the worker did.
  void ExpectStoppedForGood(int sig, OiMode mode) {
    std::this_thread::sleep_for(600ms);
    EXPECT_FALSE(Moving());
    const auto drives = OnLoop(io_, [&] { return create_->drives(); });
    ASSERT_FALSE(drives.empty());
    EXPECT_TRUE(drives.back().IsStop());
    EXPECT_EQ(OnLoop(io_, [&] { return create_->mode(); }), mode);
    EXPECT_FALSE(OnLoop(io_, [&] { return create_->streaming(); }));
    int status = 0;
    ASSERT_EQ(waitpid(pid_, &status, 0), pid_);
    pid_ = -1;
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 128 + sig);
    const std::string log = Log();
    EXPECT_NE(log.find(std::string("was ended by SIG") + sigabbrev_np(sig) +
                       "; the base guardian stopped the base"),
              std::string::npos)
        << log;
  }

  fs::path dir_;
  asio::io_context io_;
  asio::executor_work_guard<asio::io_context::executor_type> work_ = asio::make_work_guard(io_);
  std::unique_ptr<testing::UrgEmulator> urg_;
  std::unique_ptr<testing::CreateEmulator> create_;
  std::thread loop_;
  std::string video_;
  pid_t pid_ = -1;
};

// SIGKILL: no handler runs in the worker; only the guardian can stop the base. Without it the
// emulator goes on at the last Drive for ever.
TEST_F(Guardian, AKilledWorkerLeavesTheBaseStoppedWithinAThirdOfASecond) {
  StartDriving();
  const double ms = KillWorkerAndTimeTheStop(SIGKILL);
  EXPECT_LT(ms, 300);
  std::printf("idog run's worker SIGKILL -> base stopped: %.1f ms\n", ms);
  ExpectStoppedForGood(SIGKILL, OiMode::kPassive);
}

TEST_F(Guardian, ASegfaultingWorkerLeavesTheBaseStoppedInTheConfigsMode) {
  StartDriving("stop_mode = \"safe\"\n");
  const double ms = KillWorkerAndTimeTheStop(SIGSEGV);
  EXPECT_LT(ms, 300);
  std::printf("idog run's worker SIGSEGV -> base stopped: %.1f ms\n", ms);
  ExpectStoppedForGood(SIGSEGV, OiMode::kSafe);
}

// systemd's SIGTERM goes to the guardian (the unit's main process): the worker gets it, stops the
// base itself, says so, and the guardian exits 0 with it.
TEST_F(Guardian, SigtermToTheGuardianEndsTheWorkerCleanly) {
  StartDriving();
  kill(pid_, SIGTERM);
  int status = 0;
  ASSERT_EQ(waitpid(pid_, &status, 0), pid_);
  pid_ = -1;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status << Log();
  EXPECT_FALSE(Moving());
  EXPECT_NE(Log().find("stopping: asked to end (SIGTERM)"), std::string::npos) << Log();
}

// The guardian killed: the worker is told (PR_SET_PDEATHSIG), stops the base and ends.
TEST_F(Guardian, AKilledGuardianMakesTheWorkerStopTheBaseAndEnd) {
  StartDriving();
  const pid_t worker = Worker();
  ASSERT_GT(worker, 0);
  kill(pid_, SIGKILL);
  waitpid(pid_, nullptr, 0);
  pid_ = -1;
  const auto t0 = std::chrono::steady_clock::now();
  while (Moving() && std::chrono::steady_clock::now() - t0 < 2s) std::this_thread::sleep_for(2ms);
  EXPECT_FALSE(Moving());
  // The worker ends (it is no longer our child: wait for its /proc entry to go).
  while (fs::exists("/proc/" + std::to_string(worker)) &&
         std::chrono::steady_clock::now() - t0 < 5s) {
    std::this_thread::sleep_for(10ms);
  }
  std::ifstream stat("/proc/" + std::to_string(worker) + "/stat");
  std::string line;
  std::getline(stat, line);
  EXPECT_TRUE(line.empty() || line.find(") Z") != std::string::npos) << line;
  EXPECT_FALSE(Moving());
}

// `idog base-stop` (the units' ExecStopPost=): the base driven by hand, then stopped from outside.
TEST_F(Guardian, BaseStopStopsADrivingBaseFromOutside) {
  const int fd = open((dir_ / "create").c_str(), O_RDWR | O_NOCTTY);
  ASSERT_GE(fd, 0);
  const std::uint8_t start_safe_drive[] = {128, 131, 137, 0x01, 0x2c, 0x80, 0x00};
  ASSERT_EQ(write(fd, start_safe_drive, sizeof start_safe_drive), 7);
  // A command cut off half way, as a killed program can leave it: Drive, velocity's high byte.
  const std::uint8_t cut[] = {137, 0x01};
  ASSERT_EQ(write(fd, cut, sizeof cut), 2);
  const auto t0 = std::chrono::steady_clock::now();
  while (!Moving() && std::chrono::steady_clock::now() - t0 < 1s) std::this_thread::sleep_for(2ms);
  ASSERT_TRUE(Moving());
  const pid_t p = testing::SpawnWithLog(
      {IDOG_BINARY, "base-stop", "--config", Config()}, (dir_ / "stderr.txt").string());
  EXPECT_EQ(testing::WaitExit(p), 0) << Log();
  std::this_thread::sleep_for(100ms);
  EXPECT_FALSE(Moving());
  EXPECT_EQ(OnLoop(io_, [&] { return create_->mode(); }), OiMode::kPassive);
  // The cut command was completed by the resync zeros (velocity 0x0100, radius 0: a brief
  // misreading), and every command after it is a stop.
  const auto drives = OnLoop(io_, [&] { return create_->drives(); });
  ASSERT_GE(drives.size(), 3u);
  EXPECT_TRUE(drives.back().IsStop());
  EXPECT_TRUE(drives[drives.size() - 2].IsStop());
  // Not the robot module's daemon: nothing to do, nothing written.
  const std::size_t bytes = OnLoop(io_, [&] { return create_->received().size(); });
  const pid_t q = testing::SpawnWithLog(
      {IDOG_BINARY, "base-stop", "--config", Config(), "--module", "vision"},
      (dir_ / "stderr.txt").string(), true);
  EXPECT_EQ(testing::WaitExit(q), 0);
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(OnLoop(io_, [&] { return create_->received().size(); }), bytes);
  close(fd);
}

// Each serial port is held by one program (devices/common/serial.hpp). A self-test started
// beside a guiding run opens none of the devices: it asks the running iDog over its live view
// how its devices are, or, with the view off, says who has them and what to do; the run goes on
// unharmed either way. (Before: the self-test said "ok base" and the run's base "stopped
// answering"; then it was refused the ports and failed every device check.)
using ExclusivePorts = Guardian;

std::string Selftest(const std::string& config, int* rc) {
  const std::string cmd = std::string(IDOG_BINARY) + " selftest --config " + config + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  if (!p) return out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  *rc = pclose(p);
  return out;
}

TEST_F(ExclusivePorts, ASelftestBesideARunningGuideWithNoViewSaysWhoHasTheDevices) {
  StartDriving();
  std::this_thread::sleep_for(300ms);
  int rc = 0;
  const std::string out = Selftest(Config(), &rc);
  EXPECT_NE(rc, 0) << out;
  EXPECT_NE(out.find("FAIL running"), std::string::npos) << out;
  EXPECT_NE(out.find("idog (pid"), std::string::npos) << out;
  EXPECT_NE(out.find("its live view is off"), std::string::npos) << out;
  EXPECT_EQ(out.find("ok   base"), std::string::npos) << out;  // Nothing opened, nothing claimed.
  std::this_thread::sleep_for(500ms);
  EXPECT_TRUE(Moving()) << Log();
  const std::string log = Log();
  EXPECT_EQ(log.find("-> fault"), std::string::npos) << log;
  EXPECT_EQ(log.find("stopped answering"), std::string::npos) << log;
}

TEST_F(ExclusivePorts, ASelftestBesideARunningGuideAsksItAndTheRunGoesOn) {
  int port = 0;
  {
    boost::asio::io_context io;
    boost::asio::ip::tcp::acceptor a(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
    port = a.local_endpoint().port();
  }
  const std::string view = "[view]\nlisten = \"127.0.0.1:" + std::to_string(port) + "\"\n";
  StartDriving(view);
  std::this_thread::sleep_for(1500ms);  // The camera's frames through the corridor finder.
  int rc = 0;
  const std::string out = Selftest(Config(view), &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("ok   running"), std::string::npos) << out;
  EXPECT_NE(out.find("asked at http://127.0.0.1:" + std::to_string(port) + "/state.json: guiding"),
            std::string::npos)
      << out;
  for (const char* check : {"ok   camera", "ok   lidar", "ok   base"}) {
    EXPECT_NE(out.find(check), std::string::npos) << check << "\n" << out;
  }
  EXPECT_NE(out.find("the running iDog hears the laser scanner"), std::string::npos) << out;
  std::this_thread::sleep_for(500ms);
  EXPECT_TRUE(Moving()) << Log();
  const std::string log = Log();
  EXPECT_EQ(log.find("-> fault"), std::string::npos) << log;
  EXPECT_EQ(log.find("stopped answering"), std::string::npos) << log;
  EXPECT_EQ(log.find("in use by"), std::string::npos) << log;
}

TEST(StopSequence, ResynchronisesThenStopsTwiceAndSetsTheMode) {
  using devices::create::StopMode;
  const auto s = devices::create::StopSequence(StopMode::kPassive);
  ASSERT_EQ(s.size(), devices::create::kStopSequenceBytes);
  for (std::size_t i = 0; i < devices::create::kResyncBytes; ++i) EXPECT_EQ(s[i], 0) << i;
  const std::vector<std::uint8_t> tail(s.begin() + devices::create::kResyncBytes, s.end());
  EXPECT_EQ(tail, (std::vector<std::uint8_t>{137, 0, 0, 0x80, 0, 137, 0, 0, 0x80, 0, 150, 0, 128}));
  EXPECT_EQ(devices::create::StopSequence(StopMode::kSafe).back(), 131);
  // Longer than the data of the longest command the driver writes (a song of 16 notes).
  EXPECT_GT(devices::create::kResyncBytes, 2u + 2u * 16u);
}

}  // namespace
}  // namespace idog::app
