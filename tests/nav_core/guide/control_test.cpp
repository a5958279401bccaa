#include <chrono>
#include <cmath>

#include <gtest/gtest.h>

#include "nav_core/common/drive_command.hpp"
#include "nav_core/guide/guide_controller.hpp"
#include "nav_core/guide/pid.hpp"
#include "nav_core/guide/steady_bearing.hpp"
#include "nav_core/laser/wall_centering.hpp"

namespace idog::nav {
namespace {

using std::chrono::milliseconds;

std::chrono::nanoseconds At(double s) { return std::chrono::nanoseconds(std::llround(s * 1e9)); }

TEST(Pid, ProportionalDerivativeAndLimits) {
  Pid pid({2.0, 0.0, 0.5, 1.0, -1.0, 1.0});
  EXPECT_DOUBLE_EQ(pid.Update(At(0), 0.1), 0.2);  // No derivative on the first update.
  EXPECT_NEAR(pid.Update(At(0.1), 0.2), 2 * 0.2 + 0.5 * 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(pid.Update(At(0.2), 5.0), 1.0);  // Clamped.
  EXPECT_DOUBLE_EQ(pid.Update(At(0.3), -5.0), -1.0);
}

TEST(Pid, ClampsIntegralToWindow) {
  Pid pid({0.0, 1.0, 0.0, 1.0, -100, 100});
  for (int i = 0; i <= 30; ++i) pid.Update(At(i * 0.1), 1.0);  // 3 s of error 1.
  // Only the last second counts: the integral is 1 error-second, not 3.
  EXPECT_NEAR(pid.integral(), 1.0, 1e-9);
  for (int i = 31; i <= 50; ++i) pid.Update(At(i * 0.1), 0.0);
  EXPECT_NEAR(pid.integral(), 0.0, 1e-9);  // The old error has left the window.
}

TEST(DriveCommand, CreateRadiusConventions) {
  EXPECT_EQ(DriveFromCurvature(0.2, 0.0).radius_mm, kRadiusStraight);
  EXPECT_EQ(DriveFromCurvature(0.2, 0.0).velocity_mm_s, 200);
  EXPECT_EQ(DriveFromCurvature(0.2, 1.0).radius_mm, 1000);     // Left arc.
  EXPECT_EQ(DriveFromCurvature(0.2, -2.0).radius_mm, -500);    // Right arc.
  EXPECT_EQ(DriveFromCurvature(0.9, 1.0).velocity_mm_s, 500);  // Clamped.
  EXPECT_EQ(DriveFromCurvature(0.2, 1000.0).radius_mm, 2);     // Never the spin code 1.
  EXPECT_EQ(Spin(0.1, true).radius_mm, kRadiusSpinLeft);
  EXPECT_EQ(Spin(0.1, false).radius_mm, kRadiusSpinRight);
  EXPECT_TRUE(DriveFromCurvature(0.0, 1.0).IsStop());
}

TEST(DriveCommand, ArcsWiderThanTwoMetresGoAsWheelSpeeds) {
  const DriveCommand c = DriveFromCurvature(0.4, 0.1);  // 10 m radius, left.
  ASSERT_EQ(c.kind, DriveCommand::Kind::kDirect);
  EXPECT_GT(c.right_mm_s, c.left_mm_s);
  const BodyVelocity b = ToBodyVelocity(c);
  EXPECT_NEAR(b.forward_mps, 0.4, 0.002);
  EXPECT_NEAR(b.yaw_rate_rps / b.forward_mps, 0.1, 0.01);
}

TEST(DriveCommand, BodyVelocityOfDriveCommands) {
  EXPECT_NEAR(ToBodyVelocity(DriveFromCurvature(0.3, 0.0)).yaw_rate_rps, 0.0, 1e-12);
  const BodyVelocity arc = ToBodyVelocity(DriveFromCurvature(0.3, -1.0));
  EXPECT_NEAR(arc.forward_mps, 0.3, 1e-9);
  EXPECT_NEAR(arc.yaw_rate_rps, -0.3, 1e-9);
  const BodyVelocity spin = ToBodyVelocity(Spin(0.129, true));
  EXPECT_NEAR(spin.forward_mps, 0.0, 1e-12);
  EXPECT_NEAR(spin.yaw_rate_rps, 2 * 0.129 / kWheelBaseM, 1e-9);
}

// Points along two walls, the corridor turned by `angle` relative to the robot and its middle
// `offset` to the left.
std::vector<cv::Point2d> Walls(double half_width, double offset, double angle) {
  std::vector<cv::Point2d> pts;
  for (double s = -0.4; s <= 2.4; s += 0.05) {
    for (double side : {1.0, -1.0}) {
      const double y = offset + side * half_width;
      pts.emplace_back(s * std::cos(angle) - y * std::sin(angle),
                       s * std::sin(angle) + y * std::cos(angle));
    }
  }
  return pts;
}

TEST(WallCentering, FindsTheMiddleAndTheDirection) {
  const CorridorEstimate c = EstimateCorridor(Walls(1.2, 0.3, 0.1), {});
  ASSERT_TRUE(c.centre_offset_m && c.heading_rad && c.width_m);
  EXPECT_NEAR(*c.centre_offset_m, 0.3, 0.01);
  EXPECT_NEAR(*c.heading_rad, 0.1, 0.005);
  EXPECT_NEAR(*c.width_m, 2.4, 0.01);
}

TEST(WallCentering, IgnoresADoorwayAndAPerson) {
  std::vector<cv::Point2d> pts = Walls(1.0, 0.0, 0.0);
  for (double x = 0.5; x < 0.9; x += 0.03) pts.emplace_back(x, 0.6);  // Someone near the wall.
  const CorridorEstimate c = EstimateCorridor(pts, {});
  ASSERT_TRUE(c.centre_offset_m);
  EXPECT_NEAR(*c.centre_offset_m, 0.0, 0.02);
}

TEST(WallCentering, NoWallsNoEstimate) {
  const CorridorEstimate c = EstimateCorridor({{1.0, 0.0}, {2.0, 0.1}}, {});
  EXPECT_FALSE(c.centre_offset_m);
  EXPECT_FALSE(c.heading_rad);
}

constexpr double kDeg = 3.14159265358979323846 / 180;

TEST(SteadyBearing, ADirectionThatHoldsForTheWindowIsSteadyAndItsMeanIsGiven) {
  SteadyBearing b;  // 1.5 s, 8 degrees, 10 samples.
  for (int k = 0; k <= 15; ++k) {
    const double t = 0.1 * k;
    b.Add(t, (-74 + (k % 2 ? 3 : -3)) * kDeg);  // Within 6 degrees, about -74.
    if (t < 0.9 * 1.5 - 1e-9) {
      EXPECT_FALSE(b.Steady(t)) << "not yet held long enough, t " << t;
    }
  }
  const auto steady = b.Steady(1.5);
  ASSERT_TRUE(steady);
  EXPECT_NEAR(*steady / kDeg, -74, 0.5);
}

TEST(SteadyBearing, ADirectionThatMovesWithTheRobotOrWandersIsNot) {
  SteadyBearing turning, wandering, one_outlier;
  for (int k = 0; k <= 15; ++k) {
    const double t = 0.1 * k;
    turning.Add(t, (-40 - 1.0 * k) * kDeg);  // 15 degrees over the window.
    wandering.Add(t, (k % 3 == 0 ? -50 : -72) * kDeg);
    one_outlier.Add(t, (k == 7 ? -60 : -74) * kDeg);
  }
  EXPECT_FALSE(turning.Steady(1.5));
  EXPECT_FALSE(wandering.Steady(1.5));
  EXPECT_FALSE(one_outlier.Steady(1.5)) << "the spread counts every sample, not most";
}

TEST(SteadyBearing, AcrossTheTurnsSeamItIsTheSameDirection) {
  SteadyBearing b;
  for (int k = 0; k <= 15; ++k) b.Add(0.1 * k, (k % 2 ? 178 : -178) * kDeg);  // 4 degrees apart.
  const auto steady = b.Steady(1.5);
  ASSERT_TRUE(steady);
  EXPECT_NEAR(std::abs(*steady) / kDeg, 180, 1.0);
}

TEST(SteadyBearing, TooFewSamplesAGapOrAClearedPastAreNotSteady) {
  SteadyBearing sparse, gap, cleared;
  for (int k = 0; k <= 5; ++k) sparse.Add(0.3 * k, 0.5);  // Six over 1.5 s.
  EXPECT_FALSE(sparse.Steady(1.5));
  for (int k = 0; k <= 15; ++k) gap.Add(0.1 * k, 0.5);
  ASSERT_TRUE(gap.Steady(1.5));
  gap.Add(2.5, 0.5);  // A second without a measurement: what came before is gone.
  EXPECT_FALSE(gap.Steady(2.5));
  EXPECT_FALSE(gap.Steady(4.0)) << "samples older than the window are not counted";
  for (int k = 0; k <= 15; ++k) cleared.Add(0.1 * k, 0.5);
  cleared.Clear();
  cleared.Add(1.6, 0.5);
  EXPECT_FALSE(cleared.Steady(1.6));
  // Bad input is dropped, not counted.
  SteadyBearing nan;
  for (int k = 0; k <= 15; ++k) nan.Add(0.1 * k, k == 3 ? std::nan("") : 0.5);
  const auto steady = nan.Steady(1.5);
  ASSERT_TRUE(steady);
  EXPECT_NEAR(*steady, 0.5, 1e-12);
}

TEST(GuideState, StartStopAndEveryFaultHasAReason) {
  GuideStateMachine m;
  GuideEvents e;
  EXPECT_FALSE(m.Update(At(0), e));
  e.command = UserCommand::kStart;
  auto t = m.Update(At(0.1), e);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->to, GuideState::kGuiding);
  EXPECT_EQ(t->reason, GuideReason::kUserStart);
  e.command = UserCommand::kNone;
  e.bumper = true;
  t = m.Update(At(0.2), e);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->to, GuideState::kFault);
  EXPECT_EQ(t->reason, GuideReason::kBumper);
  e.cliff = true;  // A worse cause takes over.
  EXPECT_EQ(m.Update(At(0.3), e)->reason, GuideReason::kCliff);
  e.bumper = e.cliff = false;
  t = m.Update(At(0.4), e);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->to, GuideState::kPaused);  // Recovered, but waits for the user.
  EXPECT_EQ(t->reason, GuideReason::kRecovered);
  EXPECT_FALSE(m.Update(At(0.5), e));
  e.command = UserCommand::kStart;
  EXPECT_EQ(m.Update(At(0.6), e)->to, GuideState::kGuiding);
  e.command = UserCommand::kStop;
  EXPECT_EQ(m.Update(At(0.7), e)->reason, GuideReason::kUserStop);
  EXPECT_EQ(m.state(), GuideState::kPaused);
}

TEST(GuideState, StaleSensorsFault) {
  for (auto [field, reason] : {std::pair{&GuideEvents::camera_stale, GuideReason::kCameraStale},
                               std::pair{&GuideEvents::lidar_stale, GuideReason::kLidarStale},
                               std::pair{&GuideEvents::base_stale, GuideReason::kBaseStale}}) {
    GuideStateMachine m;
    GuideEvents e;
    e.command = UserCommand::kStart;
    m.Update(At(0), e);
    e.command = UserCommand::kNone;
    e.*field = true;
    const auto t = m.Update(At(1), e);
    ASSERT_TRUE(t);
    EXPECT_EQ(t->to, GuideState::kFault);
    EXPECT_EQ(t->reason, reason);
  }
}

TEST(GuideState, AvoidsThenResumesOnceClearForTheHoldTime) {
  GuideStateMachine m;
  GuideEvents e;
  e.command = UserCommand::kStart;
  m.Update(At(0), e);
  e.command = UserCommand::kNone;
  e.envelope_occupied = true;
  EXPECT_EQ(m.Update(At(1.0), e)->to, GuideState::kAvoiding);
  e.envelope_occupied = false;
  EXPECT_FALSE(m.Update(At(1.1), e));
  EXPECT_FALSE(m.Update(At(1.3), e));
  const auto t = m.Update(At(1.45), e);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->to, GuideState::kGuiding);
  EXPECT_EQ(t->reason, GuideReason::kPathClear);
}

TEST(GuideState, BlockedAfterTheEscapeTimeoutOrRepeatedAvoiding) {
  GuideStateMachine m;
  GuideEvents e;
  e.command = UserCommand::kStart;
  m.Update(At(0), e);
  e.command = UserCommand::kNone;
  e.envelope_occupied = true;
  m.Update(At(1), e);
  EXPECT_FALSE(m.Update(At(8.9), e));
  EXPECT_EQ(m.Update(At(9.0), e)->reason, GuideReason::kBlocked);

  GuideStateMachine n;
  GuideEvents f;
  f.command = UserCommand::kStart;
  n.Update(At(0), f);
  f.command = UserCommand::kNone;
  double t = 1;
  for (int i = 0; i < 3; ++i) {
    f.envelope_occupied = true;
    EXPECT_EQ(n.Update(At(t), f)->to, GuideState::kAvoiding);
    f.envelope_occupied = false;
    n.Update(At(t + 0.1), f);
    EXPECT_EQ(n.Update(At(t + 0.5), f)->to, GuideState::kGuiding);
    t += 2;
  }
  f.envelope_occupied = true;
  EXPECT_EQ(n.Update(At(t), f)->reason, GuideReason::kBlocked);  // The fourth in 20 s.
}

TEST(GuideState, PathLostPausesAndPathFoundResumes) {
  GuideStateMachine m;
  GuideEvents e;
  e.command = UserCommand::kStart;
  m.Update(At(0), e);
  e.command = UserCommand::kNone;
  e.heading_available = false;
  EXPECT_FALSE(m.Update(At(1.0), e));
  EXPECT_FALSE(m.Update(At(2.4), e));
  EXPECT_EQ(m.Update(At(2.5), e)->reason, GuideReason::kPathLost);
  e.heading_available = true;
  EXPECT_EQ(m.Update(At(3.0), e)->reason, GuideReason::kPathFound);
  EXPECT_EQ(m.state(), GuideState::kGuiding);
}

ControlInputs Clear(std::optional<int> deviation) {
  ControlInputs in;
  in.vision_deviation = deviation;
  in.points_in_robot_frame = Walls(1.2, 0.0, 0.0);
  return in;
}

TEST(GuideController, TurnsTowardTheVanishingPointAndRampsSpeed) {
  GuideController c({});
  ControlInputs in = Clear(200);  // VP right of centre: the corridor runs to the right.
  in.events.command = UserCommand::kStart;
  ControlOutput out = c.Update(At(0), in);
  EXPECT_EQ(out.state, GuideState::kGuiding);
  EXPECT_EQ(out.source, HeadingSource::kFused);
  EXPECT_LT(out.heading_error_rad, 0);
  EXPECT_LT(out.curvature_per_m, 0);  // Turning right.
  in.events.command = UserCommand::kNone;
  double last = out.speed_mps;
  for (int i = 1; i <= 5; ++i) {
    out = c.Update(At(0.1 * i), in);
    EXPECT_LE(out.speed_mps - last, 0.5 * 0.1 + 1e-9);  // Never faster than 0.5 m/s^2.
    last = out.speed_mps;
  }
  EXPECT_GT(last, 0.1);
}

TEST(GuideController, StraightCorridorDrivesStraight) {
  GuideController c({});
  ControlInputs in = Clear(128);
  in.events.command = UserCommand::kStart;
  ControlOutput out;
  for (int i = 0; i < 20; ++i) {
    out = c.Update(At(0.1 * i), in);
    in.events.command = UserCommand::kNone;
  }
  EXPECT_NEAR(out.error_rad, 0.0, 0.01);
  EXPECT_NEAR(ToBodyVelocity(out.command).yaw_rate_rps, 0.0, 0.01);
  EXPECT_NEAR(out.speed_mps, 0.35, 0.002);
}

TEST(GuideController, ObstacleOverridesVisionAndSpinsAwayFromIt) {
  GuideController c({});
  ControlInputs in = Clear(128);
  in.events.command = UserCommand::kStart;
  for (int i = 0; i < 20; ++i) {
    c.Update(At(0.1 * i), in);
    in.events.command = UserCommand::kNone;
  }
  // Someone steps in front, a little to the left.
  for (int k = 0; k < 10; ++k) in.points_in_robot_frame.emplace_back(0.55, 0.05 + 0.01 * k);
  ControlOutput out = c.Update(At(2.0), in);
  EXPECT_EQ(out.state, GuideState::kAvoiding);
  ASSERT_TRUE(out.transition);
  EXPECT_EQ(out.transition->reason, GuideReason::kObstacleAhead);
  EXPECT_LT(out.curvature_per_m, 0);  // Away from it: to the right.
  // The brake is at once and held: no forward motion from the first period on (issue 11: a
  // ramp down sent forward arcs of 273, 223, ... 73 mm/s for half a second).
  EXPECT_TRUE(out.command.IsSpin());
  EXPECT_EQ(ToBodyVelocity(out.command).forward_mps, 0.0);
  for (int i = 1; i < 15; ++i) {
    out = c.Update(At(2.0 + 0.1 * i), in);
    EXPECT_LE(ToBodyVelocity(out.command).forward_mps, 0.0) << i;
  }
  EXPECT_TRUE(out.command.IsSpin());
  EXPECT_EQ(out.command.radius_mm, kRadiusSpinRight);
  EXPECT_EQ(out.speed_mps, 0.0);
}

// A way that is clear only far round from the line of travel (the side wall of a blocked
// corridor, the way back) is not the way on: it keeps turning, and is blocked at the escape
// limit; clear within the resume turn, it guides again.
TEST(GuideController, ResumesOnlyWhenTheWayOnIsClearNotTheWayBack) {
  for (const double clear_at_deg : {30.0, 80.0}) {
    GuideController c({});
    ControlInputs in = Clear(128);
    in.odometry_yaw_rad = 0;
    in.events.command = UserCommand::kStart;
    for (int i = 0; i < 20; ++i) {
      c.Update(At(0.1 * i), in);
      in.events.command = UserCommand::kNone;
    }
    in.points_in_robot_frame = {};
    for (int k = 0; k < 10; ++k) in.points_in_robot_frame.emplace_back(0.5, -0.05 + 0.01 * k);
    ASSERT_EQ(c.Update(At(2.0), in).state, GuideState::kAvoiding);
    // It turns 10 degrees a period; the obstacle leaves the envelope at `clear_at_deg`.
    ControlOutput out;
    std::optional<GuideReason> ended;
    for (int i = 1; i <= 20 && !ended; ++i) {
      const double turned = 10.0 * i;
      in.odometry_yaw_rad = -turned * 3.14159265358979 / 180;
      if (turned >= clear_at_deg) in.points_in_robot_frame = Walls(1.2, 0.0, 0.0);
      out = c.Update(At(2.0 + 0.1 * i), in);
      if (out.transition) ended = out.transition->reason;
    }
    ASSERT_TRUE(ended) << clear_at_deg;
    EXPECT_EQ(*ended, clear_at_deg < 60 ? GuideReason::kPathClear : GuideReason::kBlocked)
        << clear_at_deg;
  }
}

TEST(GuideController, FaultStopsAtOnce) {
  GuideController c({});
  ControlInputs in = Clear(128);
  in.events.command = UserCommand::kStart;
  for (int i = 0; i < 20; ++i) {
    c.Update(At(0.1 * i), in);
    in.events.command = UserCommand::kNone;
  }
  in.events.bumper = true;
  const ControlOutput out = c.Update(At(2.0), in);
  EXPECT_EQ(out.state, GuideState::kFault);
  EXPECT_TRUE(out.command.IsStop());
  EXPECT_EQ(out.speed_mps, 0.0);
}

TEST(GuideController, ValidateRejectsSpeedsAboveTheLimit) {
  ControlOptions o;
  o.set_speed_mps = 0.6;
  EXPECT_NE(o.Validate().message().find("set_speed_mps"), std::string::npos);
  EXPECT_TRUE(ControlOptions{}.Validate().ok());
}

}  // namespace
}  // namespace idog::nav
