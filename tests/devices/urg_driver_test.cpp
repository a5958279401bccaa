// The URG-04LX driver end to end against the emulator on a pseudo-terminal, and the emulator
// byte for byte against the real captures.
#include "devices/hokuyo/urg_driver.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "tests/emulators/urg_emulator.hpp"
#include "tests/support/lidar_data.hpp"

namespace idog::devices::hokuyo {
namespace {

namespace asio = boost::asio;
using namespace std::chrono_literals;
using testing::UrgEmulator;
using testing::UrgEmulatorOptions;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string LinkPath(const char* name) {
  return (std::filesystem::temp_directory_path() /
          (std::string("idog_") + name + "_" + std::to_string(::getpid())))
      .string();
}

// Talks to the emulator as a raw client: writes `request`, collects `want` bytes.
std::string Exchange(asio::io_context& io, const std::string& path, const std::string& request,
                     std::size_t want) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY);
  EXPECT_GE(fd, 0);
  termios t{};
  tcgetattr(fd, &t);
  cfmakeraw(&t);
  tcsetattr(fd, TCSANOW, &t);
  asio::posix::stream_descriptor s(io, fd);
  asio::write(s, asio::buffer(request));
  std::string got;
  std::array<char, 4096> buf{};
  std::function<void()> read = [&] {
    s.async_read_some(asio::buffer(buf), [&](const boost::system::error_code& e, std::size_t n) {
      if (e) return;
      got.append(buf.data(), n);
      if (got.size() < want) read();
    });
  };
  read();
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (got.size() < want && std::chrono::steady_clock::now() < until) io.run_for(20ms);
  return got;
}

UrgEmulatorOptions RealData(const std::string& link, int scans) {
  UrgEmulatorOptions o;
  const auto real = testing::LoadMinesScans(IDOG_LIDAR_DIR "/mines-urg04lx/exp1.dat", scans);
  o.scans = real.ranges;
  o.timestamps_ms = real.timestamps_ms;
  o.link = link;
  return o;
}

TEST(UrgEmulator, MdStreamIsByteForByteTheRealCapture) {
  asio::io_context io;
  UrgEmulator emu(io.get_executor(), RealData(LinkPath("urg_md"), 10));
  ASSERT_TRUE(emu.Start());
  const std::string expected =
      ReadFile(IDOG_LIDAR_DIR "/mines-urg04lx/exp1_first10_MD0044072501000.scip");
  const std::string got = Exchange(io, emu.path(), "MD0044072501000\n", expected.size());
  EXPECT_EQ(got.size(), expected.size());
  EXPECT_TRUE(got == expected) << "first difference at byte "
                               << std::mismatch(got.begin(), got.end(), expected.begin()).first -
                                      got.begin();
}

TEST(UrgEmulator, InfoRepliesAreByteForByteTheRealUnits) {
  asio::io_context io;
  UrgEmulator emu(io.get_executor(), RealData(LinkPath("urg_info"), 1));
  ASSERT_TRUE(emu.Start());
  const std::string expected = ReadFile(IDOG_LIDAR_DIR "/urg04lx-info-replies/vv_pp_ii.scip");
  EXPECT_EQ(Exchange(io, emu.path(), "VV\nPP\nII\n", expected.size()), expected);
}

struct Harness {
  asio::io_context io;
  std::unique_ptr<UrgEmulator> emu;
  std::unique_ptr<UrgDriver> driver;
  std::vector<nav::LaserScan> scans;
  std::vector<UrgDriver::Event> events;
  std::vector<std::chrono::steady_clock::time_point> event_times, scan_times;

  explicit Harness(const char* name, bool scip11 = false,
                   std::chrono::milliseconds reopen = 100ms) {
    UrgEmulatorOptions o = RealData(LinkPath(name), 20);
    o.boots_in_scip11 = scip11;
    emu = std::make_unique<UrgEmulator>(io.get_executor(), o);
    EXPECT_TRUE(emu->Start());
    UrgOptions d;
    d.port = emu->path();
    d.reopen_min = reopen;
    driver = std::make_unique<UrgDriver>(
        io.get_executor(), d,
        [this](const nav::LaserScan& s) {
          scans.push_back(s);
          scan_times.push_back(std::chrono::steady_clock::now());
        },
        [this](const UrgDriver::Event& e) {
          events.push_back(e);
          event_times.push_back(std::chrono::steady_clock::now());
        });
  }
  void RunFor(std::chrono::milliseconds d) { io.run_for(d); }
  int Count(UrgDriver::EventKind k) const {
    int n = 0;
    for (const auto& e : events) n += e.kind == k;
    return n;
  }
};

TEST(UrgDriver, StartsUpFromPpAndStreamsRealScansAtTenHertz) {
  Harness h("urg_start");
  h.driver->Start();
  h.RunFor(1050ms);
  ASSERT_GE(h.Count(UrgDriver::EventKind::kStreaming), 1);
  EXPECT_NE(h.events[0].message.find("URG-04LX"), std::string::npos);
  EXPECT_NE(h.events[0].message.find("Sensor works well."), std::string::npos);
  ASSERT_GE(h.scans.size(), 8u);
  EXPECT_LE(h.scans.size(), 11u);
  EXPECT_EQ(h.scans[0].ranges_mm.size(), 682u);
  const auto real = testing::LoadMinesScans(IDOG_LIDAR_DIR "/mines-urg04lx/exp1.dat", 2);
  EXPECT_EQ(h.scans[0].ranges_mm, real.ranges[0]);
  EXPECT_EQ(h.scans[1].ranges_mm, real.ranges[1]);
  ASSERT_TRUE(h.driver->geometry());
  EXPECT_EQ(h.driver->geometry()->front_step, 384);
  const auto& c = h.emu->commands();
  ASSERT_GE(c.size(), 5u);
  EXPECT_EQ(c[0], "QT");
  EXPECT_EQ(c[1], "VV");
  EXPECT_EQ(c[2], "PP");
  EXPECT_EQ(c[3], "II");
  EXPECT_EQ(c[4], "MD0044072501000");
  EXPECT_GT(h.scans[1].stamp, h.scans[0].stamp);
}

TEST(UrgDriver, SwitchesAScip11UnitToScip20) {
  Harness h("urg_scip11", true);
  h.driver->Start();
  h.RunFor(600ms);
  EXPECT_EQ(h.Count(UrgDriver::EventKind::kStreaming), 1);
  ASSERT_GE(h.emu->commands().size(), 2u);
  EXPECT_EQ(h.emu->commands()[1], "SCIP2.0");
  EXPECT_GE(h.scans.size(), 2u);
}

TEST(UrgDriver, AnInjectedObstacleShowsInTheScans) {
  Harness h("urg_obstacle");
  h.driver->Start();
  h.RunFor(400ms);
  h.emu->InjectObstacle(450, 10.0);
  h.scans.clear();
  h.RunFor(300ms);
  ASSERT_FALSE(h.scans.empty());
  EXPECT_EQ(h.scans.back().ranges_mm[340], 450);
  const auto pts = nav::ScanToPoints(h.scans.back(), {});
  int close = 0;
  for (const auto& p : pts) close += p.x > 0.4 && p.x < 0.7 && std::abs(p.y) < 0.1;
  EXPECT_GT(close, 10);
}

TEST(UrgDriver, AStallIsReportedWithinThreeTenthsOfASecondAndRecovers) {
  Harness h("urg_stall");
  h.driver->Start();
  h.RunFor(400ms);
  ASSERT_FALSE(h.scans.empty());
  h.emu->InjectStall(true);
  h.RunFor(500ms);
  ASSERT_EQ(h.Count(UrgDriver::EventKind::kStalled), 1);
  std::size_t i = 0;
  while (h.events[i].kind != UrgDriver::EventKind::kStalled) ++i;
  const auto gap = h.event_times[i] - h.scan_times.back();
  EXPECT_LE(gap, 380ms);  // 300 ms deadline plus scheduling on a loaded machine.
  EXPECT_GE(gap, 280ms);
  h.emu->InjectStall(false);
  const std::size_t before = h.scans.size();
  h.RunFor(800ms);
  EXPECT_GT(h.scans.size(), before);  // Reopened and streaming again.
  EXPECT_EQ(h.driver->stats().stalls, 1);
}

TEST(UrgDriver, AHangUpIsReportedAndThePortReopenedWhenItReturns) {
  Harness h("urg_hangup");
  h.driver->Start();
  h.RunFor(400ms);
  ASSERT_FALSE(h.scans.empty());
  h.emu->HangUp();
  h.RunFor(600ms);
  EXPECT_GE(h.Count(UrgDriver::EventKind::kLost) + h.Count(UrgDriver::EventKind::kStalled), 1);
  EXPECT_GE(h.Count(UrgDriver::EventKind::kOpenFailed), 1);  // While it is gone.
  ASSERT_TRUE(h.emu->Reappear());
  const std::size_t before = h.scans.size();
  h.RunFor(1500ms);
  EXPECT_GT(h.scans.size(), before);
  EXPECT_EQ(h.driver->stats().opens, 2);
}

TEST(UrgDriver, GarbageIsCountedNotFatal) {
  Harness h("urg_garbage");
  h.driver->Start();
  h.RunFor(350ms);
  // Every byte of the literal and none past it (the length was 26, read 3 bytes beyond: ASan).
  const char garbage[] = "\x01\x02zz\n99b\nnot a block\n\n";
  h.emu->InjectGarbage(std::string(garbage, sizeof garbage - 1));
  h.emu->InjectGarbage("MD0044072501000\n99b\n0cfS<\n0Re0RX\n\n");  // A block with a bad sum.
  h.RunFor(400ms);
  EXPECT_GE(h.driver->stats().bad_scans + h.driver->stats().unexpected, 1);
  EXPECT_EQ(h.Count(UrgDriver::EventKind::kStalled), 0);
  const std::size_t before = h.scans.size();
  h.RunFor(300ms);
  EXPECT_GT(h.scans.size(), before);
}

TEST(UrgDriver, StopSendsQtAndTheLaserGoesOff) {
  Harness h("urg_stop");
  h.driver->Start();
  h.RunFor(400ms);
  EXPECT_TRUE(h.emu->streaming());
  h.driver->Stop();
  h.RunFor(100ms);
  EXPECT_EQ(h.emu->commands().back(), "QT");
  EXPECT_FALSE(h.emu->streaming());
  EXPECT_FALSE(h.emu->laser_on());
  const std::size_t n = h.scans.size();
  h.RunFor(300ms);
  EXPECT_EQ(h.scans.size(), n);  // No callbacks after Stop.
}

TEST(UrgDriver, AMissingPortIsReportedAndRetriedWithBackoff) {
  asio::io_context io;
  std::vector<UrgDriver::Event> events;
  UrgOptions o;
  o.port = "/dev/idog-no-such-port";
  o.reopen_min = 50ms;
  UrgDriver d(io.get_executor(), o, nullptr,
              [&](const UrgDriver::Event& e) { events.push_back(e); });
  d.Start();
  io.run_for(400ms);
  ASSERT_GE(events.size(), 3u);
  EXPECT_LE(events.size(), 4u);  // 50, 100, 200 ms: backing off.
  EXPECT_EQ(events[0].kind, UrgDriver::EventKind::kOpenFailed);
  EXPECT_NE(events[0].message.find("/dev/idog-no-such-port"), std::string::npos);
}

}  // namespace
}  // namespace idog::devices::hokuyo
