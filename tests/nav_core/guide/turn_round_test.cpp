// Turning round with the user beside (turn_round.hpp, issue 42): the way round chosen for the
// room it leaves the robot and the user, in drawn corridors the local grid has seen both ways.
#include "nav_core/guide/turn_round.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "nav_core/guide/user_room.hpp"
#include "tests/nav_core/laser/laser_scenes.hpp"

namespace idog::nav {
namespace {

constexpr double kPi = std::numbers::pi;

// A straight corridor `half_width` either side of y = 0 with `things` in it, seen from `robot`
// facing +x and facing -x (a turn round looks behind the robot too, where the laser saw the
// corridor on the way).
LocalGrid Seen(double half_width, const std::vector<scenes::Disc>& things, cv::Point2d robot) {
  LocalGrid grid;
  grid.AddScan(0, robot.x, robot.y, 0, scenes::Scan(half_width, things, robot, 0), {});
  grid.AddScan(0.1, robot.x, robot.y, kPi, scenes::Scan(half_width, things, robot, kPi), {});
  return grid;
}

TurnRoundGeometry Geometry(const LocalGrid& grid) {
  TurnRoundGeometry g;
  g.grid = &grid;
  EnvelopeOptions e;
  g.shape = ShapeOf(e);
  g.turning_envelope_m = e.LengthM(0.15);
  g.looking_envelope_m = e.LengthM(0.2);
  g.turned_envelope_m = 1.5;
  return g;  // The user on the right, 0.45 m across and 0.25 m back, 0.5 m wide.
}

TEST(TurnRound, TheAngleToTurnIsMeasuredTheWayItTurns) {
  EXPECT_NEAR(AngleToTurn(0, kPi / 2, true), kPi / 2, 1e-9);
  EXPECT_NEAR(AngleToTurn(0, kPi / 2, false), 1.5 * kPi, 1e-9);
  EXPECT_NEAR(AngleToTurn(-3.0, 3.0, true), 6.0, 1e-9);
  EXPECT_NEAR(AngleToTurn(-3.0, 3.0, false), 2 * kPi - 6.0, 1e-9);
  EXPECT_NEAR(AngleToTurn(1.0, 1.0, true), 0, 1e-9);
}

TEST(TurnRound, RoundTheUserWhereTheCorridorHasRoomForIt) {
  // A 2.4 m corridor. Left of its middle by 0.4 m, the robot has room to drive round the user
  // standing at its right (turning right, toward them): the user turns where they stand.
  const cv::Point2d left_of_middle(0, 0.4);
  const LocalGrid grid = Seen(1.2, {}, left_of_middle);
  const TurnRoundGeometry g = Geometry(grid);
  const Pose2d robot{left_of_middle.x, left_of_middle.y, 0};
  const auto move = ChooseTurnRound(g, robot, kPi);
  ASSERT_TRUE(move);
  EXPECT_NEAR(move->centre_m, -0.45, 1e-9);
  EXPECT_FALSE(move->left);
  // All the way round the user keeps more than the least room, the robot its side margin.
  const TurnRoundRoom room = RoomAlong(g, robot, *move, kPi);
  EXPECT_GE(room.user_m, g.passing.min_clearance_m);
  EXPECT_GE(room.robot_m, g.shape.side_margin_m);
  // In its middle the full circle would bring the robot to 0.13 m of the right wall, less its
  // margin: half as wide, the user stepping round a 0.34 m circle.
  const LocalGrid mid_grid = Seen(1.2, {}, {0, 0});
  const auto mid = ChooseTurnRound(Geometry(mid_grid), Pose2d{}, kPi);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->centre_m, -0.225, 1e-9);
}

TEST(TurnRound, NoWayRoundInANarrowCorridorAndNoArcToOne) {
  // 1.4 m wall to wall: on the spot the user, 0.77 m out at arm's length, meets a wall; round
  // them the robot does. And nothing within 1.6 m ahead is wider.
  const LocalGrid grid = Seen(0.7, {}, {0, 0});
  const TurnRoundGeometry g = Geometry(grid);
  EXPECT_FALSE(ChooseTurnRound(g, Pose2d{}, kPi));
  EXPECT_FALSE(ApproachToTurnRound(g, Pose2d{}, kPi, false));
}

TEST(TurnRound, AWallAtTheUsersShoulderIsLeftAlongAnArcFirst) {
  // A 2.4 m corridor, the robot 0.45 m right of its middle: the user at its right has 0.05 m to
  // the wall. No way round there; a short arc reaches one, bringing neither of them nearer the
  // wall than they are.
  const cv::Point2d right_of_middle(0, -0.45);
  const LocalGrid grid = Seen(1.2, {}, right_of_middle);
  const TurnRoundGeometry g = Geometry(grid);
  const Pose2d robot{right_of_middle.x, right_of_middle.y, 0};
  EXPECT_FALSE(ChooseTurnRound(g, robot, kPi));
  const auto arc = ApproachToTurnRound(g, robot, kPi, false);
  ASSERT_TRUE(arc);
  EXPECT_LE(arc->length_m, 1.6);
  const double user_now = grid.Clearance(UserBesidePlace(robot, g.passing)) - 0.25;
  for (double s = 0.05; s <= arc->length_m + 1e-9; s += 0.05) {
    const Pose2d p = AlongArc(robot, arc->curvature_per_m, s);
    EXPECT_GE(grid.Clearance(UserBesidePlace(p, g.passing)) - 0.25, user_now - 0.04) << s;
    EXPECT_GE(grid.Clearance({p.x_m, p.y_m}) - g.shape.radius_m, 0.1) << s;
  }
  // From the end of the arc there is a way round.
  EXPECT_TRUE(ChooseTurnRound(g, AlongArc(robot, arc->curvature_per_m, arc->length_m), kPi));
}

TEST(TurnRound, ThingsAheadInTheLaneOnceTurnedSendItOn) {
  // Turned round in the 2.4 m corridor it would face a bin 0.9 m on in its lane: it must not turn
  // there (it would stand short of the bin for good), and does with the bin 2 m away.
  const LocalGrid near_bin = Seen(1.2, {{{-0.9, -0.45}, 0.1}}, {0, 0.4});
  EXPECT_FALSE(ChooseTurnRound(Geometry(near_bin), Pose2d{0, 0.4, 0}, kPi));
  const LocalGrid far_bin = Seen(1.2, {{{-2.4, -0.45}, 0.1}}, {0, 0.4});
  EXPECT_TRUE(ChooseTurnRound(Geometry(far_bin), Pose2d{0, 0.4, 0}, kPi));
}

TEST(TurnRound, TheUserInSingleFileComesBesideOnlyWhereTheirWayIsClear) {
  // Following 0.75 m behind, the user comes beside in a straight line; a post between behind and
  // beside (0.5 m back, 0.25 m to the right) is in their way.
  const LocalGrid open = Seen(1.2, {}, {0, 0.2});
  EXPECT_TRUE(RoomToComeBeside(Geometry(open), Pose2d{0, 0.2, 0}));
  const LocalGrid post = Seen(1.2, {{{-0.5, -0.05}, 0.05}}, {0, 0.2});
  EXPECT_FALSE(RoomToComeBeside(Geometry(post), Pose2d{0, 0.2, 0}));
}

}  // namespace
}  // namespace idog::nav
