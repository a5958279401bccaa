// The way past in the laser's free space, in drawn places: a box between two walls, a box at a
// side corridor's mouth, a thing across from a niche, a passage too narrow for two, a way shut.
// Each place is drawn as wall segments, seen by a simulated URG-04LX scan (laser_scenes.hpp)
// from the robot, and the path found is checked against the drawing itself,
// not the grid: the robot's disc and the user's keep their clearances from the real walls.
#include "nav_core/guide/free_space.hpp"
#include "tests/nav_core/laser/laser_scenes.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace idog::nav {
namespace {

using scenes::BoxSides;
using scenes::Segment;

double Clearance(cv::Point2d p, const std::vector<Segment>& world) {
  return scenes::DistanceToSegments(p, world);
}

std::vector<Segment> Join(std::vector<Segment> a, const std::vector<Segment>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

struct Result {
  std::optional<FreeSpacePath> path;  // The first plan, from the start.
  bool single_file = false;           // Any plan on the way was.
  int single_file_steps = 0, steps = 0;
  bool stopped = false;               // A plan on the way found no way.
  double robot_min = 1e9, user_min = 1e9;  // Against the drawing, along the way walked.
  double most_left = -1e9, most_right = 1e9;
};

// The robot walks the way planned from (0, start_y) facing +x, down a corridor along x whose
// line of travel is y = line_y: each 0.1 m it scans, plans and takes the next station's place,
// for `steps` steps. The user walks beside it (handle's place) or, in single file, 0.75 m back
// along its path.
Result Walk(const std::vector<Segment>& world, int user_side, double start_y = 0,
            double line_y = 0, int steps = 45) {
  PassingOptions p;
  p.user_side = user_side;
  const RobotShape robot;
  const FreeSpaceOptions o;
  LocalGrid grid;
  Pose2d pose{0, start_y, 0};
  std::vector<cv::Point2d> trail{{pose.x_m, pose.y_m}};
  Result r;
  for (int k = 0; k < steps; ++k) {
    grid.AddScan(0.1 * k, pose.x_m, pose.y_m, pose.yaw_rad,
                 scenes::ScanSegments(world, {pose.x_m, pose.y_m}, pose.yaw_rad), {});
    FreeSpaceQuery q;
    q.pose = pose;
    q.heading_rad = -pose.yaw_rad;
    q.line_m = line_y - pose.y_m;
    q.tan_steepest = std::tan(DegToRad(p.max_pass_deg));
    const std::optional<FreeSpacePath> path =
        PlanInFreeSpace(grid, q, robot, p, o, StoppingModel{}, 0.35);
    if (k == 0) r.path = path;
    if (!path) {
      r.stopped = true;
      return r;
    }
    r.single_file = r.single_file || path->single_file;
    r.single_file_steps += path->single_file ? 1 : 0;
    ++r.steps;
    const cv::Point2d next(pose.x_m + o.step_m, pose.y_m + path->across_m[1]);
    pose.yaw_rad = std::atan2(next.y - pose.y_m, next.x - pose.x_m);
    pose.x_m = next.x;
    pose.y_m = next.y;
    trail.push_back(next);
    r.robot_min = std::min(r.robot_min, Clearance(next, world) - robot.radius_m);
    cv::Point2d user(next.x - p.user_behind_m, next.y + user_side * p.user_beside_m);
    if (path->single_file) {
      const std::size_t back = std::min<std::size_t>(trail.size() - 1, 7);
      user = trail[trail.size() - 1 - back];
    }
    r.user_min = std::min(r.user_min, Clearance(user, world) - p.user_width_m / 2);
    r.most_left = std::max(r.most_left, next.y);
    r.most_right = std::min(r.most_right, next.y);
  }
  return r;
}

// Two walls along x at y = +-half_width, from x = -2 to 8, with gaps [from, to) on the left.
std::vector<Segment> Corridor(double half_width, double gap_from = 1e9, double gap_to = 1e9) {
  std::vector<Segment> w{{{-2, -half_width}, {8, -half_width}}};
  if (gap_from < 8) {
    w.push_back({{-2, half_width}, {gap_from, half_width}});
    w.push_back({{gap_to, half_width}, {8, half_width}});
  } else {
    w.push_back({{-2, half_width}, {8, half_width}});
  }
  return w;
}

TEST(FreeSpace, ABoxBetweenTwoWallsIsPassedWithTheUsersRoom) {
  // 3.2 m wide, a 0.5 m box in the middle 2.5 m ahead, the user on the right: the robot goes
  // round it, the user beside it, each with room.
  const Result r = Walk(Join(Corridor(1.6), BoxSides(2.5, 0, 0.5, 0.5)), -1);
  ASSERT_TRUE(r.path);
  EXPECT_FALSE(r.stopped);
  EXPECT_FALSE(r.single_file);
  EXPECT_TRUE(r.most_left > 0.4 || r.most_right < -0.4);
  EXPECT_GE(r.robot_min, 0.1);
  EXPECT_GE(r.user_min, 0.1);
  EXPECT_GT(std::abs(r.path->farthest_from_line_m), 0.3);
}

TEST(FreeSpace, AtASideCorridorsMouthTheWayGoesBeyondTheWallsLine) {
  // 1.6 m wide; a side corridor opens on the left from 0.6 to 3.6 m; a box 0.8 m across
  // against the right wall at 2.7 m leaves 0.8 m between it and the left wall's line, less than
  // the band between the walls needs (the robot 0.47 m from the box, 0.44 m from the wall): the
  // way past is through the mouth, the user on the left in it beside the robot (or behind it
  // where the mouth's corners leave no room beside).
  constexpr double kBand = 0.8 - 0.17 - 0.12 - 0.15;
  std::vector<Segment> world = Join(Corridor(0.8, 0.6, 3.6), BoxSides(2.7, -0.4, 0.5, 0.8));
  world.push_back({{0.6, 0.8}, {0.6, 4.0}});  // The side corridor's walls.
  world.push_back({{3.6, 0.8}, {3.6, 4.0}});
  // The line of travel leaves the user on the left their room from the wall (UserRoomShift).
  const Result left = Walk(world, +1, -0.15, -0.15);
  ASSERT_TRUE(left.path);
  EXPECT_FALSE(left.stopped);
  EXPECT_GE(left.robot_min, 0.1);
  EXPECT_GE(left.user_min, 0.1);
  EXPECT_GT(left.most_left, kBand);
  // The user on the right would be squeezed against the box: single file, through the mouth.
  const Result right = Walk(world, -1, 0.15, 0.15);
  ASSERT_TRUE(right.path);
  EXPECT_FALSE(right.stopped);
  EXPECT_GT(right.most_left, kBand);
  EXPECT_GE(right.robot_min, 0.1);
  EXPECT_GE(right.user_min, 0.1);
}

TEST(FreeSpace, TheUserStepsIntoANicheToPassAThing) {
  // 1.4 m wide, a niche 0.6 m deep on the right from 1.5 to 4 m, a 0.3 m thing against the left
  // wall at 2.75 m: the robot keeps clear of it, the user on the right goes by in the niche.
  std::vector<Segment> world{{{-2, 0.7}, {8, 0.7}},   {{-2, -0.7}, {1.5, -0.7}},
                             {{1.5, -0.7}, {1.5, -1.3}}, {{1.5, -1.3}, {4.0, -1.3}},
                             {{4.0, -1.3}, {4.0, -0.7}}, {{4.0, -0.7}, {8, -0.7}}};
  world = Join(world, BoxSides(2.75, 0.4, 0.3, 0.3));
  const Result r = Walk(world, -1, 0.15, 0.15);
  ASSERT_TRUE(r.path);
  EXPECT_FALSE(r.stopped);
  // Beside the robot most of the way (behind it for a step or two where the niche's mouth and
  // the thing leave no room for both at once).
  EXPECT_LE(r.single_file_steps, r.steps / 5);
  EXPECT_GE(r.robot_min, 0.1);
  EXPECT_GE(r.user_min, 0.1);
  EXPECT_LT(r.most_right, -0.15);  // Toward the niche, away from the thing.
}

TEST(FreeSpace, APassageTooNarrowForTwoIsSingleFileAndSlow) {
  // 0.9 m wall to wall: the robot fits, and the user behind it, not beside.
  const Result r = Walk(Corridor(0.45), -1, 0, 0, 35);
  ASSERT_TRUE(r.path);
  EXPECT_FALSE(r.stopped);
  EXPECT_TRUE(r.path->single_file);
  EXPECT_GE(r.robot_min, 0.1);
  EXPECT_GE(r.user_min, 0.1);  // Their wider disc, along the robot's path.
  EXPECT_LT(r.path->clearance_m, 0.3);
  EXPECT_LT(r.path->speed_limit_mps, 0.35);
  EXPECT_GE(r.path->speed_limit_mps, 0.1);
}

TEST(FreeSpace, NoWayWhereTheRobotCannotPassWithTheLeastClearance) {
  // 1.2 m wide, a box 0.6 m across in the middle: 0.3 m each side, less than the robot's disc
  // with 0.1 m on both sides of it.
  EXPECT_FALSE(Walk(Join(Corridor(0.6), BoxSides(2.0, 0, 0.6, 0.6)), -1).path);
  // A wall across: no way on at all.
  EXPECT_FALSE(Walk(Join(Corridor(1.0), {{{2.0, -1.0}, {2.0, 1.0}}}), -1).path);
}

TEST(FreeSpace, NothingInTheWayKeepsTheLineAtTheSetSpeed) {
  const Result r = Walk(Corridor(1.3), -1, 0.0, 0.2);
  ASSERT_TRUE(r.path);
  EXPECT_FALSE(r.path->single_file);
  EXPECT_DOUBLE_EQ(r.path->clearance_m, 0.3);
  EXPECT_DOUBLE_EQ(r.path->speed_limit_mps, 0.35);
  EXPECT_NEAR(r.path->across_m.back(), 0.2, 0.051);  // To the line of travel and along it.
}

TEST(FreeSpace, WhatTheLaserHasNotSeenIsNoWayOn) {
  // The robot faces a wall 1 m ahead with a way on behind it to the right, unseen from here
  // (it lies behind the robot's own shoulder): no way is planned into it.
  std::vector<Segment> world{{{1.0, -3}, {1.0, 3}}};
  const Result r = Walk(world, -1);
  EXPECT_FALSE(r.path);
}

TEST(FreeSpace, ClearanceBySpeed) {
  const PassingOptions p;
  const FreeSpaceOptions o;
  const StoppingModel stop;
  EXPECT_DOUBLE_EQ(SpeedForClearance(0.3, p, o, stop, 0.35), 0.35);
  EXPECT_DOUBLE_EQ(SpeedForClearance(0.1, p, o, stop, 0.35), 0.1);  // A crawl at the least.
  double last = 0;
  for (double c = 0.1; c < 0.295; c += 0.01) {  // Below pass_clearance_m.
    const double v = SpeedForClearance(c, p, o, stop, 0.35);
    EXPECT_GE(v, last);
    // It stops within the clearance beyond the least (above the crawl).
    if (v > o.crawl_mps) {
      EXPECT_LE(stop.DistanceM(v), c - p.min_clearance_m + 1e-9);
    }
    last = v;
  }
  EXPECT_TRUE(o.Validate().ok());
}

}  // namespace
}  // namespace idog::nav
