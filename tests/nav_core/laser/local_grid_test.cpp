// The laser's free space kept between scans: rays clear, returns mark, marks fade, people are
// swept along their motion, and the grid moves with the robot keeping what it knew.
#include "nav_core/laser/local_grid.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace idog::nav {
namespace {

// These scans hold a few returns, not a whole scan: the beams without one are not taken for
// beams that found nothing.
LocalGridOptions Partial() {
  LocalGridOptions o;
  o.no_return_clear_m = 0;
  return o;
}

// A scan from a robot at (x, y, yaw) of one wall across the way at `wall_x` (odometry frame),
// as returns every 0.02 m from -1 to 1 m across, in the robot frame.
std::vector<cv::Point2d> WallAcross(double wall_x, double robot_x) {
  std::vector<cv::Point2d> r;
  for (double y = -1; y <= 1.0001; y += 0.02) r.push_back({wall_x - robot_x, y});
  return r;
}

TEST(LocalGrid, ReturnsMarkAndRaysClear) {
  LocalGrid grid(Partial());
  grid.AddScan(0, 0, 0, 0, WallAcross(2.0, 0), {});
  EXPECT_TRUE(grid.Marked({2.0, 0.0}));
  EXPECT_TRUE(grid.Marked({2.0, 0.5}));
  EXPECT_FALSE(grid.Marked({1.0, 0.0}));
  EXPECT_TRUE(grid.Seen({1.0, 0.0}));    // A ray went through it.
  EXPECT_FALSE(grid.Seen({3.0, 0.0}));   // Behind the wall: never seen.
  EXPECT_FALSE(grid.Seen({-2.0, 0.0}));  // Behind the robot.
  // From the wall's face, less the cell's half-diagonal.
  EXPECT_NEAR(grid.Clearance({1.0, 0.0}), 1.0, 0.08);
  EXPECT_NEAR(grid.Clearance({2.0, 0.0}), 0.0, 1e-9);
}

TEST(LocalGrid, BehindWhatIsSeenIsNotFreeSpace) {
  // A box's face 2 m ahead, 0.5 m across: its sides and depth are not seen from here.
  std::vector<cv::Point2d> face;
  for (double y = -0.25; y <= 0.2501; y += 0.01) face.push_back({2.0, y});
  LocalGrid grid(Partial());
  grid.AddScan(0, 0, 0, 0, face, {});
  EXPECT_TRUE(grid.Shadowed({2.2, 0.0}));
  EXPECT_FALSE(grid.Shadowed({1.5, 0.0}));
  EXPECT_FALSE(grid.Shadowed({2.6, 0.0}));  // Farther than shadow_m behind it.
  // Beside where its side may be, the way is no wider than if the box were 0.4 m deep.
  EXPECT_LT(grid.Clearance({2.3, -0.45}), 0.2);
  EXPECT_FALSE(grid.Marked({2.2, 0.0}));
}

TEST(LocalGrid, AThingTakenAwayIsClearedByTheRaysThroughIt) {
  LocalGrid grid(Partial());
  grid.AddScan(0, 0, 0, 0, WallAcross(2.0, 0), {});
  ASSERT_TRUE(grid.Marked({2.0, 0.0}));
  // The wall is gone: the laser now sees one 4 m away.
  grid.AddScan(0.1, 0, 0, 0, WallAcross(4.0, 0), {});
  EXPECT_FALSE(grid.Marked({2.0, 0.0}));  // Several rays through it, half a mark each.
  EXPECT_TRUE(grid.Marked({4.0, 0.0}));
}

TEST(LocalGrid, OneGrazingRayDoesNotForgetAThing) {
  LocalGridOptions o = Partial();
  o.clear_step = 0.4;
  LocalGrid grid(o);
  grid.AddScan(0, 0, 0, 0, {{2.0, 0.0}}, {});
  ASSERT_TRUE(grid.Marked({2.0, 0.0}));
  grid.AddScan(0.1, 0, 0, 0, {{3.0, 0.0}}, {});  // One ray through it.
  EXPECT_TRUE(grid.Marked({2.0, 0.0}));
  grid.AddScan(0.2, 0, 0, 0, {{3.0, 0.0}}, {});  // And another: gone.
  EXPECT_FALSE(grid.Marked({2.0, 0.0}));
}

TEST(LocalGrid, WhatIsNotSeenAgainFades) {
  LocalGridOptions o = Partial();
  o.memory_s = 4;
  LocalGrid grid(o);
  grid.AddScan(0, 0, 0, 0, {{1.0, 1.0}}, {});
  // Later scans see elsewhere (behind the robot now, say): the mark stays for a while...
  grid.AddScan(1.5, 0, 0, 0, {{-0.5, -1.0}}, {});
  EXPECT_TRUE(grid.Marked({1.0, 1.0}));
  EXPECT_TRUE(grid.Seen({1.0, 1.0}));
  // ...then is forgotten (its mark falls below half after half its memory).
  grid.AddScan(2.5, 0, 0, 0, {{-0.5, -1.0}}, {});
  EXPECT_FALSE(grid.Marked({1.0, 1.0}));
  grid.AddScan(4.5, 0, 0, 0, {{-0.5, -1.0}}, {});
  EXPECT_FALSE(grid.Seen({1.0, 1.0}));
}

TEST(LocalGrid, SomeoneWalkingIsSweptAlongTheirWayNotMarked) {
  LocalGrid grid(Partial());
  // A person's returns 2 m ahead, flagged as a walking track's.
  const std::vector<cv::Point2d> person{{2.0, -0.05}, {2.0, 0.0}, {2.0, 0.05}};
  grid.AddScan(0, 0, 0, 0, person, {true, true, true});
  EXPECT_FALSE(grid.Marked({2.0, 0.0}));
  // Walking across to the left at 1 m/s: where they will be in the next two seconds is kept
  // clear of plans, where they came from is not.
  grid.SweepPeople({{{2.0, 0.0}, {0.0, 1.0}, 0.25}}, 2.0);
  EXPECT_TRUE(grid.Swept({2.0, 0.0}));
  EXPECT_TRUE(grid.Swept({2.0, 1.5}));
  EXPECT_FALSE(grid.Swept({2.0, -0.6}));
  EXPECT_LT(grid.Clearance({2.0, 1.0}), 0.01);
  EXPECT_GT(grid.Clearance({2.0, -1.0}), 0.6);
  // The next sweep replaces the last one: they stopped.
  grid.SweepPeople({}, 2.0);
  EXPECT_FALSE(grid.Swept({2.0, 1.5}));
}

TEST(LocalGrid, MovesWithTheRobotAndKeepsWhatItKnew) {
  LocalGridOptions o = Partial();
  o.size_m = 6;
  LocalGrid grid(o);
  grid.AddScan(0, 0, 0, 0, {{1.5, 0.5}}, {});
  const cv::Point2d first = grid.origin();
  // Down the corridor (yaw 0): half a metre on, within an eighth of the middle, the grid stays.
  grid.AddScan(0.1, 0.5, 0, 0, {{1.5, -0.5}}, {});
  EXPECT_EQ(grid.origin(), first);
  grid.AddScan(0.2, 4.0, 0, 0, {{2.0, -0.5}}, {});
  EXPECT_NE(grid.origin(), first);
  EXPECT_TRUE(grid.Marked({1.5, 0.5}));  // Kept: it is still within the grid.
  EXPECT_TRUE(grid.Marked({2.0, -0.5}));
  EXPECT_TRUE(grid.Marked({6.0, -0.5}));
  // Far past it: it has left the grid, and there nothing is.
  grid.AddScan(0.3, 12.0, 0, 0, {{2.0, -0.5}}, {});
  EXPECT_FALSE(grid.Marked({1.5, 0.5}));
  EXPECT_EQ(grid.Clearance({1.5, 0.5}), grid.far_m());
}

TEST(LocalGrid, ReturnsAreWhereTheRobotsPoseSaysTheyAre) {
  LocalGrid grid(Partial());
  // Facing +y from (1, 1): a return 2 m ahead is at (1, 3).
  grid.AddScan(0, 1, 1, std::numbers::pi / 2, {{2.0, 0.0}}, {});
  EXPECT_TRUE(grid.Marked({1.0, 3.0}));
  EXPECT_TRUE(grid.Seen({1.0, 2.0}));
  EXPECT_FALSE(grid.Marked({3.0, 1.0}));
}

TEST(LocalGrid, ABeamWithNoReturnSawNothingAlongIt) {
  // A whole scan with one return straight ahead at 3 m: every other beam found nothing within
  // the laser's range, and the space along them is seen free (down a long corridor the laser
  // sees nothing straight ahead, and that is free space, not unknown).
  LocalGrid grid;
  grid.AddScan(0, 0, 0, 0, {{3.1, 0.0}}, {});
  EXPECT_TRUE(grid.Marked({3.1, 0.0}));
  EXPECT_TRUE(grid.Seen({2.0, 1.0}));
  EXPECT_TRUE(grid.Seen({0.0, -2.0}));                      // 90 degrees to the right.
  EXPECT_FALSE(grid.Seen({-2.0, 0.0}));                     // Behind: outside the 240 degrees.
  EXPECT_FALSE(grid.Seen({4.5, 2.0}));                      // Beyond no_return_clear_m.
  EXPECT_FALSE(grid.Shadowed({2.9, 0.0}));
}

TEST(LocalGrid, ABeamLostAmongReturnsDoesNotClearThroughTheWall) {
  // A wall 1 m to the left seen by every beam from 60 to 120 degrees but one (a drop-out at
  // 90 degrees): the lost beam clears no further than its neighbours found the wall.
  std::vector<cv::Point2d> wall;
  for (int k = 171; k <= 341; ++k) {  // Beams 60 to 120 degrees left of ahead.
    if (k == 256) continue;
    const double a = (k - 0) * 360.0 / 1024 * std::numbers::pi / 180;
    wall.push_back({0.1 + std::cos(a) / std::sin(a), 1.0});
  }
  LocalGrid grid;
  grid.AddScan(0, 0, 0, 0, wall, {});
  EXPECT_TRUE(grid.Marked({0.1, 1.0}));
  EXPECT_FALSE(grid.Seen({0.1, 1.6}));  // Behind the wall: not seen through the drop-out.
  EXPECT_TRUE(grid.Seen({0.1, 0.5}));
}

TEST(LocalGrid, HostileReturnsAreIgnored) {
  LocalGrid grid(Partial());
  const double nan = std::nan("");
  grid.AddScan(0, 0, 0, 0, {{nan, 0.0}, {1e300, 1e300}, {-1e12, 3.0}, {1.0, 0.0}}, {});
  EXPECT_TRUE(grid.Marked({1.0, 0.0}));
  EXPECT_TRUE(LocalGridOptions{}.Validate().ok());
  LocalGridOptions bad;
  bad.cell_m = 0.001;
  EXPECT_FALSE(bad.Validate().ok());
}

}  // namespace
}  // namespace idog::nav
