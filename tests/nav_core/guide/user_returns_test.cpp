// The laser's returns from the user's own body (UserReturns): the person beside the robot, seen
// by a URG at its front, is not an obstacle; a wall or a thing that runs on beyond their place is.
#include "nav_core/guide/user_returns.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "tests/nav_core/laser/laser_scenes.hpp"

namespace idog::nav {
namespace {

// A URG-04LX 0.1 m ahead of the robot's centre: what it sees of discs and of a wall at
// y = wall_y (none when 0), as returns in the robot's frame, in the scan's order.
std::vector<cv::Point2d> Seen(const std::vector<scenes::Disc>& discs, double wall_y = 0) {
  std::vector<cv::Point2d> points;
  const cv::Point2d laser(0.1, 0);
  for (double a = -120; a <= 120; a += 360.0 / 1024) {
    const double ar = a * std::numbers::pi / 180;
    const cv::Point2d d(std::cos(ar), std::sin(ar));
    double best = 5.6;
    if (wall_y != 0 && d.y * wall_y > 1e-9) best = std::min(best, wall_y / d.y);
    best = scenes::NearestDisc(laser, d, discs, best);
    if (best < 5.6) points.push_back(laser + d * best);
  }
  return points;
}

int Count(const std::vector<bool>& v) {
  int n = 0;
  for (bool b : v) n += b ? 1 : 0;
  return n;
}

const PassingOptions kRight;  // The user on the right, 0.45 m across, 0.25 m back, 0.5 m wide.

TEST(UserReturns, TheUserBesideIsTheirsAWallThroughTheirPlaceIsNot) {
  const UserZone zone = ZoneOfUser(kRight, 0.17, false);
  // The user where the handle holds them: the laser sees the front of their body.
  const scenes::Disc user{{-0.25, -0.45}, 0.25};
  const std::vector<cv::Point2d> alone = Seen({user});
  ASSERT_GT(alone.size(), 10u);  // They are in the scan (100-120 degrees right).
  EXPECT_EQ(Count(UserReturns(alone, zone)), static_cast<int>(alone.size()));
  // A step behind their place and turned a little: still them.
  const std::vector<cv::Point2d> late = Seen({{{-0.45, -0.5}, 0.25}});
  EXPECT_EQ(Count(UserReturns(late, zone)), static_cast<int>(late.size()));
  // A wall 0.78 m to the right, running past them: its returns in the zone are the wall's.
  const std::vector<cv::Point2d> wall = Seen({}, -0.78);
  int wall_in_zone = 0;
  for (const cv::Point2d& p : wall) wall_in_zone += InUserZone(zone, p) ? 1 : 0;
  ASSERT_GT(wall_in_zone, 0);
  EXPECT_EQ(Count(UserReturns(wall, zone)), 0);
  // The user 0.2 m from a wall: only the user's returns go.
  const std::vector<cv::Point2d> both = Seen({user}, -0.9);
  const std::vector<cv::Point2d> kept = WithoutTheUser(both, zone);
  for (const cv::Point2d& p : kept) EXPECT_NEAR(p.y, -0.9, 1e-6) << p.x;
  EXPECT_GT(kept.size(), 200u);
  // On the left, the user on the right is an obstacle like any other.
  PassingOptions left = kRight;
  left.user_side = +1;
  EXPECT_EQ(Count(UserReturns(alone, ZoneOfUser(left, 0.17, false))), 0);
}

TEST(UserReturns, SomethingBesideTheRobotsWayAheadOfTheUsersFrontIsNeverTheirs) {
  const UserZone zone = ZoneOfUser(kRight, 0.17, false);
  // A post 0.15 m across just ahead of the user's front, beside the robot's way.
  const std::vector<cv::Point2d> post = Seen({{{0.25, -0.45}, 0.075}});
  ASSERT_FALSE(post.empty());
  EXPECT_EQ(Count(UserReturns(post, zone)), 0);
  // Nothing ahead of the robot's centre is ever theirs.
  for (double x = 0.11; x < 1.0; x += 0.1)
    for (double y = -1.0; y <= 1.0; y += 0.1) EXPECT_FALSE(InUserZone(zone, {x, y})) << x << y;
}

TEST(UserReturns, BehindTheRobotTheyAreOnlyWhileTheyFollowOrComeBack) {
  // Following after a turn, the user is up to 60 degrees off straight behind, either side:
  // here behind on the robot's left, their front just behind its centre.
  const std::vector<cv::Point2d> behind = Seen({{{-0.375, 0.65}, 0.25}});
  ASSERT_FALSE(behind.empty());
  EXPECT_EQ(Count(UserReturns(behind, ZoneOfUser(kRight, 0.17, false))), 0);
  const UserZone following = ZoneOfUser(kRight, 0.17, true);
  EXPECT_EQ(Count(UserReturns(behind, following)), static_cast<int>(behind.size()));
  // Beside the robot on the left, level with its centre or ahead: never theirs; nor beyond a
  // step behind them.
  EXPECT_FALSE(InUserZone(following, {0.0, 0.45}));
  EXPECT_FALSE(InUserZone(following, {-0.5, 1.2}));
  // A wall 0.5 m to the left, running past the robot: kept, its part behind too.
  EXPECT_EQ(Count(UserReturns(Seen({}, 0.5), following)), 0);
}

}  // namespace
}  // namespace idog::nav
