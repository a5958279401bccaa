// The bus and the modules on it, in one process: delivery, the robot module's own safety layer,
// the controller's deadlines and the arrow-key override (paper 3.5).
#include <utility>

#include <chrono>
#include <cmath>
#include <thread>

#include <opencv2/core/types.hpp>

#include <gtest/gtest.h>

#include "app/bus/bus.hpp"
#include "app/clock.hpp"
#include "app/modules/controller_module.hpp"
#include "app/modules/devices.hpp"
#include "app/modules/laser_module.hpp"
#include "app/modules/robot_module.hpp"
#include "tests/emulators/create_emulator.hpp"

namespace idog::app {
namespace {

namespace asio = boost::asio;
using namespace std::chrono_literals;

void RunFor(asio::io_context& io, std::chrono::milliseconds d) {
  io.restart();
  io.run_for(d);
}

// Moves the virtual clock by `ms`, a millisecond at a time, running whatever comes due.
void RunVirtual(asio::io_context& io, VirtualTime& clock, std::chrono::milliseconds ms) {
  for (auto i = 0ms; i < ms; ++i) {
    io.poll();
    clock.Advance(1ms);
  }
  io.poll();
}

TEST(Bus, DeliversInOrderOnTheLoopThreadFromAnyThread) {
  asio::io_context io;
  Bus bus(io.get_executor());
  std::vector<int> got;
  std::vector<std::thread::id> threads;
  bus.Subscribe<msg::Event>([&](const msg::Event& e) {
    got.push_back(std::stoi(e.text));
    threads.push_back(std::this_thread::get_id());
  });
  std::thread other([&] {
    for (int i = 0; i < 100; ++i) bus.Publish(msg::Event{0, "t", std::to_string(i)});
  });
  other.join();
  EXPECT_TRUE(got.empty());  // Nothing is delivered inside Publish.
  io.run();
  ASSERT_EQ(got.size(), 100u);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(got[static_cast<std::size_t>(i)], i);
  for (const auto& t : threads) EXPECT_EQ(t, std::this_thread::get_id());
}

TEST(Bus, ATransportSeesOnlyLocalMessagesSoNothingEchoes) {
  asio::io_context io;
  Bus bus(io.get_executor());
  int everyone = 0, outgoing = 0, other_type = 0;
  bus.Subscribe<msg::Drive>([&](const msg::Drive&) { ++everyone; });
  bus.SubscribeLocal<msg::Drive>([&](const msg::Drive&) { ++outgoing; });
  bus.Subscribe<msg::Haptic>([&](const msg::Haptic&) { ++other_type; });
  bus.Publish(msg::Drive{});
  bus.Inject(msg::Drive{});
  bus.Inject(msg::Drive{});
  io.run();
  EXPECT_EQ(everyone, 3);
  EXPECT_EQ(outgoing, 1);
  EXPECT_EQ(other_type, 0);
}

// Messages are stamped by the wall clock in real time (processes compare stamps over LCM), by
// the virtual clock in virtual time, so that a simulated run stamps the same way every time.
TEST(MessageStamps, FollowTheVirtualClockInVirtualTime) {
  const auto wall = [] {
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  EXPECT_LE(std::abs(msg::NowMicros() - wall()), 1'000'000);
  {
    VirtualTime clock;
    const std::int64_t a = msg::NowMicros();
    std::this_thread::sleep_for(5ms);
    EXPECT_EQ(msg::NowMicros(), a);  // The wall clock moved; the virtual one did not.
    clock.Advance(1500us);
    EXPECT_EQ(msg::NowMicros() - a, 1500);
  }
  EXPECT_LE(std::abs(msg::NowMicros() - wall()), 1'000'000);
}

// The simulator moves virtual time straight to the next timer due (issue 13): NextTimerWait runs
// what is due and says how long the io_context would wait for its earliest timer.
TEST(AppClockWaits, TheNextWaitIsTheEarliestTimersAndCountsTimersArmedByHandlers) {
  VirtualTime clock;
  asio::io_context io;
  EXPECT_FALSE(NextTimerWait(io));  // No timer: no wait.
  Timer late(io), soon(io), chained(io);
  int fired = 0;
  late.expires_after(70ms);
  late.async_wait([&](const boost::system::error_code& e) { fired += e ? 0 : 10; });
  soon.expires_after(30ms);
  soon.async_wait([&](const boost::system::error_code& e) {
    fired += e ? 0 : 1;
    // A handler that arms a timer sooner than any left: that one is the next wait.
    chained.expires_after(5ms);
    chained.async_wait([&](const boost::system::error_code& e2) { fired += e2 ? 0 : 100; });
  });
  EXPECT_EQ(NextTimerWait(io), std::optional<AppClock::duration>(30ms));
  EXPECT_EQ(fired, 0);
  clock.Advance(30ms);
  // What was due ran, and armed the chained timer.
  EXPECT_EQ(NextTimerWait(io), std::optional<AppClock::duration>(5ms));
  EXPECT_EQ(fired, 1);
  clock.Advance(5ms);
  EXPECT_EQ(NextTimerWait(io), std::optional<AppClock::duration>(35ms));  // From now.
  EXPECT_EQ(fired, 101);
  clock.Advance(35ms);
  EXPECT_FALSE(NextTimerWait(io));  // The last one ran: no timer, no wait.
  EXPECT_EQ(fired, 111);
}

// A robot module on the Create emulator, with the messages it publishes collected.
class RobotOnEmulator : public ::testing::Test {
 protected:
  void SetUp() override {
    link_ = "/tmp/idog_modules_create_" + std::to_string(::getpid());
    create_ = std::make_unique<testing::CreateEmulator>(io_.get_executor(),
                                                        testing::CreateEmulatorOptions{link_});
    ASSERT_TRUE(create_->Start());
    config_.robot.port = link_;
    bus_.Subscribe<msg::Event>([this](const msg::Event& e) { events_ += e.text + "\n"; });
    bus_.Subscribe<msg::Base>([this](const msg::Base& b) { last_ = b; });
    robot_ = std::make_unique<RobotModule>(context_);
    ASSERT_TRUE(robot_->Start().ok());
    RunFor(io_, 300ms);
    ASSERT_TRUE(last_.ready) << events_;
    ASSERT_FALSE(last_.simulated);
  }
  void Drive(int mm_s) {
    bus_.Publish(msg::Drive{msg::NowMicros(), nav::DriveFromCurvature(mm_s / 1000.0, 0), false});
  }

  asio::io_context io_;
  Bus bus_{io_.get_executor()};
  Config config_;
  ModuleContext context_{io_, bus_, config_};
  std::string link_;
  std::unique_ptr<testing::CreateEmulator> create_;
  std::unique_ptr<RobotModule> robot_;
  msg::Base last_;
  std::string events_;
};

TEST_F(RobotOnEmulator, DrivesAndStopsWhenTheCommandsStop) {
  for (int i = 0; i < 5; ++i) {
    Drive(200);
    RunFor(io_, 50ms);
  }
  EXPECT_TRUE(create_->moving());
  EXPECT_EQ(create_->velocity_mm_s(), 200);
  RunFor(io_, 450ms);  // No command for longer than the watchdog (0.3 s).
  EXPECT_FALSE(create_->moving()) << events_;
  EXPECT_NE(events_.find("no drive command for"), std::string::npos) << events_;
  Drive(100);
  RunFor(io_, 50ms);
  EXPECT_TRUE(create_->moving());
  EXPECT_NE(events_.find("drive commands are arriving again"), std::string::npos) << events_;
}

TEST_F(RobotOnEmulator, ABumpStopsAtOnceAndMovingIsRefusedWhileItLasts) {
  Drive(200);
  RunFor(io_, 50ms);
  ASSERT_TRUE(create_->moving());
  create_->SetBump(true, false);
  RunFor(io_, 40ms);  // Two or three sensor frames; no drive command in between.
  EXPECT_FALSE(create_->moving()) << events_;
  EXPECT_TRUE(last_.bump);
  for (int i = 0; i < 4; ++i) {
    Drive(200);  // A command the controller sent before it knew.
    RunFor(io_, 50ms);
    EXPECT_FALSE(create_->moving());
  }
  EXPECT_NE(events_.find("bumper: stopped at once"), std::string::npos) << events_;
  EXPECT_NE(events_.find("refusing to move"), std::string::npos) << events_;
  create_->SetBump(false, false);
  RunFor(io_, 40ms);
  Drive(200);
  RunFor(io_, 50ms);
  EXPECT_TRUE(create_->moving());
}

// Issue 11, item 3: the devices behind the modules. The config alone chooses a real or a
// simulated one; the modules are the same either way (here simulated, in virtual time; the
// RobotOnEmulator tests and tests/app/run_test.cpp drive the real ones on emulators).
class SimulatedDevices : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto load = devices::sim::ParseScenario(
        "name = \"a corridor\"\nduration_s = 10\n[world]\nkind = \"corridor\"\nwidth_m = 2.4\n"
        "length_m = 20\n[start]\nx_m = 1.0\ny_m = 0.2\nheading_deg = 0\n[goal]\nx_m = 15\n",
        "inline.toml");
    ASSERT_TRUE(load.scenario) << load.errors[0];
    scenario_ = *load.scenario;
    context_.scenario = &scenario_;
    bus_.Subscribe<msg::Base>([this](const msg::Base& b) {
      ++bases_;
      last_ = b;
    });
    bus_.Subscribe<msg::Scan>([this](const msg::Scan&) { ++scans_; });
    bus_.Subscribe<msg::Obstacles>([this](const msg::Obstacles& o) { obstacles_ = o; });
  }
  void Run(std::chrono::milliseconds ms) { RunVirtual(io_, clock_, ms); }

  VirtualTime clock_;
  asio::io_context io_;
  Bus bus_{io_.get_executor()};
  Config config_;  // The defaults: every device simulated.
  ModuleContext context_{io_, bus_, config_};
  devices::sim::Scenario scenario_;
  int bases_ = 0, scans_ = 0;
  msg::Base last_;
  msg::Obstacles obstacles_;
};

TEST_F(SimulatedDevices, TheLaserAndTheBaseRunOnTheAppsClock) {
  RobotModule robot(context_);
  LaserModule laser(context_);
  ASSERT_TRUE(robot.Start().ok());
  ASSERT_TRUE(laser.Start().ok());
  Run(1000ms);
  // The simulated URG-04LX at 10 Hz, the base's physics at 100 Hz, both on virtual time.
  EXPECT_EQ(scans_, 10);
  EXPECT_EQ(bases_, 100);
  EXPECT_TRUE(last_.simulated);
  EXPECT_TRUE(last_.ready);
  EXPECT_EQ(last_.battery_percent, 100);
  EXPECT_DOUBLE_EQ(last_.x_m, 1.0);
  // The corridor's walls, 1.4 m to the left and 1.0 m to the right, are in the scan.
  bool left = false, right = false;
  for (const auto& p : obstacles_.points) {
    left = left || std::abs(p.y - 1.0) < 0.05;
    right = right || std::abs(p.y + 1.4) < 0.05;
  }
  EXPECT_TRUE(left && right) << obstacles_.points.size() << " points";
  // Driven through the interface: the simulated base moves, and stops when told.
  for (int i = 0; i < 10; ++i) {
    bus_.Publish(msg::Drive{msg::NowMicros(), nav::DriveFromCurvature(0.2, 0), false});
    Run(100ms);
  }
  EXPECT_GT(last_.x_m, 1.1);
  robot.Stop();
  const double x = last_.x_m;
  Run(200ms);
  EXPECT_NEAR(last_.x_m, x, 0.02);
}

TEST_F(SimulatedDevices, TheBasesOdometryErrsAsTheScenarioSaysWhileTheSensorsSeeTheTruth) {
  scenario_.odometry_errors = {.scale = 1.05, .turn_scale = 1.0, .slip_m = 0, .turn_slip_deg = 0};
  RobotModule robot(context_);
  LaserModule laser(context_);
  ASSERT_TRUE(robot.Start().ok());
  ASSERT_TRUE(laser.Start().ok());
  for (int i = 0; i < 30; ++i) {
    bus_.Publish(msg::Drive{msg::NowMicros(), nav::DriveFromCurvature(0.3, 0), false});
    Run(100ms);
  }
  robot.Stop();
  Run(300ms);
  ASSERT_TRUE(last_.world_known);
  const double truly = last_.world_x_m - 1.0, said = last_.x_m - 1.0;
  ASSERT_GT(truly, 0.5);
  // A scale 5 % long: the odometry says 5 % more than the base truly went.
  EXPECT_NEAR(said / truly, 1.05, 0.002);
  // The simulated camera and laser look from where the base truly is, not from where its
  // odometry would put it.
  const devices::sim::RobotPose seen_from = WorldPoseOf(scenario_, last_);
  EXPECT_EQ(seen_from.x_m, last_.world_x_m);
  EXPECT_GT(devices::sim::WorldPose(scenario_, {last_.x_m, last_.y_m, last_.yaw_rad}).x_m -
                seen_from.x_m,
            0.02);
}

TEST_F(SimulatedDevices, ASimulatedDeviceWithoutAScenarioSaysSo) {
  context_.scenario = nullptr;
  EXPECT_EQ(RobotModule(context_).Start().message(), "the simulated base needs a scenario");
  EXPECT_EQ(LaserModule(context_).Start().message(), "the simulated laser needs a scenario");
  EXPECT_EQ(MakeFrameSource(context_)->Start([](const cv::Mat&, AppClock::time_point) {}).message(),
            "the simulated camera needs a scenario");
}

TEST_F(SimulatedDevices, TheConfigAloneChoosesTheRealDevice) {
  // A port that is not "sim" is a real URG-04LX and a real Create: their drivers try it (and
  // say why they cannot open it), nothing simulated is made.
  config_.lidar.port = "/nonexistent/ttyACM9";
  config_.robot.port = "/nonexistent/ttyUSB9";
  std::string log;
  bus_.Subscribe<msg::Event>([&](const msg::Event& e) { log += e.text + "\n"; });
  RobotModule robot(context_);
  LaserModule laser(context_);
  ASSERT_TRUE(robot.Start().ok());
  ASSERT_TRUE(laser.Start().ok());
  Run(50ms);
  EXPECT_EQ(scans_, 0);
  EXPECT_FALSE(last_.simulated);
  EXPECT_FALSE(last_.ready);
  EXPECT_NE(log.find("laser scanner:"), std::string::npos) << log;
  EXPECT_NE(log.find("robot base:"), std::string::npos) << log;
  EXPECT_NE(log.find("/nonexistent/ttyACM9"), std::string::npos) << log;
  robot.Stop();
  laser.Stop();
}

// The controller alone, fed by hand, in virtual time (issue 11, item 5): the clock moves only
// when the test moves it, so every window below is exact and no load on the machine can move it.
class ControllerAlone : public ::testing::Test {
 protected:
  void SetUp() override {
    bus_.Subscribe<msg::Drive>([this](const msg::Drive& d) { drives_.push_back(d); });
    bus_.Subscribe<msg::Event>([this](const msg::Event& e) { events_ += e.text + "\n"; });
    bus_.Subscribe<msg::Status>([this](const msg::Status& s) { status_ = s; });
    controller_ = std::make_unique<ControllerModule>(context_);
    ASSERT_TRUE(controller_->Start().ok());
  }
  void Run(std::chrono::milliseconds ms) { RunVirtual(io_, clock_, ms); }
  double Now() const { return context_.Now(); }
  // Sensors for `ms`, every 30 ms: the base ready, a VP straight ahead, and `points` from the
  // laser.
  void Feed(std::chrono::milliseconds ms, std::vector<cv::Point2d> points = {},
            std::function<void()> each = {}) {
    for (auto t = 0ms; t < ms; t += 30ms) {
      msg::Base b;
      b.t_us = msg::NowMicros();
      b.ready = true;
      b.battery_percent = 90;
      bus_.Publish(b);
      msg::Vision v;
      v.t_us = msg::NowMicros() - camera_delay_us_;
      v.found = true;
      v.deviation = 128;
      bus_.Publish(v);
      bus_.Publish(msg::Obstacles{msg::NowMicros(), 0, points});
      last_scan_s_ = Now();
      if (each) each();
      Run(30ms);
    }
  }
  void Manual(msg::User::Direction d) {
    bus_.Publish(msg::User{msg::NowMicros(), msg::User::Kind::kManual, access::UserAction::kStop, d,
                           "keyboard"});
  }
  void Action(access::UserAction a) {
    bus_.Publish(msg::User{msg::NowMicros(), msg::User::Kind::kAction, a, {}, "keyboard"});
  }

  VirtualTime clock_;  // Before the io_context, its timers and the context's start.
  asio::io_context io_;
  Bus bus_{io_.get_executor()};
  Config config_;
  ModuleContext context_{io_, bus_, config_};
  std::unique_ptr<ControllerModule> controller_;
  std::vector<msg::Drive> drives_;
  msg::Status status_;
  std::string events_;
  double last_scan_s_ = 0;
  std::int64_t camera_delay_us_ = 0;  // How old each vision result's frame is when it arrives.
};

TEST_F(ControllerAlone, ArrowKeysDriveSlowlyWhenStoppedAndOnlyWhileHeld) {
  Feed(300ms);
  ASSERT_EQ(status_.state, nav::GuideState::kIdle);
  drives_.clear();
  Feed(300ms, {}, [&] { Manual(msg::User::Direction::kForward); });
  ASSERT_FALSE(drives_.empty());
  EXPECT_TRUE(drives_.back().manual);
  EXPECT_EQ(drives_.back().command.velocity_mm_s, 150);
  EXPECT_TRUE(drives_.back().command.IsStraight());
  Feed(200ms, {}, [&] { Manual(msg::User::Direction::kLeft); });
  EXPECT_TRUE(drives_.back().command.IsSpin());
  EXPECT_EQ(drives_.back().command.radius_mm, nav::kRadiusSpinLeft);
  // Released: stopped within the hold time and a control period.
  Feed(600ms);
  EXPECT_TRUE(drives_.back().command.IsStop());
  EXPECT_FALSE(drives_.back().manual);
}

TEST_F(ControllerAlone, ArrowKeysNeverDriveIntoAnObstacleOrWhileGuiding) {
  const std::vector<cv::Point2d> wall = {{0.30, -0.05}, {0.30, 0.0}, {0.30, 0.05}};
  Feed(300ms);
  drives_.clear();
  Feed(300ms, wall, [&] { Manual(msg::User::Direction::kForward); });
  ASSERT_FALSE(drives_.empty());
  for (const auto& d : drives_) EXPECT_TRUE(d.command.IsStop());
  // Turning away is allowed.
  Feed(200ms, wall, [&] { Manual(msg::User::Direction::kRight); });
  EXPECT_TRUE(drives_.back().command.IsSpin());
  Feed(600ms);
  // While guiding the arrows are refused, with a word why.
  Action(access::UserAction::kStart);
  Feed(500ms);
  ASSERT_EQ(status_.state, nav::GuideState::kGuiding);
  drives_.clear();
  Feed(200ms, {}, [&] { Manual(msg::User::Direction::kBack); });
  for (const auto& d : drives_) EXPECT_FALSE(d.manual);
  EXPECT_NE(events_.find("stop guiding first"), std::string::npos) << events_;
}

TEST_F(ControllerAlone, TuningFromTheViewMovesTheBrakeAndBadValuesChangeNothing) {
  // Five returns 0.9 m ahead: outside the shipped envelope at the arrows' 0.15 m/s (0.59 m).
  const std::vector<cv::Point2d> ahead = {
      {0.9, -0.06}, {0.9, -0.03}, {0.9, 0.0}, {0.9, 0.03}, {0.9, 0.06}};
  Feed(300ms);
  drives_.clear();
  Feed(300ms, ahead, [&] { Manual(msg::User::Direction::kForward); });
  ASSERT_FALSE(drives_.empty());
  EXPECT_EQ(drives_.back().command.velocity_mm_s, 150);
  Feed(600ms);
  // Out of range, not a setting, not finite: refused, nothing changes.
  for (const auto& [name, value] :
       std::vector<std::pair<std::string, double>>{{"safety.front_clearance_m", 5.0},
                                                   {"lidar.port", 1.0},
                                                   {"safety.front_clearance_m", std::nan("")}})
    bus_.Publish(msg::Tune{msg::NowMicros(), name, value, "web page"});
  drives_.clear();
  Feed(300ms, ahead, [&] { Manual(msg::User::Direction::kForward); });
  ASSERT_FALSE(drives_.empty());
  EXPECT_EQ(drives_.back().command.velocity_mm_s, 150);
  EXPECT_NE(events_.find("tuning refused: safety.front_clearance_m must be from 0.1 to 3"),
            std::string::npos)
      << events_;
  EXPECT_NE(events_.find("no live setting called \"lidar.port\""), std::string::npos) << events_;
  Feed(600ms);
  // A longer envelope: the same returns are inside it now, and the arrows cannot drive on.
  bus_.Publish(msg::Tune{msg::NowMicros(), "safety.front_clearance_m", 1.0, "web page"});
  drives_.clear();
  Feed(300ms, ahead, [&] { Manual(msg::User::Direction::kForward); });
  ASSERT_FALSE(drives_.empty());
  for (const auto& d : drives_) EXPECT_TRUE(d.command.IsStop());
  EXPECT_NE(events_.find("tuned safety.front_clearance_m (from the web page); in the config "
                         "file: [safety] front_clearance_m = 1"),
            std::string::npos)
      << events_;
}

TEST_F(ControllerAlone, ArrowKeysNeverDriveForwardBlind) {
  Feed(300ms);
  drives_.clear();
  // The laser is silent (its last scan is older than its deadline): forward is refused,
  // turning in place still works.
  for (int i = 0; i < 20; ++i) {
    msg::Base b;
    b.t_us = msg::NowMicros();
    b.ready = true;
    bus_.Publish(b);
    Manual(msg::User::Direction::kForward);
    Run(30ms);
  }
  ASSERT_FALSE(drives_.empty());
  EXPECT_TRUE(drives_.back().command.IsStop());
  Manual(msg::User::Direction::kLeft);
  Run(30ms);
  EXPECT_TRUE(drives_.back().command.IsSpin());
}

TEST_F(ControllerAlone, ASilentLaserStopsTheBaseAtItsDeadline) {
  Action(access::UserAction::kStart);
  Feed(600ms);
  ASSERT_EQ(status_.state, nav::GuideState::kGuiding);
  ASSERT_FALSE(drives_.back().command.IsStop());
  // The laser goes silent; camera and base go on.
  double stopped_s = -1;
  for (int i = 0; i < 60; ++i) {
    msg::Base b;
    b.t_us = msg::NowMicros();
    b.ready = true;
    bus_.Publish(b);
    msg::Vision v;
    v.t_us = msg::NowMicros();
    v.found = true;
    v.deviation = 128;
    bus_.Publish(v);
    for (int ms = 0; ms < 10; ++ms) {
      Run(1ms);
      if (stopped_s < 0 && drives_.back().command.IsStop()) stopped_s = Now();
    }
  }
  // At the laser's deadline after its last scan (0.3 s), to the millisecond: not before, and
  // not a control period later.
  const double after_ms = (stopped_s - last_scan_s_) * 1000;
  EXPECT_GE(after_ms, config_.safety.lidar_stale_s * 1000) << after_ms;
  EXPECT_LE(after_ms, config_.safety.lidar_stale_s * 1000 + 2) << after_ms;
  EXPECT_EQ(status_.state, nav::GuideState::kFault);
  EXPECT_NE(events_.find("no data from the laser: stopped the base"), std::string::npos) << events_;
}

// Staleness is judged by the sensor's stamp, not by arrival: vision results that arrive every
// 30 ms, on time, for frames taken 0.6 s before (a queue, a slow link), are a stale camera. The
// base stops at once and stays stopped while they come so; fresh frames let it go again only
// when the user starts it.
TEST_F(ControllerAlone, FramesThatArriveOnTimeButWereTakenLongAgoAreStale) {
  Action(access::UserAction::kStart);
  Feed(600ms);
  ASSERT_EQ(status_.state, nav::GuideState::kGuiding);
  ASSERT_FALSE(drives_.back().command.IsStop());
  camera_delay_us_ = 600000;  // Past the camera's 0.5 s.
  const std::size_t before = drives_.size();
  Feed(900ms);
  ASSERT_GT(drives_.size(), before);
  // Stopped within the first period of old frames, and nothing but stops after.
  bool moved_after_stop = false, stopped = false;
  for (std::size_t i = before; i < drives_.size(); ++i) {
    if (drives_[i].command.IsStop()) stopped = true;
    else if (stopped && drives_[i].command.velocity_mm_s > 0 && !drives_[i].command.IsSpin())
      moved_after_stop = true;
  }
  EXPECT_TRUE(stopped);
  EXPECT_FALSE(moved_after_stop);
  EXPECT_TRUE(drives_.back().command.IsStop());
  EXPECT_EQ(status_.state, nav::GuideState::kFault);
  EXPECT_NE(events_.find("no data from the camera: stopped the base"), std::string::npos)
      << events_;
  // A frame a little old (0.2 s) is within the deadline: not stale.
  camera_delay_us_ = 200000;
  Feed(600ms);
  EXPECT_NE(status_.state, nav::GuideState::kFault);
}

TEST_F(ControllerAlone, AHandleModuleThatGoesSilentStopsGuiding) {
  auto alive = [&] { bus_.Publish(msg::Handle{msg::NowMicros(), true, "keyboard"}); };
  Action(access::UserAction::kStart);
  Feed(600ms, {}, alive);
  ASSERT_EQ(status_.state, nav::GuideState::kGuiding);
  Feed(500ms, {}, alive);
  EXPECT_EQ(status_.state, nav::GuideState::kGuiding);
  // The handle's process dies; everything else goes on.
  Feed(1300ms);
  EXPECT_EQ(status_.state, nav::GuideState::kPaused);
  EXPECT_TRUE(drives_.back().command.IsStop());
  EXPECT_NE(events_.find("the handle module went silent: stopping"), std::string::npos) << events_;
  EXPECT_NE(events_.find("said: The handle is not answering."), std::string::npos) << events_;
  Feed(300ms, {}, alive);
  EXPECT_NE(events_.find("the handle module is back"), std::string::npos) << events_;
  EXPECT_NE(events_.find("said: The handle is back."), std::string::npos) << events_;
  EXPECT_EQ(status_.state, nav::GuideState::kPaused);  // Waits for the user to start again.
}

// "Status" says what it is doing and why, the speed and the battery; "check" says which devices
// work and which do not, those that do not first.
TEST_F(ControllerAlone, StatusSaysTheStateAndCheckSaysEachDevice) {
  std::vector<std::string> said;
  bus_.Subscribe<msg::Speech>([&](const msg::Speech& s) {
    if (s.kind == msg::Speech::Kind::kSay) said.push_back(s.announcement.text);
  });
  Feed(300ms);
  Action(access::UserAction::kStatus);
  Feed(100ms);
  ASSERT_FALSE(said.empty());
  EXPECT_EQ(said.back(),
            "iDog is ready. Click the big button to start. Speed 0.35 metres a second. Battery 90 "
            "percent.");
  Action(access::UserAction::kStart);
  Feed(2000ms);  // Past the chatty messages' spacing.
  Action(access::UserAction::kStatus);
  Feed(100ms);
  EXPECT_EQ(said.back(), "Guiding. Speed 0.35 metres a second. Battery 90 percent.");
  Action(access::UserAction::kCheck);
  Feed(100ms);
  EXPECT_EQ(said.back(), "The camera works. The laser works. The robot base works.");
  // The laser goes silent: stopped, and the check says so first.
  for (int i = 0; i < 10; ++i) {
    msg::Base b;
    b.t_us = msg::NowMicros();
    b.ready = true;
    bus_.Publish(b);
    msg::Vision v;
    v.t_us = msg::NowMicros();
    v.found = true;
    v.deviation = 128;
    bus_.Publish(v);
    Run(100ms);
  }
  Action(access::UserAction::kCheck);
  Run(100ms);
  EXPECT_EQ(said.back(),
            "The laser is not answering. Check its cable. The camera works. The robot base works.");
}

// A base whose port will not open: the robot module reports "not ready" at every failed try.
// Those reports are not the base coming back: it is said once to be missing (after its time to
// open), again calmly while it lasts, never "fixed" or "back"; the guide never leaves idle for
// a fault and back. When the base answers at last, "back" is said, once.
TEST_F(ControllerAlone, ABaseThatNeverOpensIsSaidMissingAndNeverFixed) {
  const auto not_ready = [&] {
    msg::Base b;
    b.t_us = msg::NowMicros();
    b.ready = false;
    bus_.Publish(b);
  };
  std::vector<nav::GuideState> states;
  for (int i = 0; i < 700; ++i) {  // 70 s: failed opens every 0.2 to 5 s, as the driver's backoff.
    const bool attempt = i < 20 ? i % 2 == 0 : i % 50 == 0;
    if (attempt) not_ready();
    msg::Vision v;
    v.t_us = msg::NowMicros();
    v.found = true;
    v.deviation = 128;
    bus_.Publish(v);
    bus_.Publish(msg::Obstacles{msg::NowMicros(), 0, {}});
    Run(100ms);
    if (states.empty() || states.back() != status_.state) states.push_back(status_.state);
  }
  EXPECT_EQ(states, std::vector<nav::GuideState>{nav::GuideState::kIdle}) << events_;
  EXPECT_EQ(events_.find("fixed"), std::string::npos) << events_;
  EXPECT_EQ(events_.find("is back"), std::string::npos) << events_;
  EXPECT_EQ(events_.find("fault"), std::string::npos) << events_;
  const auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (auto p = events_.find(what); p != std::string::npos; p = events_.find(what, p + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("said: The robot base is not answering. Check its cable."), 1u) << events_;
  EXPECT_EQ(count("said: The robot base is still not answering."), 2u) << events_;  // 34, 64 s.
  EXPECT_EQ(count("said: "), 3u) << events_;  // Nothing about the camera and laser, which work.
  // The base answers: said back once, and ready.
  Feed(600ms);
  EXPECT_EQ(count("said: The robot base is back."), 1u) << events_;
  EXPECT_NE(events_.find("ready"), std::string::npos) << events_;
  EXPECT_EQ(status_.state, nav::GuideState::kIdle);
}

}  // namespace
}  // namespace idog::app
