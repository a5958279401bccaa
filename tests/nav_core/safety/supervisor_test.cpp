// The supervisor's rules, one test each, in virtual time: the clock is a number the test moves.
#include "nav_core/safety/supervisor.hpp"

#include <gtest/gtest.h>

namespace idog::nav {
namespace {

// Every stream delivered at `t`, the base ready, nothing in the way.
SupervisorInputs AllFresh(double t) {
  SupervisorInputs in;
  in.camera_s = in.laser_s = in.base_s = in.handle_s = t;
  in.base_ready = true;
  in.battery_percent = 80;
  return in;
}

// A wall of returns `x` metres ahead across the envelope's width (as the URG emulator's held
// obstacle: 0.3 m from the laser, -20..+20 degrees).
std::vector<cv::Point2d> WallAhead(double x) {
  std::vector<cv::Point2d> p;
  for (int k = -10; k <= 10; ++k) p.emplace_back(x, 0.01 * k);
  return p;
}

double Forward(const DriveCommand& c) { return ToBodyVelocity(c).forward_mps; }

TEST(Supervisor, TheBrakeIsAtOnceAndHeldWhileAnythingIsInTheEnvelope) {
  Supervisor s;
  SupervisorInputs in = AllFresh(0);
  const DriveCommand arc = DriveFromCurvature(0.273, 2.0);  // The forward arcs of the defect.
  EXPECT_EQ(s.Gate(0, in, arc).veto, Veto::kNone);
  in.points_in_robot_frame = WallAhead(0.45);
  // Every command with forward motion, whatever its speed, for as long as the wall stays.
  for (int i = 0; i < 20; ++i) {
    const double t = 0.05 * i;
    in.laser_s = in.camera_s = in.base_s = in.handle_s = t;
    for (const double v : {0.35, 0.273, 0.123, 0.073, 0.02}) {
      const GateDecision d = s.Gate(t, in, DriveFromCurvature(v, 2.0));
      EXPECT_TRUE(d.command.IsStop()) << v;
      EXPECT_EQ(d.veto, Veto::kEnvelope);
    }
    // Spinning away or backing off is how it escapes: those pass.
    EXPECT_EQ(s.Gate(t, in, Spin(0.12, true)).veto, Veto::kNone);
    EXPECT_EQ(s.Gate(t, in, DriveFromCurvature(-0.1, 0)).veto, Veto::kNone);
  }
  in.points_in_robot_frame.clear();
  EXPECT_EQ(s.Gate(1.0, in, arc).command, arc);
}

TEST(Supervisor, TheEnvelopeGrowsWithTheSpeedAsked) {
  Supervisor s;
  SupervisorInputs in = AllFresh(0);
  in.points_in_robot_frame = WallAhead(0.8);  // Beyond the standstill envelope (0.52 m).
  EXPECT_EQ(s.Gate(0, in, DriveFromCurvature(0.05, 0)).veto, Veto::kNone);
  EXPECT_EQ(s.Gate(0, in, DriveFromCurvature(0.5, 0)).veto, Veto::kEnvelope);
}

TEST(Supervisor, NeverForwardWithoutAScan) {
  Supervisor s;
  SupervisorInputs in = AllFresh(0);
  in.laser_s.reset();
  EXPECT_EQ(s.Gate(0, in, DriveFromCurvature(0.2, 0)).veto, Veto::kBlind);
  EXPECT_EQ(s.Gate(0, in, Spin(0.1, false)).veto, Veto::kNone);
}

TEST(Supervisor, HazardsStopEverythingThatMoves) {
  Supervisor s;
  for (const int which : {0, 1, 2}) {
    SupervisorInputs in = AllFresh(0);
    in.bump = which == 0;
    in.cliff = which == 1;
    in.wheel_drop = which == 2;
    for (const DriveCommand& c : {DriveFromCurvature(0.2, 0), Spin(0.1, true),
                                  DriveFromCurvature(-0.1, 0), DriveCommand::Direct(50, 60)}) {
      EXPECT_EQ(s.Gate(0, in, c).veto, Veto::kHazard);
      EXPECT_TRUE(s.Gate(0, in, c).command.IsStop());
    }
    EXPECT_EQ(s.Gate(0, in, DriveCommand::Stop()).veto, Veto::kNone);  // A stop always passes.
    const SupervisorReport r = s.Update(0, in);
    EXPECT_EQ(r.events.bumper, which == 0);
    EXPECT_EQ(r.events.cliff, which == 1);
    EXPECT_EQ(r.events.wheel_drop, which == 2);
  }
}

// Table: each stream, its deadline, the moment just before and just after.
TEST(Supervisor, EachStreamIsStaleJustAfterItsDeadlineAndReportedOnce) {
  struct Row {
    Stream stream;
    double deadline_s;
  };
  const SupervisorOptions o;
  for (const Row row :
       {Row{Stream::kCamera, o.camera_stale_s}, Row{Stream::kLaser, o.lidar_stale_s},
        Row{Stream::kBase, o.base_stale_s}, Row{Stream::kHandle, o.handle_stale_s}}) {
    Supervisor s;
    SupervisorInputs in = AllFresh(10);
    s.Update(10, in);
    // Only this stream goes silent; the others keep delivering.
    auto at = [&](double t) {
      SupervisorInputs i = AllFresh(t);
      if (row.stream == Stream::kCamera) i.camera_s = 10;
      if (row.stream == Stream::kLaser) i.laser_s = 10;
      if (row.stream == Stream::kBase) i.base_s = 10;
      if (row.stream == Stream::kHandle) i.handle_s = 10;
      return i;
    };
    const std::size_t k = static_cast<std::size_t>(row.stream);
    SupervisorReport r = s.Update(10 + row.deadline_s - 0.001, at(10 + row.deadline_s - 0.001));
    EXPECT_FALSE(r.stale[k]) << ToString(row.stream);
    EXPECT_EQ(
        s.Gate(10 + row.deadline_s - 0.001, at(10 + row.deadline_s - 0.001), Spin(0.1, true)).veto,
        Veto::kNone);
    r = s.Update(10 + row.deadline_s + 0.001, at(10 + row.deadline_s + 0.001));
    EXPECT_TRUE(r.stale[k]) << ToString(row.stream);
    ASSERT_EQ(r.lost.size(), 1u);
    EXPECT_EQ(r.lost[0], row.stream);
    EXPECT_EQ(r.handle_stop, row.stream == Stream::kHandle);
    EXPECT_EQ(
        s.Gate(10 + row.deadline_s + 0.001, at(10 + row.deadline_s + 0.001), Spin(0.1, true)).veto,
        Veto::kStale);
    // Reported once, then back once when it delivers again.
    r = s.Update(12, at(12));
    EXPECT_TRUE(r.lost.empty());
    EXPECT_FALSE(r.handle_stop);
    r = s.Update(12.1, AllFresh(12.1));
    ASSERT_EQ(r.back.size(), 1u);
    EXPECT_EQ(r.back[0], row.stream);
    EXPECT_FALSE(r.stale_any());
  }
}

TEST(Supervisor, AStreamThatNeverDeliveredIsWaitedForNotStale) {
  Supervisor s;
  SupervisorInputs in;
  const SupervisorReport r = s.Update(100, in);
  EXPECT_FALSE(r.stale_any());
  EXPECT_FALSE(r.ready);
}

TEST(Supervisor, TheReadyGateOpensOnceWhenEveryStreamHasDeliveredAndTheBaseIsReady) {
  struct Row {
    bool camera, laser, base, ready;
    bool opens;
  };
  for (const Row row : {Row{true, true, true, true, true}, Row{false, true, true, true, false},
                        Row{true, false, true, true, false}, Row{true, true, false, true, false},
                        Row{true, true, true, false, false}}) {
    Supervisor s;
    SupervisorInputs in;
    if (row.camera) in.camera_s = 1;
    if (row.laser) in.laser_s = 1;
    if (row.base) in.base_s = 1;
    in.base_ready = row.ready;
    const SupervisorReport r = s.Update(1, in);
    EXPECT_EQ(r.ready, row.opens);
    EXPECT_EQ(r.became_ready, row.opens);
    EXPECT_FALSE(r.autostart);  // Not configured.
  }
  Supervisor s;
  EXPECT_TRUE(s.Update(1, AllFresh(1)).became_ready);
  EXPECT_FALSE(s.Update(1.1, AllFresh(1.1)).became_ready);  // Once.
}

TEST(Supervisor, AutostartStartsOnceAsTheGateOpens) {
  SupervisorOptions o;
  o.autostart = true;
  Supervisor s(o);
  SupervisorInputs in = AllFresh(1);
  in.camera_s.reset();
  EXPECT_FALSE(s.Update(1, in).autostart);
  EXPECT_TRUE(s.Update(1.1, AllFresh(1.1)).autostart);
  EXPECT_FALSE(s.Update(1.2, AllFresh(1.2)).autostart);
}

TEST(Supervisor, OnceReadyABaseThatSaysItIsNotReadyIsStale) {
  Supervisor s;
  s.Update(1, AllFresh(1));
  SupervisorInputs in = AllFresh(1.1);
  in.base_ready = false;  // The driver lost the Create.
  const SupervisorReport r = s.Update(1.1, in);
  EXPECT_TRUE(r.events.base_stale);
  EXPECT_EQ(s.Gate(1.1, in, Spin(0.1, true)).veto, Veto::kStale);
}

TEST(Supervisor, BatteryLowIsSaidOnceAndAgainOnlyAfterItRose) {
  Supervisor s;
  int said = 0;
  const std::vector<int> levels = {30, 20, 16, 15, 14, 15, 12, 20, 24, 25, 30, 15, 10};
  std::vector<bool> got;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    SupervisorInputs in = AllFresh(static_cast<double>(i));
    in.battery_percent = levels[i];
    const bool low = s.Update(static_cast<double>(i), in).battery_low;
    said += low;
    got.push_back(low);
  }
  EXPECT_EQ(said, 2);
  EXPECT_TRUE(got[3]);   // 15 %: first time at the threshold.
  EXPECT_TRUE(got[11]);  // 15 % again, after it rose to 25 %.
}

TEST(Supervisor, ArrowKeysOnlyWhenNotGuidingOnlyWhileHeldAndNeverBlind) {
  Supervisor s;
  using D = Supervisor::Direction;
  SupervisorInputs in = AllFresh(5);
  // Not while guiding.
  EXPECT_EQ(s.Manual(5, in, D::kForward, 5.4, true).veto, Veto::kGuiding);
  // While held: slow forward, back, spins.
  GateDecision d = s.Manual(5, in, D::kForward, 5.4, false);
  EXPECT_EQ(d.veto, Veto::kNone);
  EXPECT_NEAR(Forward(d.command), 0.15, 0.002);
  EXPECT_NEAR(Forward(s.Manual(5, in, D::kBack, 5.4, false).command), -0.10, 0.002);
  EXPECT_TRUE(s.Manual(5, in, D::kLeft, 5.4, false).command.IsSpin());
  EXPECT_EQ(s.Manual(5, in, D::kRight, 5.4, false).command.radius_mm, kRadiusSpinRight);
  // Released: stop.
  EXPECT_EQ(s.Manual(5.5, AllFresh(5.5), D::kForward, 5.4, false).veto, Veto::kNotHeld);
  // Never forward without a fresh scan ...
  SupervisorInputs old = AllFresh(5);
  old.laser_s = 4.6;
  EXPECT_EQ(s.Manual(5, old, D::kForward, 5.4, false).veto, Veto::kBlind);
  // ... though turning in place or backing still works with a silent laser or camera (the
  // engineer moving it by hand), and not with a silent base.
  EXPECT_EQ(s.Manual(5, old, D::kLeft, 5.4, false).veto, Veto::kNone);
  old.camera_s = 4.0;
  EXPECT_EQ(s.Manual(5, old, D::kBack, 5.4, false).veto, Veto::kNone);
  EXPECT_EQ(s.Gate(5, old, Spin(0.1, true)).veto, Veto::kStale);  // Not for the guide.
  old.base_s = 4.0;
  EXPECT_EQ(s.Manual(5, old, D::kLeft, 5.4, false).veto, Veto::kStale);
  old = AllFresh(5);
  old.laser_s.reset();
  EXPECT_EQ(s.Manual(5, old, D::kForward, 5.4, false).veto, Veto::kBlind);
  // ... nor with a return within 0.4 m; backing away from it is fine.
  SupervisorInputs near = AllFresh(5);
  near.points_in_robot_frame = {{0.35, 0.0}};
  EXPECT_EQ(s.Manual(5, near, D::kForward, 5.4, false).veto, Veto::kTooClose);
  EXPECT_EQ(s.Manual(5, near, D::kBack, 5.4, false).veto, Veto::kNone);
  // Never during a hazard, in any direction.
  SupervisorInputs bump = AllFresh(5);
  bump.bump = true;
  for (const D dir : {D::kForward, D::kBack, D::kLeft, D::kRight}) {
    EXPECT_EQ(s.Manual(5, bump, dir, 5.4, false).veto, Veto::kHazard);
  }
}

TEST(BaseGuard, TheWatchdogStopsOnceAfterSilenceAndSaysWhenCommandsResume) {
  BaseGuard g(0.3);
  g.Reset(0);
  EXPECT_FALSE(g.WatchdogExpired(0.29));
  g.OnDrive(0.2, DriveFromCurvature(0.3, 0), false);
  EXPECT_FALSE(g.WatchdogExpired(0.49));
  double silent = 0;
  EXPECT_TRUE(g.WatchdogExpired(0.51, &silent));
  EXPECT_NEAR(silent, 0.31, 1e-9);
  EXPECT_FALSE(g.WatchdogExpired(0.6));  // Once.
  const BaseGuard::Applied a = g.OnDrive(0.7, DriveFromCurvature(0.3, 0), false);
  EXPECT_TRUE(a.resumed);
  EXPECT_FALSE(g.OnDrive(0.8, DriveFromCurvature(0.3, 0), false).resumed);
}

TEST(BaseGuard, RefusesEveryMovingCommandWhileAHazardLasts) {
  BaseGuard g;
  for (const DriveCommand& c : {DriveFromCurvature(0.2, 0), Spin(0.1, true),
                                DriveFromCurvature(-0.1, 0), DriveCommand::Direct(1, 1)}) {
    const BaseGuard::Applied a = g.OnDrive(1, c, true);
    EXPECT_TRUE(a.command.IsStop());
    EXPECT_TRUE(a.refused);
  }
  EXPECT_FALSE(g.OnDrive(1, DriveCommand::Stop(), true).refused);
  EXPECT_EQ(g.OnDrive(1, Spin(0.1, true), false).command, Spin(0.1, true));
}

}  // namespace
}  // namespace idog::nav
