// The user's room beside the robot from what the laser has seen stand still (UserRoomAlong):
// the disc the handle holds them in, along the robot's next stretch, against the local grid.
#include "nav_core/guide/user_room.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "tests/nav_core/laser/laser_scenes.hpp"

namespace idog::nav {
namespace {

// A straight corridor `half_width` either side of y = 0 with `things` in it, scanned once from
// the origin facing +x (a simulated URG's 240 degrees).
LocalGrid Seen(double half_width, const std::vector<scenes::Disc>& things) {
  LocalGrid grid;
  grid.AddScan(0, 0, 0, 0, scenes::Scan(half_width, things), {});
  return grid;
}

TEST(UserRoomAlong, TheNearestMarkWithinAReachIsFoundWithoutTheDistanceField) {
  LocalGrid grid = Seen(1.0, {});
  // The right wall at y = -1: from (1, -0.5) it is 0.5 m away, less a cell at most.
  EXPECT_NEAR(grid.MarkedClearance({1.0, -0.5}, 1.0), 0.5, 0.03);
  EXPECT_LE(grid.MarkedClearance({1.0, -0.5}, 1.0), 0.5);
  // Nothing within the reach: the reach itself.
  EXPECT_DOUBLE_EQ(grid.MarkedClearance({1.0, 0.0}, 0.3), 0.3);
  // Agrees with the whole distance field (which also counts the shadow behind the returns).
  EXPECT_NEAR(grid.MarkedClearance({2.0, 0.6}, 1.0), grid.Clearance({2.0, 0.6}), 0.03);
}

TEST(UserRoomAlong, AJambAheadOnTheUsersSideIsFoundAtItsDistance) {
  // A 2 m corridor; the user beside the robot on its right (0.45 m across, 0.25 m back, a disc
  // 0.5 m wide) has 0.3 m to the wall. A pillar 0.3 m across stands out of that wall 1.5 m on.
  PassingOptions o;
  const LocalGrid plain = Seen(1.0, {});
  const UserRoom open = UserRoomAlong(plain, {}, 0, 2.0, o, 0.5);
  EXPECT_NEAR(open.clearance_m, 0.3, 0.03);
  const LocalGrid jamb = Seen(1.0, {{{1.5, -1.0}, 0.3}});
  const UserRoom room = UserRoomAlong(jamb, {}, 0, 2.0, o, 0.5);
  EXPECT_LT(room.clearance_m, 0.02);  // The user's shoulder would meet it ...
  EXPECT_NEAR(room.at_m, 1.75, 0.1);  // ... when the robot is 1.75 m on (the user is 0.25 back).
  // Not yet within the first metre.
  EXPECT_GT(UserRoomAlong(jamb, {}, 0, 1.0, o, 0.5).clearance_m, 0.2);
  // On the left, the user is clear of it.
  o.user_side = +1;
  EXPECT_NEAR(UserRoomAlong(jamb, {}, 0, 2.0, o, 0.5).clearance_m, 0.3, 0.03);
}

TEST(UserRoomAlong, ATurnTowardTheUsersSideSwingsThemIntoTheWall) {
  // Curving right (the user's side) in the same 2 m corridor brings the user to the wall.
  PassingOptions o;
  const LocalGrid plain = Seen(1.0, {});
  const double straight = UserRoomAlong(plain, {}, 0, 1.5, o, 0.5).clearance_m;
  const double right = UserRoomAlong(plain, {}, -0.5, 1.5, o, 0.5).clearance_m;
  const double left = UserRoomAlong(plain, {}, 0.5, 1.5, o, 0.5).clearance_m;
  EXPECT_LT(right, straight - 0.2);
  // Curving away, the user (behind the robot's centre) swings a little toward their side first.
  EXPECT_GE(left, straight - 0.02);
}

TEST(UserRoomAlong, TheUsersPlaceIsTheHandlesWhereverTheRobotFaces) {
  PassingOptions o;
  const cv::Point2d at = UserBesidePlace({1.0, 2.0, std::numbers::pi / 2}, o);
  // Facing +y, the right is +x and back is -y.
  EXPECT_NEAR(at.x, 1.0 + o.user_beside_m, 1e-12);
  EXPECT_NEAR(at.y, 2.0 - o.user_behind_m, 1e-12);
}

}  // namespace
}  // namespace idog::nav
