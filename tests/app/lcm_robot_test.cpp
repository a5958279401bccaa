// The robot module's daemon under attack and under a dying process: the liblcm short fragment,
// a flood of forged drives, and its worker killed while driving (its base guardian). Each test
// runs in its own network namespace (tests/netns-run).
#include <signal.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "app/lcm/convert.hpp"
#include "idog_lcm/signed_t.hpp"
#include "tests/app/lcm_daemons.hpp"
#include "tests/app/lcm_support.hpp"
#include "tests/emulators/create_emulator.hpp"

namespace idog::app::lcmbus {
namespace {

using namespace test;
namespace asio = boost::asio;
using namespace std::chrono_literals;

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
  // UDP on a loopback flooded with 140 000 datagrams a second may lose one in the kernel before
  // the daemon reads it (a clean-clone run under the sanitizers lost 2 of 52): what the daemon
  // receives of the genuine ones it accepts, nearly all of them; what matters to the user is
  // below, the base never stopped while they came.
  EXPECT_LE(accepted, genuine) << log;
  EXPECT_GE(accepted, genuine * 9 / 10) << log;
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

}  // namespace
}  // namespace idog::app::lcmbus
