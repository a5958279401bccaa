// The Create driver end to end against the Create emulator on a pseudo-terminal.
#include "devices/create/create_driver.hpp"
#include "devices/create/crash_stop.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include <gtest/gtest.h>

#include "tests/emulators/create_emulator.hpp"

namespace idog::devices::create {
namespace {

namespace asio = boost::asio;
using namespace std::chrono_literals;
using testing::CreateEmulator;

struct Harness {
  asio::io_context io;
  std::unique_ptr<CreateEmulator> emu;
  std::unique_ptr<CreateDriver> driver;
  std::vector<CreateDriver::Event> events;
  std::vector<std::chrono::steady_clock::time_point> event_times;
  long states = 0;

  explicit Harness(const char* name) {
    testing::CreateEmulatorOptions o;
    o.link = (std::filesystem::temp_directory_path() /
              (std::string("idog_") + name + "_" + std::to_string(::getpid())))
                 .string();
    emu = std::make_unique<CreateEmulator>(io.get_executor(), o);
    EXPECT_TRUE(emu->Start());
    CreateOptions d;
    d.port = emu->path();
    d.reopen_min = 100ms;
    driver = std::make_unique<CreateDriver>(
        io.get_executor(), d, [this](const SensorState&) { ++states; },
        [this](const CreateDriver::Event& e) {
          events.push_back(e);
          event_times.push_back(std::chrono::steady_clock::now());
        });
  }
  void RunFor(std::chrono::milliseconds d) { io.run_for(d); }
  int Count(CreateDriver::EventKind k) const {
    int n = 0;
    for (const auto& e : events) n += e.kind == k;
    return n;
  }
  // Keeps driving, as the controller does every 100 ms, for `d`.
  void DriveFor(const nav::DriveCommand& c, std::chrono::milliseconds d) {
    for (auto t = 0ms; t < d; t += 100ms) {
      driver->Drive(c);
      RunFor(100ms);
    }
  }
};

TEST(CreateDriver, StartsInSafeModeAndStreamsTheSensors) {
  Harness h("create_start");
  h.driver->Start();
  h.RunFor(300ms);
  ASSERT_EQ(h.Count(CreateDriver::EventKind::kReady), 1);
  EXPECT_EQ(h.emu->mode(), OiMode::kSafe);
  const auto& rx = h.emu->received();
  ASSERT_GE(rx.size(), 2u);
  EXPECT_EQ(rx[0], 128);  // Start first.
  EXPECT_EQ(rx[1], 131);  // Then Safe.
  EXPECT_EQ(h.driver->state().oi_mode, OiMode::kSafe);
  EXPECT_EQ(h.driver->state().voltage_mv, 15850);
  EXPECT_EQ(*h.driver->state().BatteryPercent(), 98);
  EXPECT_GT(h.driver->stats().frames, 8);  // A frame every 15 ms.
  EXPECT_EQ(h.driver->stats().bad_checksums, 0);
  EXPECT_EQ(h.Count(CreateDriver::EventKind::kBattery), 1);
}

TEST(CreateDriver, DrivesAndTheWatchdogStopsWhenCommandsStop) {
  Harness h("create_watchdog");
  h.driver->Start();
  h.RunFor(200ms);
  h.DriveFor(nav::DriveFromCurvature(0.2, 0.0), 500ms);
  EXPECT_EQ(h.emu->velocity_mm_s(), 200);
  EXPECT_EQ(h.emu->radius_mm(), -32768);
  const auto last_command = std::chrono::steady_clock::now();
  h.RunFor(500ms);  // No more commands: the controller has gone quiet.
  EXPECT_FALSE(h.emu->moving());
  ASSERT_EQ(h.Count(CreateDriver::EventKind::kWatchdogStop), 1);
  const auto gap = h.event_times.back() - last_command;
  EXPECT_LE(gap, 380ms);
  EXPECT_GE(gap, 190ms);  // The last command was sent ~100 ms before last_command.
  h.DriveFor(nav::DriveFromCurvature(0.3, 0.1), 200ms);  // Wheel speeds for a wide arc.
  EXPECT_TRUE(h.emu->direct());
  EXPECT_GT(h.emu->right_mm_s(), h.emu->left_mm_s());
}

TEST(CreateDriver, ReportsBumpsCliffsWheelDropsAndReentersSafeAfterAReflex) {
  Harness h("create_hazards");
  h.driver->Start();
  h.RunFor(200ms);
  h.emu->SetBump(true, false);
  h.RunFor(100ms);
  EXPECT_EQ(h.Count(CreateDriver::EventKind::kBump), 1);
  EXPECT_TRUE(h.driver->state().bump_left);
  h.emu->SetBump(false, false);
  h.RunFor(100ms);
  EXPECT_EQ(h.Count(CreateDriver::EventKind::kBumpCleared), 1);

  h.DriveFor(nav::DriveFromCurvature(0.2, 0.0), 200ms);
  h.emu->SetCliff(true);  // Driving forward in Safe mode: the robot stops itself, Passive.
  h.RunFor(100ms);
  EXPECT_EQ(h.Count(CreateDriver::EventKind::kCliff), 1);
  EXPECT_EQ(h.Count(CreateDriver::EventKind::kModeChanged), 1);
  EXPECT_EQ(h.emu->mode(), OiMode::kPassive);
  EXPECT_FALSE(h.emu->moving());
  h.emu->SetCliff(false);
  h.RunFor(100ms);
  EXPECT_EQ(h.Count(CreateDriver::EventKind::kCliffCleared), 1);
  // The watchdog's stop, 0.3 s after the last drive, reaches the robot in Passive and is
  // ignored there (harmlessly); let it pass before counting, or a slow machine counts it.
  h.RunFor(300ms);
  // The next drive re-enters Safe first, so it is not ignored.
  const long ignored = h.emu->drives_ignored();
  h.DriveFor(nav::DriveFromCurvature(0.1, 0.0), 200ms);
  EXPECT_EQ(h.emu->drives_ignored(), ignored);
  EXPECT_EQ(h.emu->mode(), OiMode::kSafe);
  EXPECT_EQ(h.emu->velocity_mm_s(), 100);

  h.emu->SetWheelDrop(true);
  h.RunFor(100ms);
  EXPECT_EQ(h.Count(CreateDriver::EventKind::kWheelDrop), 1);
}

TEST(CreateDriver, DriveCommandsInPassiveModeAreIgnoredByTheRobot) {
  // The emulator follows the robot: without Safe, Drive does nothing.
  asio::io_context io;
  CreateEmulator emu(io.get_executor(), {});
  ASSERT_TRUE(emu.Start());
  // Talk to it directly: Start (Passive) and Drive, no Safe.
  const int fd = ::open(emu.path().c_str(), O_RDWR | O_NOCTTY);
  ASSERT_GE(fd, 0);
  asio::posix::stream_descriptor s(io, fd);
  const Bytes bytes = {128, 137, 0, 200, 128, 0};
  asio::write(s, asio::buffer(bytes));
  io.run_for(100ms);
  EXPECT_EQ(emu.mode(), OiMode::kPassive);
  EXPECT_EQ(emu.drives_ignored(), 1);
  EXPECT_FALSE(emu.moving());
}

TEST(CreateDriver, LowBatteryIsReported) {
  Harness h("create_battery");
  h.driver->Start();
  h.RunFor(200ms);
  h.emu->SetBattery(300, 2700);
  h.RunFor(100ms);
  ASSERT_EQ(h.Count(CreateDriver::EventKind::kBattery), 2);
  EXPECT_EQ(h.events.back().message, "11");
}

TEST(CreateDriver, ASilentStreamIsStaleAndAHangUpReconnects) {
  Harness h("create_hangup");
  h.driver->Start();
  h.RunFor(200ms);
  h.emu->SilenceStream(true);
  h.RunFor(450ms);
  EXPECT_EQ(h.Count(CreateDriver::EventKind::kStale), 1);
  h.emu->SilenceStream(false);
  h.RunFor(400ms);
  EXPECT_EQ(h.driver->stats().opens, 2);  // Reopened and restarted.

  h.emu->HangUp();
  h.RunFor(400ms);
  EXPECT_GE(h.Count(CreateDriver::EventKind::kLost) + h.Count(CreateDriver::EventKind::kStale), 2);
  ASSERT_TRUE(h.emu->Reappear());
  h.RunFor(1200ms);
  EXPECT_EQ(h.driver->stats().opens, 3);
  EXPECT_EQ(h.emu->mode(), OiMode::kSafe);  // Start and Safe were sent again.
}

TEST(CreateDriver, GarbageAndBadChecksumsAreCountedNotFatal) {
  Harness h("create_garbage");
  h.driver->Start();
  h.RunFor(200ms);
  // A frame of the streamed length (12 packets: 30 bytes) with nonsense in it and a wrong
  // checksum.
  std::vector<std::uint8_t> bad = {19, 30, 7, 0, 9};
  for (std::uint8_t i = 1; bad.size() < 2 + 30 + 1; ++i) bad.push_back(i);
  h.emu->InjectGarbage(bad);
  h.emu->InjectGarbage({0xFF, 0x13, 0x00, 0x42});
  h.RunFor(200ms);
  EXPECT_GE(h.driver->stats().bad_checksums + h.driver->stats().bad_frames, 1);
  EXPECT_GT(h.driver->stats().skipped_bytes, 0);
  EXPECT_EQ(h.Count(CreateDriver::EventKind::kStale), 0);
  EXPECT_TRUE(h.driver->ready());
}

// A crash of the program driving the Create (here a child process) still stops the wheels:
// without the crash stop the Create would go on at its last command.
void CrashWhileDriving(int how) {
  Harness h("create_crash");
  const pid_t child = fork();
  if (child == 0) {
    InstallCrashStop();
    asio::io_context io;
    CreateOptions d;
    d.port = h.emu->path();
    CreateDriver driver(io.get_executor(), d, nullptr, nullptr);
    driver.Start();
    io.run_for(300ms);
    driver.Drive(nav::DriveFromCurvature(0.3, 0.0));
    io.run_for(50ms);
    if (how == 0) raise(SIGSEGV);
    // An exception escaping a thread: std::terminate, then SIGABRT.
    std::thread([] { throw std::runtime_error("uncaught"); }).join();
  }
  bool moved = false;
  int status = 0;
  while (waitpid(child, &status, WNOHANG) == 0) {
    h.RunFor(5ms);
    moved = moved || h.emu->moving();
  }
  h.RunFor(50ms);
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_TRUE(moved);
  EXPECT_FALSE(h.emu->moving());
}

TEST(CreateDriver, ASegfaultStillStopsTheWheels) { CrashWhileDriving(0); }
TEST(CreateDriver, AnUncaughtExceptionStillStopsTheWheels) { CrashWhileDriving(1); }

TEST(CreateDriver, StopAndDestructionStopTheWheels) {
  {
    Harness h("create_stop");
    h.driver->Start();
    h.RunFor(200ms);
    h.DriveFor(nav::DriveFromCurvature(0.25, 0.0), 200ms);
    ASSERT_TRUE(h.emu->moving());
    h.driver->Stop();
    h.RunFor(100ms);
    EXPECT_FALSE(h.emu->moving());
    EXPECT_FALSE(h.emu->streaming());
  }
  Harness h("create_dtor");
  h.driver->Start();
  h.RunFor(200ms);
  h.DriveFor(nav::DriveFromCurvature(0.25, 0.0), 200ms);
  ASSERT_TRUE(h.emu->moving());
  h.driver.reset();  // Any shutdown path.
  h.RunFor(100ms);
  EXPECT_FALSE(h.emu->moving());
}

}  // namespace
}  // namespace idog::devices::create
