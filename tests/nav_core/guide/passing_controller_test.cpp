// The controller's way past (issue 12), in virtual time: the laser's view of a corridor is
// rebuilt each period from where the robot is (integrated from its own commands), as a
// simulator would (laser_scenes.hpp); the gap choice itself: passing_test.cpp.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <numbers>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "nav_core/guide/guide_controller.hpp"
#include "nav_core/guide/passing.hpp"
#include "tests/nav_core/laser/laser_scenes.hpp"

namespace idog::nav {
namespace {

using scenes::BarrierWithAGap;
using scenes::DeviationFor;
using scenes::Disc;
using scenes::Scan;

struct Walk {
  ControlOptions options;
  std::vector<Disc> obstacles;
  double half_width = 1.3;
  // The obstacles are out of the laser's sight while this says so (t in seconds).
  std::function<bool(double)> hidden = [](double) { return false; };
  // The laser sees the user too, as a real one does: a disc of their width where the handle
  // holds them, or, asked to follow, a step behind the robot.
  bool user_seen = false;
  std::vector<ControlOutput> outputs;
  std::vector<Pose2d> poses;  // Where the robot was at each period, before its command.
  cv::Point2d xy{0, 0};
  double yaw = 0;

  void Run(double seconds) {
    GuideController c(options);
    const double dt = options.period_s;
    for (int k = 0; k * dt < seconds; ++k) {
      ControlInputs in;
      std::vector<Disc> seen = hidden(k * dt) ? std::vector<Disc>{} : obstacles;
      if (user_seen) {
        const PassingOptions& p = options.passing;
        const bool behind = !outputs.empty() && outputs.back().single_file;
        const cv::Point2d at = behind ? cv::Point2d(-0.75, 0)
                                      : cv::Point2d(-p.user_behind_m, p.user_side * p.user_beside_m);
        seen.push_back({xy + cv::Point2d(at.x * std::cos(yaw) - at.y * std::sin(yaw),
                                         at.x * std::sin(yaw) + at.y * std::cos(yaw)),
                        p.user_width_m / 2});
      }
      in.points_in_robot_frame = Scan(half_width, seen, xy, yaw);
      // The camera sees the corridor's vanishing point where the robot's yaw puts it.
      in.vision_deviation = DeviationFor(yaw);
      in.odometry_yaw_rad = yaw;
      in.odometry_xy_m = xy;
      in.scan_pose = Pose2d{xy.x, xy.y, yaw};
      if (k == 0) in.events.command = UserCommand::kStart;
      poses.push_back({xy.x, xy.y, yaw});
      const ControlOutput out = c.Update(std::chrono::milliseconds(100 * k), in);
      outputs.push_back(out);
      const BodyVelocity b = ToBodyVelocity(out.command);
      yaw += b.yaw_rate_rps * dt;
      xy += cv::Point2d(std::cos(yaw), std::sin(yaw)) * b.forward_mps * dt;
    }
  }
  int Said(WayEvent e) const {
    int n = 0;
    for (const ControlOutput& o : outputs) n += o.way_event == e ? 1 : 0;
    return n;
  }
};

TEST(GuideControllerWayPast, GoesAroundABoxOnceAndComesBackToTheMiddle) {
  Walk w;
  w.obstacles = {{{5.0, 0.0}, 0.25}};
  w.Run(45);  // Single file past it (slowly): no room for the user beside, either side.
  EXPECT_GT(w.xy.x, 8.0);  // Past it, and on.
  EXPECT_EQ(w.Said(WayEvent::kSingleFile), 1);
  EXPECT_EQ(w.Said(WayEvent::kBesideAgain), 1);
  int behind = 0;  // Periods with the user asked to walk behind: slowing, then slowly.
  double before = 1e9;
  for (const ControlOutput& o : w.outputs) {
    if (o.single_file) {
      ++behind;
      EXPECT_LE(o.speed_mps, std::max(w.options.passing.narrow_speed_mps, before) + 1e-9);
    }
    before = o.speed_mps;
  }
  EXPECT_GT(behind, 20);
  EXPECT_FALSE(w.outputs.back().single_file);
  EXPECT_NEAR(w.xy.y, 0.0, 0.15);                     // Back to the middle.
  EXPECT_EQ(w.Said(WayEvent::kGoingAroundRight), 1);  // The user (right) passes it inside.
  EXPECT_EQ(w.Said(WayEvent::kGoingAroundLeft), 0);
  for (const ControlOutput& o : w.outputs) EXPECT_NE(o.state, GuideState::kAvoiding);
}

TEST(GuideControllerWayPast, APassBegunAgainBesideTheSameThingIsNotSaidAgain) {
  // The box drops out of the laser's sight for a second just after the pass is said, while the
  // robot is still near the line: the pass ends, and begins again when the box is back.
  Walk first;
  first.obstacles = {{{5.0, 0.0}, 0.25}};
  first.Run(45);
  double said_at = -1;
  for (std::size_t k = 0; k < first.outputs.size(); ++k) {
    if (first.outputs[k].way_event == WayEvent::kGoingAroundRight) {
      said_at = static_cast<double>(k) * first.options.period_s;
      break;
    }
  }
  ASSERT_GT(said_at, 0);
  Walk w;
  w.obstacles = first.obstacles;
  w.hidden = [&](double t) { return t > said_at + 0.1 && t < said_at + 1.1; };
  w.Run(45);
  int passes = 0;  // Times the way went from the line to passing.
  for (std::size_t k = 1; k < w.outputs.size(); ++k) {
    passes += w.outputs[k].way == WayState::kPassing && w.outputs[k - 1].way != WayState::kPassing
                  ? 1
                  : 0;
  }
  EXPECT_GE(passes, 2) << "the pass did not begin again: the test tests nothing";
  EXPECT_EQ(w.Said(WayEvent::kGoingAroundRight), 1);
  EXPECT_GT(w.xy.x, 8.0);
  // A second box on the same side further on is said.
  Walk two;
  two.obstacles = {{{5.0, 0.0}, 0.25}, {{13.0, 0.0}, 0.25}};
  two.Run(75);
  EXPECT_EQ(two.Said(WayEvent::kGoingAroundRight), 2);
}

TEST(GuideControllerWayPast, TurnsIntoANarrowPlaceGentlyEnoughThatTheEnvelopeMissesTheWall) {
  // A 2.0 m corridor with a bin near the middle: the way past is 0.26 m (its body) from the
  // right wall. Turning in at the passing angle would put the envelope into the wall, and the
  // robot would stop and spin there.
  Walk w;
  w.half_width = 1.0;
  w.options.passing.wall_standoff_m = 0;  // The turn alone keeps it clear here.
  w.obstacles = {{{3.5, 0.05}, 0.15}};
  // (32 s: with the bin remembered 15 s after it is out of the laser's view, not 3 s, the user's
  // room beside it is kept a little longer: 5.98 m in 30 s.)
  w.Run(32);
  EXPECT_GT(w.xy.x, 6.0);
  for (const ControlOutput& o : w.outputs) {
    EXPECT_NE(o.state, GuideState::kAvoiding);
    EXPECT_FALSE(o.envelope.occupied);
  }
}

TEST(GuideControllerWayPast, WallToWallItStopsShortWaitsAndCallsTheWayBlocked) {
  Walk w;
  w.half_width = 1.0;
  for (double y = -0.95; y <= 0.95; y += 0.1) w.obstacles.push_back({{3.0, y}, 0.06});
  w.Run(20);
  EXPECT_EQ(w.Said(WayEvent::kWaitingNoRoom), 1);
  ASSERT_EQ(w.outputs.back().state, GuideState::kPaused);
  // Stopped short of it, never touched.
  EXPECT_LT(w.xy.x, 3.0 - 0.06 - 0.17 - 0.3);
  // It is held short (brakes smoothly to a stop and waits), the way is called blocked about
  // blocked_after_s later, and from the moment it stood still no command moves it forward.
  std::optional<std::size_t> held, stood, blocked;
  for (std::size_t i = 0; i < w.outputs.size(); ++i) {
    if (!held && w.outputs[i].way == WayState::kWaiting) held = i;
    if (held && !stood && ToBodyVelocity(w.outputs[i].command).forward_mps <= 0) stood = i;
    if (!blocked && w.outputs[i].transition &&
        w.outputs[i].transition->reason == GuideReason::kBlocked)
      blocked = i;
  }
  ASSERT_TRUE(held && stood && blocked);
  EXPECT_NEAR(static_cast<double>(*blocked - *held) * 0.1, 5.0, 0.6);
  EXPECT_LT(static_cast<double>(*stood - *held) * 0.1, 2.5);
  for (std::size_t i = *stood; i < w.outputs.size(); ++i) {
    EXPECT_LE(ToBodyVelocity(w.outputs[i].command).forward_mps, 0) << i;
  }
}

TEST(GuideControllerWayPast, ANarrowGapIsGoneThroughSlowlyAndSaidOnce) {
  Walk w;
  w.obstacles = BarrierWithAGap();
  w.Run(40);
  EXPECT_GT(w.xy.x, 5.0) << "it did not get through";
  EXPECT_EQ(w.Said(WayEvent::kNarrowWay), 1);
  bool slow_through = false;
  for (const ControlOutput& o : w.outputs) {
    EXPECT_NE(o.state, GuideState::kPaused) << "the way was called blocked";
    EXPECT_FALSE(o.envelope.occupied);
    if (o.pass.narrow) {
      slow_through = true;
      EXPECT_LE(ToBodyVelocity(o.command).forward_mps, 0.2 + 1e-9);
    }
  }
  EXPECT_TRUE(slow_through);
  // Without the narrow way (nor any clearance short of pass_clearance_m in the free space), the
  // same gap is the way blocked (the test can fail).
  Walk never;
  never.obstacles = BarrierWithAGap();
  never.options.passing.narrow_clearance_m = never.options.passing.pass_clearance_m;
  never.options.passing.min_clearance_m = never.options.passing.pass_clearance_m;
  never.Run(20);
  EXPECT_LT(never.xy.x, 3.0);
  EXPECT_EQ(never.outputs.back().state, GuideState::kPaused);
}

// A corridor that bends while the robot is passing (issue 14): 2 m wide, straight along +x to
// x = 6, then 35 degrees to the right, with boxes along the inside of the bend (0.3 m from the
// wall, every 1.5 m) that keep the way past off the line from before it to after it. The camera
// sees the way it came (as at the Intel lab's bend, where the room beyond carries its lines on).
// Laser returns are cast on the walls' segments and the boxes.
// A corridor that bends 35 degrees right 6 m on, with boxes along its left wall before and
// after the bend: iDog passes them, round the bend. Odometry reads the robot's place in its own
// frame: `odometry` maps the world's frame to it (where odometry began, and which way it faced).
struct BendWalk {
  static constexpr double kTurn = 35 * std::numbers::pi / 180;
  Pose2d odometry{0, 0, 0};
  cv::Point2d corner{6, 0}, d2{std::cos(kTurn), -std::sin(kTurn)},
      n2{std::sin(kTurn), std::cos(kTurn)};
  cv::Point2d xy{0, 0};
  double yaw = 0;
  int passing = 0, avoiding = 0;
  std::vector<cv::Point2d> path;

  void Run() {
    const double h = 1.0;
    // The walls' corners, mitred: the centre line's corner offset along both normals.
    const cv::Point2d miter = (cv::Point2d(0, 1) + n2) * (h / (1 + std::cos(kTurn)));
    struct Segment {
      cv::Point2d a, b;
    };
    const std::vector<Segment> walls = {
        {{-5, h}, corner + miter},
        {corner + miter, corner + miter + d2 * 20},
        {{-5, -h}, corner - miter},
        {corner - miter, corner - miter + d2 * 20},
    };
    std::vector<Disc> boxes;
    for (double s = -3; s <= 4; s += 1.5) {
      const cv::Point2d on = s < 0 ? corner + cv::Point2d(s, 0) : corner + d2 * s;
      const cv::Point2d n = s < 0 ? cv::Point2d(0, 1) : n2;
      boxes.push_back({on - n * (h - 0.3), 0.1});
    }
    ControlOptions options;
    GuideController c(options);
    for (int k = 0; k < 550; ++k) {
      ControlInputs in;
      for (double a = -120; a <= 120; a += 0.5) {
        const double ar = a * std::numbers::pi / 180;
        const cv::Point2d d(std::cos(yaw + ar), std::sin(yaw + ar));
        double best = 5.6;
        for (const Segment& w : walls) {
          // xy + t d = a + u (b - a)
          const cv::Point2d e = w.b - w.a, f = w.a - xy;
          const double den = d.x * (-e.y) - d.y * (-e.x);
          if (std::abs(den) < 1e-12) continue;
          const double t = (f.x * (-e.y) - f.y * (-e.x)) / den;
          const double u = (d.x * f.y - d.y * f.x) / den;
          if (t > 0 && u >= 0 && u <= 1) best = std::min(best, t);
        }
        best = NearestDisc(xy, d, boxes, best);
        if (best < 5.6)
          in.points_in_robot_frame.push_back(cv::Point2d(std::cos(ar), std::sin(ar)) * best);
      }
      // The vanishing point of the way it came, until 2 m into the new corridor.
      in.vision_deviation = DeviationFor(yaw - ((xy - corner).dot(d2) > 2 ? -kTurn : 0));
      const cv::Point2d odo = odometry.ToWorld(xy);
      in.odometry_yaw_rad = std::remainder(yaw + odometry.yaw_rad, 2 * std::numbers::pi);
      in.odometry_xy_m = odo;
      in.scan_pose = Pose2d{odo.x, odo.y, *in.odometry_yaw_rad};
      if (k == 0) in.events.command = UserCommand::kStart;
      const ControlOutput out = c.Update(std::chrono::milliseconds(100 * k), in);
      passing += out.way == WayState::kPassing ? 1 : 0;
      avoiding += out.state == GuideState::kAvoiding ? 1 : 0;
      const BodyVelocity b = ToBodyVelocity(out.command);
      yaw += b.yaw_rate_rps * 0.1;
      xy += cv::Point2d(std::cos(yaw), std::sin(yaw)) * b.forward_mps * 0.1;
      path.push_back(xy);
    }
  }
};

TEST(GuideControllerWayPast, ABendWhilePassingIsFollowedByTheWalls) {
  BendWalk w;
  w.Run();
  EXPECT_GT(w.passing, 50) << "it never passed: the test tests nothing";
  // Round the bend and on down the new corridor, near its middle, never stopped by a wall.
  const double along = (w.xy - w.corner).dot(w.d2), across = (w.xy - w.corner).dot(w.n2);
  EXPECT_GT(along, 5.0);
  EXPECT_LT(std::abs(across), 0.6);
  EXPECT_NEAR(w.yaw, -BendWalk::kTurn, 10 * std::numbers::pi / 180);
  EXPECT_EQ(w.avoiding, 0);
}

// Where odometry began, and which way it faced, is no business of the way past: the same walk
// with odometry reading from far away and turned takes the same path. (The walls it remembers
// while the far one is out of the fit's window were kept as coordinates across the corridor
// from odometry's origin; as the held direction followed the bend, each was off by the distance
// from that origin times the change of direction: here, with odometry begun 800 m off, metres.)
TEST(GuideControllerWayPast, TheWayPastIsTheSameWhereverOdometryBegan) {
  BendWalk here;
  here.Run();
  ASSERT_GT(here.passing, 50) << "it never passed: the test tests nothing";
  for (const Pose2d odometry : {Pose2d{-600, 530, 0}, Pose2d{250, -40, 2.0}, Pose2d{0, 0, -2.9}}) {
    BendWalk there;
    there.odometry = odometry;
    there.Run();
    ASSERT_EQ(there.path.size(), here.path.size());
    double worst = 0;
    for (std::size_t i = 0; i < here.path.size(); ++i) {
      worst = std::max(
          worst, std::hypot(there.path[i].x - here.path[i].x, there.path[i].y - here.path[i].y));
    }
    EXPECT_LT(worst, 0.001) << "odometry from " << odometry.x_m << ", " << odometry.y_m << ", "
                            << odometry.yaw_rad << " rad";
    EXPECT_EQ(there.avoiding, 0);
  }
}

// The user beside the robot as the handle holds them, until they have heard "follow behind
// me" and stepped behind (a second later): how near do they come to what the laser sees?
double UserNearestWhileBeside(const Walk& w) {
  const PassingOptions& o = w.options.passing;
  double nearest = 1e9;
  std::optional<std::size_t> asked;
  for (std::size_t k = 0; k < w.outputs.size(); ++k) {
    if (!asked && w.outputs[k].single_file) asked = k;
    if (asked && static_cast<double>(k - *asked) * w.options.period_s >= 1.0) break;
    const cv::Point2d user = UserBesidePlace(w.poses[k], o);
    double clear = w.half_width - std::abs(user.y);
    for (const Disc& d : w.obstacles) clear = std::min(clear, cv::norm(user - d.centre) - d.radius);
    nearest = std::min(nearest, clear - o.user_width_m / 2);
  }
  return nearest;
}

TEST(GuideControllerUserRoom, APillarAtTheUsersShoulderAtTheStartHoldsTheRobotTillTheyAreBehind) {
  // A 1.7 m corridor: beside the robot on the middle, the user has 0.15 m to the right wall. A
  // pillar stands out 0.16 m from that wall just ahead of their shoulder: even a creep forward
  // would bring them to it. The robot asks them behind and does not move until they are.
  Walk w;
  w.half_width = 0.85;
  w.obstacles = {{{0.2, -0.85}, 0.16}};
  w.Run(20);
  EXPECT_EQ(w.Said(WayEvent::kSingleFile), 1);
  EXPECT_GE(UserNearestWhileBeside(w), w.options.passing.min_clearance_m - 0.03);
  EXPECT_GT(w.xy.x, 2.0);  // And then on, past it.
}

TEST(GuideControllerUserRoom, APillarOnTheUsersSideAheadIsSaidBeforeTheyReachIt) {
  Walk w;
  w.half_width = 0.85;
  w.obstacles = {{{3.0, -0.85}, 0.16}};
  w.Run(40);
  EXPECT_GE(UserNearestWhileBeside(w), w.options.passing.min_clearance_m - 0.03);
  EXPECT_GT(w.xy.x, 6.0);
  // Beside again once past it.
  EXPECT_FALSE(w.outputs.back().single_file);
}

TEST(GuideControllerUserRoom, AnEmptyCorridorWithRoomForTheUserNeverAsksThemBehind) {
  Walk w;
  w.half_width = 0.85;  // 0.15 m between the user and the wall: enough.
  w.Run(30);
  EXPECT_EQ(w.Said(WayEvent::kSingleFile), 0);
  EXPECT_GT(w.xy.x, 8.0);
}

TEST(GuideControllerUserRoom, TheUsersOwnBodyInTheScanIsNotInTheirWay) {
  // The laser sees the user beside the robot in every scan, as a real URG at the front does.
  // Their body is not something at their shoulder: never asked behind in a corridor with room,
  // never a person tracked beside, never slowed for.
  Walk w;
  w.half_width = 0.85;
  w.user_seen = true;
  w.Run(30);
  EXPECT_EQ(w.Said(WayEvent::kSingleFile), 0);
  EXPECT_GT(w.xy.x, 8.0);
  int seen = 0;
  for (const ControlOutput& o : w.outputs) seen += o.user_returns > 0 ? 1 : 0;
  EXPECT_GT(seen, 250);  // They were in the scans, and left out of what the guide sees.
  // Round a box, in single file and back beside: as without them in the scan.
  Walk box;
  box.obstacles = {{{5.0, 0.0}, 0.25}};
  box.user_seen = true;
  box.Run(45);
  EXPECT_GT(box.xy.x, 8.0);
  EXPECT_EQ(box.Said(WayEvent::kSingleFile), 1);
  EXPECT_EQ(box.Said(WayEvent::kBesideAgain), 1);
  EXPECT_FALSE(box.outputs.back().single_file);
  for (const ControlOutput& o : box.outputs) EXPECT_NE(o.state, GuideState::kAvoiding);
}

}  // namespace
}  // namespace idog::nav
