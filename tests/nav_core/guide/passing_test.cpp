// Getting past what is in the way (issue 12): the gap choice, the people tracker and the speed
// limit (the controller's way past in virtual time: passing_controller_test.cpp). The laser's
// returns are built from the geometry (laser_scenes.hpp): walls as lines of points, boxes and
// people as the arcs a laser sees of them.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <numbers>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "nav_core/guide/free_space.hpp"
#include "nav_core/guide/guide_controller.hpp"
#include "nav_core/guide/passing.hpp"
#include "nav_core/laser/people_tracker.hpp"
#include "nav_core/safety/safety_envelope.hpp"
#include "tests/nav_core/laser/laser_scenes.hpp"

namespace idog::nav {
namespace {

using scenes::BarrierWithAGap;
using scenes::DeviationFor;
using scenes::Disc;
using scenes::Scan;

struct Plan {
  CorridorEstimate corridor;
  std::vector<bool> walls;
  PassPlan plan;
};

// `one_at_a_time_going`: the last plan went past what is near first (PassInputs).
Plan Choose(const std::vector<cv::Point2d>& points, const PassingOptions& o = {},
            double speed = 0.35, bool one_at_a_time_going = false) {
  Plan p;
  p.corridor = EstimateCorridor(points, WallCenteringOptions{});
  p.walls = WallReturns(points, p.corridor, o.wall_band_m);
  PassInputs in;
  in.points = &points;
  in.walls = &p.walls;
  in.corridor = p.corridor;
  in.line_m = p.corridor.centre_offset_m.value_or(0);
  in.speed_mps = speed;
  in.one_at_a_time_going = one_at_a_time_going;
  p.plan = ChooseWayPast(in, RobotShape{}, o);
  return p;
}

// Where the way between the walls has none, the laser's free space is looked in: a 1.6 m
// corridor, a side corridor opening on the left from 3 to 5 m, a box 0.8 m across against the
// right wall at 4.2 m, the robot held standing 0.7 m short of it. Between the box and the left
// wall's line 0.8 m are left: less than the band asks for (0.3 m from the box, 0.44 m from the
// wall's line), and the user beside has no room. In the free space the way is through the
// mouth, the user behind; without the grid, no way.
TEST(WayPastInFreeSpace, BesideABoxAtASideCorridorsMouthTheWayIsThroughTheMouth) {
  std::vector<scenes::Segment> world{{{-2, -0.8}, {12, -0.8}}, {{-2, 0.8}, {3.0, 0.8}},
                                     {{5.0, 0.8}, {12, 0.8}},  {{3.0, 0.8}, {3.0, 4.0}},
                                     {{5.0, 0.8}, {5.0, 4.0}}};
  for (const scenes::Segment& side : scenes::BoxSides(4.2, -0.4, 0.5, 0.8)) world.push_back(side);
  const cv::Point2d robot(3.25, 0.0);
  const std::vector<cv::Point2d> points = scenes::ScanSegments(world, robot, 0);
  LocalGrid grid;
  for (int k = 0; k < 3; ++k) grid.AddScan(0.1 * k, robot.x, robot.y, 0, points, {});
  const FreeSpaceOptions free_space;
  const PassingOptions o;
  CorridorEstimate corridor;
  corridor.left = WallFit{0.8, 0, 100, 0.01};
  corridor.right = WallFit{-0.8, 0, 100, 0.01};
  const std::vector<bool> walls = WallReturns(points, corridor, o.wall_band_m);
  PassInputs in;
  in.points = &points;
  in.walls = &walls;
  in.corridor = corridor;
  in.pose = Pose2d{robot.x, robot.y, 0};
  in.line_m = 0;
  in.speed_mps = 0;
  const PassPlan without = ChooseWayPast(in, RobotShape{}, o);
  EXPECT_FALSE(without.gap);
  in.grid = &grid;
  in.free_space = &free_space;
  const PassPlan with = ChooseWayPast(in, RobotShape{}, o);
  ASSERT_TRUE(with.gap);
  EXPECT_TRUE(with.free_space);
  EXPECT_TRUE(with.single_file);
  EXPECT_EQ(with.side, PassSide::kObstacleRight);  // Round it on the left, into the mouth.
  EXPECT_GT(with.target_m, 0.2);
  // Standing, turned from the way's first stretch: it turns on the spot to face it first.
  EXPECT_EQ(with.clearance_speed_mps, 0.0);
  // The path itself goes beyond the band's edge into the mouth and keeps its clearances.
  FreeSpaceQuery q;
  q.pose = in.pose;
  q.tan_steepest = std::tan(DegToRad(o.max_dodge_deg));
  q.end_min_m = -0.8 + 0.29;
  q.end_max_m = 0.8 - 0.29;
  const std::optional<FreeSpacePath> path =
      PlanInFreeSpace(grid, q, RobotShape{}, o, free_space, StoppingModel{}, 0.35);
  ASSERT_TRUE(path);
  double most = -1;
  for (std::size_t i = 1; i < path->across_m.size(); ++i) {
    const cv::Point2d at(robot.x + static_cast<double>(i) * free_space.step_m,
                         path->across_m[i]);
    EXPECT_GE(scenes::DistanceToSegments(at, world) - 0.17, o.min_clearance_m) << i;
    most = std::max(most, path->across_m[i]);
  }
  EXPECT_GT(most, 0.8 - 0.17 - 0.12 - 0.15);
}

// The user's body (issue 42): a disc user_width_m across, user_beside_m on user_side.
TEST(UserRoom, TheLineOfTravelLeavesTheUserRoomAgainstTheirWall) {
  const PassingOptions o;  // The user on the right, 0.45 m across, 0.5 m wide; 0.1 m kept.
  const RobotShape robot;
  // Wide corridors: the middle.
  EXPECT_EQ(UserRoomShift(2.6, robot, o), 0);
  EXPECT_EQ(UserRoomShift(1.8, robot, o), 0);
  // 1.2 m: the user's body 0.15 m from the right wall, the robot 0.25 m left of the middle.
  const double shift = UserRoomShift(1.2, robot, o);
  EXPECT_NEAR(shift, 0.25, 1e-9);
  EXPECT_NEAR((shift - o.user_beside_m - o.user_width_m / 2) - (-0.6), 0.15, 1e-9);
  // Never nearer the other wall than the robot's own side margin allows: too narrow for the
  // two side by side (a 1.05 m passage), the middle.
  EXPECT_EQ(UserRoomShift(1.05, robot, o), 0);
  EXPECT_EQ(UserRoomShift(0.5, robot, o), 0);
  PassingOptions left = o;
  left.user_side = +1;
  EXPECT_NEAR(UserRoomShift(1.2, robot, left), -0.25, 1e-9);
}

TEST(UserRoom, WhereNoWayPastLeavesTheUserRoomBesideItIsSingleFile) {
  // A 2.6 m corridor, a 0.5 m box in the middle: 1.05 m each side. The robot fits past it
  // either side; with the user beside it, neither (the robot and the user are 0.87 m across).
  const auto box = Choose(Scan(1.3, {{{2.0, 0.0}, 0.25}}));
  EXPECT_TRUE(box.plan.gap);
  EXPECT_TRUE(box.plan.single_file);
  EXPECT_GT(std::abs(box.plan.target_m), 0.4);
  // The same box against the left wall leaves a way with the user beside on the right.
  const auto aside = Choose(Scan(1.3, {{{2.0, 0.9}, 0.25}}));
  EXPECT_TRUE(aside.plan.gap);
  EXPECT_FALSE(aside.plan.single_file);
  // The way chosen keeps the user's body clear of it: the robot goes right of the box with
  // the user further right, min_clearance_m (and a little) from the box and from the wall.
  const PassingOptions o;
  const double user_y = aside.plan.target_m - o.user_beside_m;
  EXPECT_GE(0.9 - 0.25 - (user_y + o.user_width_m / 2), o.min_clearance_m);
  EXPECT_GE((user_y - o.user_width_m / 2) - (-1.3), o.min_clearance_m);
  // Against the right wall, the user's side: the robot passes with the box on its right and the
  // user between, or single file; never the user into the box.
  const auto near_user = Choose(Scan(1.3, {{{2.0, -0.9}, 0.25}}));
  ASSERT_TRUE(near_user.plan.gap);
  if (!near_user.plan.single_file) {
    const double y = near_user.plan.target_m - o.user_beside_m;
    EXPECT_GE((y - o.user_width_m / 2) - (-0.9 + 0.25), o.min_clearance_m);
  }
}

TEST(UserRoom, FarThingsDoNotAskForSingleFileYet) {
  // The box in the middle 4 m ahead: the robot plans round it, the user's room is for the
  // stretch they reach in the next few seconds.
  const auto far = Choose(Scan(1.3, {{{4.0, 0.0}, 0.25}}));
  EXPECT_TRUE(far.plan.gap);
  EXPECT_FALSE(far.plan.single_file);
  const auto near = Choose(Scan(1.3, {{{2.2, 0.0}, 0.25}}));
  EXPECT_TRUE(near.plan.single_file);
}

TEST(StoppingModel, StopsWithinTheClearance) {
  const StoppingModel m{0.3, 0.5};
  for (const double c : {0.05, 0.2, 0.5, 1.0, 3.0}) {
    const double v = m.SpeedWithinM(c);
    EXPECT_NEAR(v * 0.3 + v * v / (2 * 0.5), c, 1e-9) << c;
    EXPECT_NEAR(m.DistanceM(v), c, 1e-9) << c;
  }
  EXPECT_EQ(m.SpeedWithinM(0), 0);
  EXPECT_EQ(m.SpeedWithinM(-1), 0);
  EXPECT_LT(m.SpeedWithinM(0.3), m.SpeedWithinM(0.6));
}

// One stopping model (issue 41): the planner's speed limit is the envelope's, so that it slows
// where the envelope would brake, whatever the acceleration limit a caregiver sets.
TEST(StoppingModel, ThePlannersSpeedLimitNeverOutrunsTheEnvelope) {
  EnvelopeOptions e;
  const RobotShape robot{e.robot_radius_m, e.side_margin_m, e.front_clearance_m};
  const PassingOptions o;
  for (const double decel : {0.2, 0.5, 1.5}) {
    e.decel_mps2 = decel;
    // From where it stops short (the envelope's standstill length and the stop margin) on.
    for (double free = robot.radius_m + robot.front_clearance_m + o.stop_margin_m; free < 4.0;
         free += 0.05) {
      PassPlan plan;
      plan.free_ahead_m = free;
      const double v = PlanSpeedLimit(plan, robot, o, e.Stopping());
      // At that speed, the envelope ends short of what is ahead: it is not occupied.
      EXPECT_LT(EvaluateEnvelope({{free, 0.0}, {free, 0.01}, {free, -0.01}, {free, 0.02}}, v, e)
                    .points_inside,
                1)
          << "decel " << decel << " free " << free << " speed " << v;
    }
  }
}

TEST(StoppingSpeedLimit, APlanSlowsForWhatIsAheadInItsLaneAndStopsShortOfIt) {
  PassPlan plan;
  const RobotShape robot;
  const PassingOptions o;
  plan.free_ahead_m = 1e9;
  EXPECT_GT(PlanSpeedLimit(plan, robot, o, StoppingModel{}), 1.0);
  plan.free_ahead_m = 1.0;
  const double near = PlanSpeedLimit(plan, robot, o, StoppingModel{});
  EXPECT_GT(near, 0);
  EXPECT_LT(near, 0.5);
  plan.free_ahead_m = 0.8;
  EXPECT_LT(PlanSpeedLimit(plan, robot, o, StoppingModel{}), 0.35);
  // Where it stops: the envelope's standstill length and the margin short of it.
  plan.free_ahead_m = robot.radius_m + robot.front_clearance_m + o.stop_margin_m;
  EXPECT_EQ(PlanSpeedLimit(plan, robot, o, StoppingModel{}), 0);
  plan.free_ahead_m = 1e9;
  plan.nearest_person_m = 0.1;  // Someone walking right beside it.
  EXPECT_EQ(PlanSpeedLimit(plan, robot, o, StoppingModel{}), 0);
}

TEST(WayPast, AnEmptyCorridorKeepsTheLine) {
  const Plan p = Choose(Scan(1.3, {}));
  EXPECT_TRUE(p.plan.gap);
  EXPECT_NEAR(p.plan.from_line_m, 0, 0.03);
  EXPECT_EQ(p.plan.side, PassSide::kNone);
  EXPECT_EQ(p.plan.obstacle_points, 0);  // Every return is a wall's.
}

TEST(WayPast, ABoxInTheMiddleIsPassedWithTheUserKeptClear) {
  // A 0.5 m box (a disc here) 3 m ahead in a 2.6 m corridor: passing on the right would put
  // the user (on the right) against the wall, so it goes left, the user between it and the
  // box, with the pass clearance and (nearly) the user's room.
  const Plan p = Choose(Scan(1.3, {{{3.0, 0.0}, 0.25}}));
  ASSERT_TRUE(p.plan.gap);
  // As far left as the wall allows (its side margin and standoff): the user gets nearly all
  // of their 0.5 m.
  const double wall_limit = 1.3 - 0.17 - 0.12 - PassingOptions{}.wall_standoff_m;
  EXPECT_NEAR(p.plan.target_m, wall_limit, 0.03);
  EXPECT_GT(p.plan.target_m - 0.25 - 0.17, 0.4);
  EXPECT_EQ(p.plan.side, PassSide::kObstacleRight);
  EXPECT_GT(p.plan.obstacle_points, 0);

  // With the user on the left, the same box is passed on the other side.
  PassingOptions left_user;
  left_user.user_side = +1;
  const Plan q = Choose(Scan(1.3, {{{3.0, 0.0}, 0.25}}), left_user);
  ASSERT_TRUE(q.plan.gap);
  EXPECT_NEAR(q.plan.target_m, -wall_limit, 0.03);
  EXPECT_EQ(q.plan.side, PassSide::kObstacleLeft);
}

TEST(WayPast, ABoxOffCentreIsPassedOnTheWideSideWithThePassClearance) {
  const Plan p = Choose(Scan(1.4, {{{3.0, 0.45}, 0.25}}));
  ASSERT_TRUE(p.plan.gap);
  EXPECT_LT(p.plan.target_m, 0);
  // The robot's edge at least pass_clearance_m from the box's.
  EXPECT_GE(0.45 - 0.25 - (p.plan.target_m + 0.17), 0.3 - 0.02);
  EXPECT_EQ(p.plan.side, PassSide::kObstacleLeft);
}

TEST(WayPast, WallToWallThereIsNoGap) {
  std::vector<Disc> trolley;
  for (double y = -0.95; y <= 0.95; y += 0.1) trolley.push_back({{3.0, y}, 0.06});
  const Plan p = Choose(Scan(1.0, trolley));
  EXPECT_FALSE(p.plan.gap);
  EXPECT_NEAR(p.plan.target_m, 0, 1e-9);  // It holds its lane; the speed limit stops it.
  EXPECT_LT(p.plan.free_ahead_m, 3.0);
  EXPECT_FALSE(p.plan.blocker_moving);
}

TEST(WayPast, HeldStandingANarrowWayPastWhatStandsStillIsTakenSlowly) {
  const std::vector<cv::Point2d> scan = Scan(1.3, BarrierWithAGap());
  // On the move there is no way past at the pass clearance: it is brought to a stand first.
  const Plan moving = Choose(scan, {}, 0.35);
  EXPECT_FALSE(moving.plan.gap);
  EXPECT_FALSE(moving.plan.narrow);
  // Standing, the way through the gap at the narrow clearance, the robot's edge at least
  // 0.25 m from each side of it.
  const Plan standing = Choose(scan, {}, 0.0);
  ASSERT_TRUE(standing.plan.gap);
  EXPECT_TRUE(standing.plan.narrow);
  EXPECT_GE(standing.plan.target_m - 0.17 - 0.25, -0.24 - 1e-9);
  EXPECT_LE(standing.plan.target_m + 0.17 + 0.25, 0.64 + 1e-9);
  const PassingOptions o;
  EXPECT_LE(PlanSpeedLimit(standing.plan, RobotShape{}, o, StoppingModel{}), o.narrow_speed_mps);
  // A caregiver's narrow clearance of the pass clearance: never.
  PassingOptions never;
  never.narrow_clearance_m = never.pass_clearance_m;
  EXPECT_FALSE(Choose(scan, never, 0.0).plan.gap);
}

TEST(WayPast, ANarrowWayIsNeverNarrowerForSomeoneWalking) {
  // The same gap with a person standing in it (tracked, moving): people keep the full
  // clearance, so there is no narrow way past them.
  std::vector<cv::Point2d> scan = Scan(1.3, BarrierWithAGap());
  Plan p;
  p.corridor = EstimateCorridor(scan, WallCenteringOptions{});
  p.walls = WallReturns(scan, p.corridor, 0.08);
  std::vector<int> owners(scan.size(), -1);
  std::vector<Track> tracks(1);
  tracks[0].returns = 5;
  tracks[0].velocity_mps = {0.0, 0.5};  // Crossing, not coming.
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (scan[i].x > 2.9 && scan[i].y > 0.6 && scan[i].y < 0.8) owners[i] = 0;
  }
  const std::vector<bool> moving = {true};
  PassInputs in;
  in.points = &scan;
  in.walls = &p.walls;
  in.owners = &owners;
  in.tracks = &tracks;
  in.moving = &moving;
  in.corridor = p.corridor;
  in.line_m = p.corridor.centre_offset_m.value_or(0);
  in.speed_mps = 0;
  // The returns at the gap's left edge are that person's: 0.3 m from them leaves no way.
  ASSERT_GT(std::count(owners.begin(), owners.end(), 0), 2);
  EXPECT_FALSE(ChooseWayPast(in, RobotShape{}, PassingOptions{}).gap);
}

TEST(WayPast, SomethingTooCloseToGetAroundInTimeLeavesNoGap) {
  // 0.6 m ahead, in the middle: the lanes beside it cannot be reached before it.
  const Plan p = Choose(Scan(1.4, {{{0.75, 0.0}, 0.2}}));
  EXPECT_FALSE(p.plan.gap);
}

// Someone in the middle x_m ahead walking toward the robot at 1 m/s, already tracked, in a
// corridor half_width either side: the inputs the controller would give the gap choice.
struct Oncoming {
  std::vector<cv::Point2d> points;
  CorridorEstimate corridor;
  std::vector<bool> walls;
  std::vector<int> owners;
  std::vector<Track> tracks;
  std::vector<bool> moving = {true};

  // `also`: things standing still (not tracked).
  Oncoming(double half_width, double x_m, const std::vector<Disc>& also = {}) {
    std::vector<Disc> discs = {{{x_m, 0.0}, 0.25}};
    discs.insert(discs.end(), also.begin(), also.end());
    points = Scan(half_width, discs);
    corridor = EstimateCorridor(points, WallCenteringOptions{});
    walls = WallReturns(points, corridor, 0.08);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const bool person = std::hypot(points[i].x - x_m, points[i].y) < 0.4;
      owners.push_back(walls[i] || !person ? -1 : 0);
    }
    Track person;
    person.position_m = {x_m, 0.0};
    person.velocity_mps = {-1.0, 0.0};
    person.hits = 10;
    person.returns = static_cast<int>(std::count(owners.begin(), owners.end(), 0));
    tracks = {person};
  }
  PassPlan Choose(const PassingOptions& o = {}) const {
    PassInputs in;
    in.points = &points;
    in.walls = &walls;
    in.owners = &owners;
    in.tracks = &tracks;
    in.moving = &moving;
    in.corridor = corridor;
    in.line_m = corridor.centre_offset_m.value_or(0);
    in.speed_mps = 0.35;
    return ChooseWayPast(in, RobotShape{}, o);
  }
};

TEST(WayPast, SomeoneComingIsPassedOnTheKeepSide) {
  const Oncoming person(1.4, 5.0);
  for (const int keep : {-1, +1}) {
    PassingOptions o;
    o.keep_side = keep;
    const PassPlan plan = person.Choose(o);
    ASSERT_TRUE(plan.gap) << keep;
    EXPECT_TRUE(plan.oncoming);
    EXPECT_GT(plan.target_m * keep, 0.25 + 0.3 + 0.17 - 0.03) << keep;
    EXPECT_LT(plan.nearest_person_m, 5.0);
  }
}

TEST(WayPast, SomeoneComingWithNoRoomToPassIsWaitedForStandingAside) {
  // A 1.6 m corridor: no way past someone walking down its middle with 0.3 m to spare.
  const PassPlan plan = Oncoming(0.8, 2.0).Choose();
  EXPECT_FALSE(plan.gap);
  EXPECT_TRUE(plan.blocker_moving);  // Said as "Waiting for someone to pass".
  EXPECT_LT(plan.target_m, -0.1);    // Standing aside to the keep side (right) meanwhile.
  // Slowing as they come: 2 m off at 1 m/s counts as 1 m.
  EXPECT_NEAR(plan.free_ahead_m, 2.0 - 0.25 - 1.0, 0.05);
  EXPECT_LT(PlanSpeedLimit(plan, RobotShape{}, PassingOptions{}, StoppingModel{}), 0.35);
}

TEST(WayPast, WhatIsTooFewReturnsForAPersonIsNotSaidToBeSomeoneWalking) {
  // The same no-way-past, but what the tracker follows as walking is single returns (a wall seen
  // edge on, its returns jittering along it): "Something is in the way", not "Waiting for
  // someone to pass".
  Oncoming phantom(0.8, 2.0);
  ASSERT_GE(phantom.tracks[0].returns, 3) << "the person is not seen as a person";
  phantom.tracks[0].returns = 2;
  const PassPlan plan = phantom.Choose();
  EXPECT_FALSE(plan.gap);
  EXPECT_FALSE(plan.blocker_moving);
  phantom.tracks[0].returns = 3;
  EXPECT_TRUE(phantom.Choose().blocker_moving);
}

TEST(WayPast, StandingAsideForSomeoneComingNeverCutsAcrossWhatIsBeside) {
  // No room to pass someone coming down a 1.6 m corridor, and a bin just ahead on the right:
  // standing aside to the right would cross in front of it (a random world found that).
  const PassPlan free_side = Oncoming(0.8, 2.5).Choose();
  ASSERT_FALSE(free_side.gap);
  EXPECT_LT(free_side.target_m, -0.1);
  const PassPlan plan = Oncoming(0.8, 2.5, {{{0.5, -0.55}, 0.15}}).Choose();
  ASSERT_FALSE(plan.gap);
  EXPECT_GE(plan.target_m, 0.0);  // It holds its lane.
}

TEST(WayPast, WithSomeoneComingWhatIsNearIsPlannedFirst) {
  // Someone coming down the middle of a 2.8 m corridor, and beyond where they are now two
  // bins against the walls: past both bins and the person at once there is no place, but the
  // person comes first; the keep side (right) is taken for them.
  const Oncoming person(1.4, 3.2, {{{3.7, 1.15}, 0.2}, {{3.7, -1.15}, 0.2}});
  const PassPlan plan = person.Choose();
  ASSERT_TRUE(plan.gap);
  EXPECT_LT(plan.target_m, -(0.25 + 0.3 + 0.17 - 0.03));
  // With nobody coming, the same bins leave the middle alone.
  const Plan bins = Choose(Scan(1.4, {{{3.7, 1.15}, 0.2}, {{3.7, -1.15}, 0.2}}));
  EXPECT_TRUE(bins.plan.gap);
  EXPECT_NEAR(bins.plan.from_line_m, 0.0, 0.05);
}

TEST(WayPast, ThingsStandingStillArePassedOneAtATimeWhenThereIsAWayOnBeyond) {
  // A bin 1.2 m ahead on the right and another 3.6 m ahead on the left of a 2.8 m corridor:
  // no one lane passes both, but past the near one (on its left) there is a way on, seen,
  // past the far one (on its right). CSAIL's floor plan had this just after a turn: a block's
  // corner on one side, a chair on the other.
  const std::vector<Disc> bins = {{{1.2, -0.45}, 0.15}, {{3.6, 0.45}, 0.2}};
  // On the move there is no one lane: it holds its lane, and the speed limit brings it to a
  // stand short of the near bin; held standing, it goes round one bin, then the other.
  EXPECT_FALSE(Choose(Scan(1.4, bins)).plan.gap);
  const Plan p = Choose(Scan(1.4, bins), {}, 0.0);
  ASSERT_TRUE(p.plan.gap);
  EXPECT_GT(p.plan.target_m, -0.3 + 0.17 + 0.3 - 0.02);  // Left of the near bin, with room.
  EXPECT_EQ(p.plan.side, PassSide::kObstacleRight);
  EXPECT_TRUE(p.plan.one_at_a_time);
  // Under way along it, it holds: at its first step (0.1 m/s) the same way (on the CSAIL
  // floor plan it was lost there, the robot went on in its lane and stood short again).
  EXPECT_FALSE(Choose(Scan(1.4, bins), {}, 0.1).plan.gap);
  const Plan going = Choose(Scan(1.4, bins), {}, 0.1, true);
  ASSERT_TRUE(going.plan.gap);
  EXPECT_NEAR(going.plan.target_m, p.plan.target_m, 0.05);
  EXPECT_TRUE(going.plan.one_at_a_time);
  // Only the far one: straight past it on the right; only the near one: on its left.
  EXPECT_LT(Choose(Scan(1.4, {bins[1]})).plan.target_m, 0.25 - 0.17 - 0.3 + 0.02);
  EXPECT_GT(Choose(Scan(1.4, {bins[0]})).plan.target_m, 0.0);

  // Too near to get round with the pass clearance at the passing angle: it waits.
  EXPECT_FALSE(Choose(Scan(1.4, {{{0.6, -0.35}, 0.15}, bins[1]}), {}, 0.0).plan.gap);

  // A near bin with a wall across 3.5 m on (the corridor's end, say): past the bin there is
  // no way on, so there is no gap, as wall to wall. Nor is the stretch of wall hidden behind
  // the bin a way on: the laser does not see it (here the returns it does see leave a lane
  // past the bin's shadow that looks free).
  std::vector<Disc> end = {{{1.5, -0.35}, 0.3}};
  for (double y = -1.35; y <= 1.35; y += 0.1) end.push_back({{3.5, y}, 0.06});
  EXPECT_FALSE(Choose(Scan(1.4, end), {}, 0.0).plan.gap);
  end[0] = bins[0];
  EXPECT_FALSE(Choose(Scan(1.4, end), {}, 0.0).plan.gap);
}

TEST(WayPast, HeldStandingItMayLeaveSteeper) {
  // A bin just ahead and a little right: moving at the guiding speed it is too late to get
  // round it at 30 degrees; standing, it turns on the spot first and leaves at 50.
  const std::vector<cv::Point2d> points = Scan(1.4, {{{0.9, -0.2}, 0.2}});
  const Plan moving = Choose(points, {}, 0.35);
  EXPECT_FALSE(moving.plan.gap);
  EXPECT_FALSE(moving.plan.steep);
  const Plan standing = Choose(points, {}, 0.0);
  ASSERT_TRUE(standing.plan.gap);
  EXPECT_TRUE(standing.plan.steep);
  EXPECT_GT(standing.plan.target_m, 0.0 + 0.17 + 0.3 - 0.03);
}

TEST(WayPast, ItsOwnLaneIsTheWayItFaces) {
  // Turned 30 degrees right to pass, with a box's corner ahead in the corridor's lane but
  // off the way it is going: nothing holds it back (a random world held it there forever).
  const double yaw = -30 * std::numbers::pi / 180;
  const std::vector<cv::Point2d> points = Scan(1.4, {{{0.75, 0.3}, 0.15}}, {0, 0}, yaw);
  const CorridorEstimate corridor = EstimateCorridor(points, WallCenteringOptions{});
  const std::vector<bool> walls = WallReturns(points, corridor, 0.08);
  PassInputs in;
  in.points = &points;
  in.walls = &walls;
  in.corridor = corridor;
  in.heading_rad = -yaw;
  in.speed_mps = 0.2;
  const PassPlan turned = ChooseWayPast(in, RobotShape{}, PassingOptions{});
  EXPECT_GT(turned.free_ahead_m, 2.0);
  // Facing along the corridor, the same box is in its way.
  const std::vector<cv::Point2d> ahead = Scan(1.4, {{{0.75, 0.15}, 0.15}});
  const Plan straight = Choose(ahead);
  EXPECT_LT(straight.plan.free_ahead_m, 0.8);
}

TEST(PeopleTracker, TellsSomeoneWalkingFromABoxWalkedPast) {
  PeopleTracker tracker;
  std::vector<int> owners;
  // The robot walks along +x at 0.35 m/s; a box stands at x = 4, a person walks from x = 8
  // toward it at 1 m/s, 0.8 m to its left.
  for (int k = 0; k <= 30; ++k) {
    const double t = 0.1 * k;
    const Pose2d robot{0.35 * t, 0, 0};
    const cv::Point2d person(7.0 - 1.0 * t, 0.8);
    std::vector<cv::Point2d> points =
        Scan(1.4, {{cv::Point2d(4.0, -0.3) - cv::Point2d(robot.x_m, 0), 0.25},
                   {person - cv::Point2d(robot.x_m, 0), 0.25}});
    const CorridorEstimate corridor = EstimateCorridor(points, WallCenteringOptions{});
    owners = tracker.Update(t, robot, points, WallReturns(points, corridor, 0.08));
  }
  int box = -1, walker = -1;
  for (std::size_t i = 0; i < tracker.tracks().size(); ++i) {
    const Track& tr = tracker.tracks()[i];
    if (cv::norm(tr.position_m - cv::Point2d(4.0, -0.3)) < 0.4) box = static_cast<int>(i);
    if (cv::norm(tr.position_m - cv::Point2d(4.0, 0.8)) < 0.4) walker = static_cast<int>(i);
  }
  ASSERT_GE(box, 0);
  ASSERT_GE(walker, 0);
  const Track& b = tracker.tracks()[static_cast<std::size_t>(box)];
  const Track& w = tracker.tracks()[static_cast<std::size_t>(walker)];
  EXPECT_FALSE(tracker.Moving(b));
  EXPECT_LT(cv::norm(b.velocity_mps), 0.2);
  EXPECT_TRUE(tracker.Moving(w));
  EXPECT_NEAR(w.velocity_mps.x, -1.0, 0.15);
  EXPECT_NEAR(w.velocity_mps.y, 0.0, 0.15);
  EXPECT_NE(b.id, w.id);
  // Each return of the walker belongs to its track.
  int owned = 0;
  for (int o : owners) owned += o == walker ? 1 : 0;
  EXPECT_GT(owned, 5);
}

TEST(PeopleTracker, ForgetsWhatIsGoneAndDoesNotTrackWalls) {
  PeopleTracker tracker;
  const std::vector<cv::Point2d> person = Scan(1.4, {{{2.0, 0.0}, 0.25}});
  const CorridorEstimate corridor = EstimateCorridor(person, WallCenteringOptions{});
  tracker.Update(0.0, {}, person, WallReturns(person, corridor, 0.08));
  ASSERT_EQ(tracker.tracks().size(), 1u);  // The walls are skipped.
  const std::vector<cv::Point2d> empty;
  tracker.Update(0.5, {}, empty, {});
  EXPECT_EQ(tracker.tracks().size(), 1u);
  tracker.Update(1.6, {}, empty, {});
  EXPECT_TRUE(tracker.tracks().empty());
  // A long run of returns (a wall not fitted) is a structure, not a person.
  std::vector<cv::Point2d> wall;
  for (double x = 0.5; x < 3.0; x += 0.05) wall.push_back({x, 0.6});
  tracker.Update(2.0, {}, wall, std::vector<bool>(wall.size(), false));
  EXPECT_TRUE(tracker.tracks().empty());
}

}  // namespace
}  // namespace idog::nav
