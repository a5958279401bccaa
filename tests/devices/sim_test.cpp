#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "devices/sim/random_world.hpp"
#include "devices/sim/route.hpp"
#include "devices/sim/scenario.hpp"
#include "devices/sim/sim_base.hpp"
#include "devices/sim/sim_camera.hpp"
#include "devices/sim/sim_lidar.hpp"
#include "devices/sim/user_body.hpp"
#include "nav_core/vision/vanishing_point.hpp"

namespace idog::devices::sim {
namespace {

World Corridor(double width = 2.4, double length = 40) {
  World w;
  w.width_m = width;
  w.length_m = length;
  w.Build();
  return w;
}

// The simulated user (issue 42): held beside by the handle, behind when told, a moment late.
TEST(SimUser, WalksBesideFallsInBehindWhenToldAndComesBackBeside) {
  const UserModel m;  // On the right, 0.45 m across, 0.25 m back; 1 s to react.
  RobotPose robot{0, 0, 0};
  UserBody user(m, robot);
  EXPECT_NEAR(user.position().x, -0.25, 1e-9);
  EXPECT_NEAR(user.position().y, -0.45, 1e-9);
  // The robot drives along x at 0.3 m/s; single file is asked at 2 s, beside again at 8 s.
  double max_step = 0;
  cv::Point2d last = user.position();
  for (int k = 1; k <= 1200; ++k) {
    const double t = k * 0.01;
    robot.x_m = 0.3 * t;
    user.Step(t, robot, t >= 2.0 && t < 8.0);
    max_step = std::max(max_step, cv::norm(user.position() - last));
    last = user.position();
    if (k == 250) {
      EXPECT_FALSE(user.single_file()) << "told 0.5 s ago: not yet";
    }
    if (k == 600) {
      EXPECT_TRUE(user.single_file());
      EXPECT_NEAR(user.position().y, 0.0, 1e-6);                     // On the robot's path,
      EXPECT_NEAR(user.position().x, robot.x_m - m.follow_m, 1e-6);  // follow_m behind.
    }
  }
  EXPECT_FALSE(user.single_file());
  EXPECT_NEAR(user.position().y, -0.45, 1e-6);
  EXPECT_LE(max_step, m.walk_mps * 0.01 + 1e-9);  // Walked, never jumped.
  // Round a corner the user keeps to the robot's path, not the straight line across it.
  RobotPose r{0, 0, 0};
  UserBody follower(m, r, true);
  for (int k = 1; k <= 600; ++k) {
    const double t = k * 0.01;
    if (t < 3) {
      r.x_m = 0.3 * t;
    } else {
      r.yaw_rad = std::numbers::pi / 2;
      r.y_m = 0.3 * (t - 3);
    }
    follower.Step(t, r, true);
  }
  // The robot at (0.9, 0.9): 0.75 m back along its path is (0.9, 0.15).
  EXPECT_NEAR(follower.position().x, 0.9, 0.02);
  EXPECT_NEAR(follower.position().y, 0.15, 0.02);
}

TEST(SimUser, FollowingBehindTheyAreSwungRoundByATurnOnTheSpotNotWalkedThroughTheRobot) {
  const UserModel m;
  RobotPose r{0, 0, 0};
  UserBody user(m, r, true);
  double nearest = 1e9;
  for (int k = 1; k <= 1200; ++k) {
    const double t = k * 0.01;
    if (t < 4) {
      r.x_m = 0.3 * t;  // Along x to (1.2, 0),
    } else if (t < 7) {
      r.yaw_rad = std::numbers::pi * (t - 4) / 3;  // round on the spot,
    } else {
      r.yaw_rad = std::numbers::pi;
      r.x_m = 1.2 - 0.3 * (t - 7);  // and back.
    }
    user.Step(t, r, true);
    nearest = std::min(nearest, cv::norm(user.position() - cv::Point2d(r.x_m, r.y_m)));
  }
  // Never through the robot's body; behind it on the way back, not ahead on the way it came.
  EXPECT_GE(nearest, m.robot_radius_m + m.radius_m);
  EXPECT_NEAR(user.position().x, r.x_m + m.follow_m, 0.05);
  EXPECT_NEAR(user.position().y, 0.0, 0.05);
}

TEST(SimLidar, MeasuresTheWallsAndTheEndOfTheCorridor) {
  World w = Corridor(2.4, 4.0);
  LidarModel m;
  m.noise_mm = 0;
  SimLidar lidar(m);
  const nav::LaserScan s = lidar.Scan(w, {1.0, 0.0, 0.0}, 0);
  ASSERT_EQ(s.ranges_mm.size(), 682u);
  // Straight ahead (step 384): the end wall at x = 4, from the laser at x = 1.1.
  EXPECT_NEAR(s.ranges_mm[384 - 44], 2900, 1);
  // Straight left (90 degrees = 256 steps from the front): the wall at y = 1.2.
  EXPECT_NEAR(s.ranges_mm[384 - 44 + 256], 1200, 1);
  EXPECT_NEAR(s.ranges_mm[384 - 44 - 256], 1200, 1);
}

TEST(SimLidar, BeyondRangeIsAnErrorCodeAndObstaclesShowUp) {
  World w = Corridor(2.4, 100.0);
  Obstacle person;
  person.centre_m = {3.0, 0.0};
  person.radius_m = 0.25;
  w.obstacles.push_back(person);
  LidarModel m;
  m.noise_mm = 0;
  SimLidar lidar(m);
  const nav::LaserScan s = lidar.Scan(w, {1.0, 0.0, 0.0}, 0);
  EXPECT_NEAR(s.ranges_mm[340], 3000 - 1100 - 250, 1);
  // Far down the corridor at a shallow angle: nothing within 5.6 m.
  const nav::LaserScan empty = lidar.Scan(Corridor(2.4, 100.0), {1.0, 0.0, 0.0}, 0);
  EXPECT_LT(empty.ranges_mm[340], 20);
  EXPECT_FALSE(empty.Valid(340));
}

TEST(SimLidar, TheUserAtTheHandleIsInTheScanAsARealLaserSeesThem) {
  // The URG at the robot's front sees the front of the person beside it on the right (centre
  // 0.45 m across and 0.25 m back, 0.5 m wide) at 100-120 degrees, about 0.36 m away.
  World w = Corridor(2.4, 100.0);
  LidarModel m;
  m.noise_mm = 0;
  SimLidar lidar(m);
  const std::size_t at_110_right = 384 - 44 - 313;  // -110 degrees.
  const nav::LaserScan alone = lidar.Scan(w, {1.0, 0.0, 0.0}, 0);
  EXPECT_NEAR(alone.ranges_mm[at_110_right], 1200 / std::sin(110 * std::numbers::pi / 180), 5);
  w.user = World::Body{{0.75, -0.45}, 0.25};
  const nav::LaserScan with = lidar.Scan(w, {1.0, 0.0, 0.0}, 0);
  EXPECT_NEAR(with.ranges_mm[at_110_right], 364, 5);
  // Ahead and on the other side the scan is as without them; they are not in any clearance.
  for (std::size_t i = 340; i < alone.ranges_mm.size(); ++i)
    EXPECT_EQ(with.ranges_mm[i], alone.ranges_mm[i]) << i;
  EXPECT_DOUBLE_EQ(w.Clearance({0.75, -0.45}, 0.25, 0, false), 1.2 - 0.45 - 0.25);
}

TEST(SimLidar, MovingObstaclesMove) {
  World w = Corridor(2.4, 100.0);
  Obstacle p;
  p.centre_m = {5.0, 0.0};
  p.velocity_mps = {-1.0, 0.0};
  w.obstacles.push_back(p);
  LidarModel m;
  m.noise_mm = 0;
  SimLidar lidar(m);
  EXPECT_NEAR(lidar.Scan(w, {0, 0, 0}, 2.0).ranges_mm[340], 3000 - 100 - 250, 1);
}

TEST(SimCamera, VisionFindsTheVanishingPointWhereTheCorridorPoints) {
  World w = Corridor();
  CameraModel m;
  SimCamera cam(m);
  nav::VanishingPointEstimator est(nav::VpOptions::Default());
  // Level camera tilted down 3 degrees: the horizon is f tan(3) above the centre.
  const double f = m.FocalPx();
  const double horizon = m.height / 2.0 - f * std::tan(m.tilt_deg * M_PI / 180);
  for (double yaw_deg : {0.0, 8.0, -12.0}) {
    const double yaw = yaw_deg * M_PI / 180;
    const nav::VpReport r = est.Estimate(cam.Render(w, {2.0, 0.0, yaw}, 0, 1));
    est.Reset();
    ASSERT_TRUE(r.found) << yaw_deg;
    // Turned left by yaw, the corridor's direction appears to the right of the centre.
    const double expected_x = m.width / 2.0 + f * std::tan(yaw) / std::cos(m.tilt_deg * M_PI / 180);
    EXPECT_NEAR(r.vp_least_squares->x, expected_x, 6.0) << yaw_deg;
    EXPECT_NEAR(r.vp_least_squares->y, horizon, 6.0) << yaw_deg;
  }
}

TEST(SimCamera, FramesAreReproducibleAndNotBlack) {
  World w = Corridor();
  SimCamera cam({});
  const cv::Mat a = cam.Render(w, {1, 0, 0}, 0, 5), b = cam.Render(w, {1, 0, 0}, 0, 5);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::mean(a)[0], 40.0);
  w.lighting = 0.3;
  EXPECT_LT(cv::mean(cam.Render(w, {1, 0, 0}, 0, 5))[0], cv::mean(a)[0] * 0.5);
}

TEST(SimBase, FollowsDriveSemantics) {
  World w = Corridor(4.0, 100.0);
  SimBase straight({}, {1, 0, 0});
  straight.Command(nav::DriveFromCurvature(0.3, 0.0));
  for (int i = 0; i < 200; ++i) straight.Step(w, i * 0.01, 0.01);
  EXPECT_NEAR(straight.pose().x_m, 1.0 + 0.3 * 2.0, 0.03);  // Less a short ramp-up.
  EXPECT_NEAR(straight.pose().y_m, 0.0, 1e-9);

  SimBase spin({}, {1, 0, 0});
  spin.Command(nav::Spin(0.1, true));
  for (int i = 0; i < 100; ++i) spin.Step(w, i * 0.01, 0.01);
  EXPECT_NEAR(spin.pose().x_m, 1.0, 1e-9);
  EXPECT_GT(spin.pose().yaw_rad, 0.6);  // 2 x 0.1 / 0.258 rad/s for about a second.

  SimBase arc({}, {1, 0, 0});
  arc.Command(nav::DriveFromCurvature(0.2, -1.0));  // Right, 1 m radius.
  for (int i = 0; i < 300; ++i) arc.Step(w, i * 0.01, 0.01);
  EXPECT_LT(arc.pose().yaw_rad, 0);
  EXPECT_LT(arc.pose().y_m, 0);
}

TEST(SimBase, BumperClosesOnContactAndTheRobotStops) {
  World w = Corridor(2.0, 100.0);
  Obstacle box;
  box.shape = Obstacle::Shape::kBox;
  box.centre_m = {2.0, 0.0};
  box.size_m = {0.4, 1.0};
  w.obstacles.push_back(box);
  SimBase base({}, {1, 0, 0});
  base.Command(nav::DriveFromCurvature(0.3, 0.0));
  bool bumped = false;
  for (int i = 0; i < 500; ++i) {
    base.Step(w, i * 0.01, 0.01);
    bumped = bumped || base.bumper();
  }
  EXPECT_TRUE(bumped);
  EXPECT_LE(base.pose().x_m, 2.0 - 0.2 - 0.17 + 0.01);  // Stopped at the box's face.
}

TEST(Scenario, ErrorsNameTheKeyAndTheLine) {
  const ScenarioLoad load = ParseScenario(
      "name = \"x\"\n"
      "duration_s = 10\n"
      "[world]\n"
      "kind = \"castle\"\n"
      "width_m = \"wide\"\n"
      "colour = 3\n"
      "[start]\n"
      "y_m = 0.0\n"
      "[[obstacles]]\n"
      "x_m = 3\n"
      "y_m = 0\n",
      "bad.toml");
  EXPECT_FALSE(load.scenario);
  ASSERT_GE(load.errors.size(), 4u);
  auto has = [&](const std::string& text) {
    for (const auto& e : load.errors) {
      if (e.find(text) != std::string::npos) return true;
    }
    return false;
  };
  EXPECT_TRUE(has("bad.toml:4:8: 'world.kind' is \"castle\""));
  EXPECT_TRUE(has("bad.toml:5:11: 'world.width_m' must be a number"));
  EXPECT_TRUE(has("bad.toml:6:10: 'world.colour' is not a known key"));
  EXPECT_TRUE(has("needs exactly one of radius_m"));
}

TEST(Scenario, SyntaxErrorsSayWhere) {
  const ScenarioLoad load = ParseScenario("name = \"x\"\nduration_s = = 3\n", "s.toml");
  ASSERT_EQ(load.errors.size(), 1u);
  EXPECT_EQ(load.errors[0].rfind("s.toml:2:", 0), 0u) << load.errors[0];  // Line 2, and its column.
}

TEST(Scenario, ReadsAWholeScenario) {
  const ScenarioLoad load = ParseScenario(
      "name = \"walk\"\nduration_s = 30\n"
      "[world]\nkind = \"sidewalk\"\nwidth_m = 2\nlength_m = 50\nlighting = 0.5\ntexture_seed = 4\n"
      "[start]\nx_m = 1\ny_m = 0.2\nheading_deg = 10\n"
      "[[obstacles]]\nx_m = 10\ny_m = 0.5\nradius_m = 0.25\nvx_mps = -1\n"
      "[[obstacles]]\nx_m = 20\ny_m = -0.5\nsize_m = [0.4, 0.6]\n"
      "[goal]\nx_m = 40\n[camera]\ntilt_deg = -5\n[vision]\noutdoor = true\n",
      "ok.toml");
  ASSERT_TRUE(load.scenario) << (load.errors.empty() ? "" : load.errors[0]);
  const Scenario& s = *load.scenario;
  EXPECT_EQ(s.world.kind, WorldKind::kSidewalk);
  EXPECT_NEAR(s.start.yaw_rad, 10 * M_PI / 180, 1e-12);
  ASSERT_EQ(s.world.obstacles.size(), 2u);
  EXPECT_EQ(s.world.obstacles[1].shape, Obstacle::Shape::kBox);
  EXPECT_DOUBLE_EQ(s.world.obstacles[0].velocity_mps.x, -1.0);
  EXPECT_DOUBLE_EQ(*s.goal_x_m, 40.0);
  EXPECT_TRUE(s.outdoor);
  EXPECT_DOUBLE_EQ(s.camera.tilt_deg, -5.0);
}

// Issue 13: where the simulated base's odometry begins, and back and forth between its frame
// and the world's.
TEST(Scenario, TheOdometryOriginIsReadCheckedAndTurnedBothWays) {
  const std::string head =
      "name = \"o\"\nduration_s = 10\n[world]\nkind = \"corridor\"\n[start]\nx_m = 1\n";
  const ScenarioLoad bad =
      ParseScenario(head + "[odometry]\nx_m = 3\nheading_deg = 200\nz_m = 1\n", "o.toml");
  EXPECT_FALSE(bad.scenario);
  ASSERT_EQ(bad.errors.size(), 2u);
  EXPECT_NE(bad.errors[0].find("o.toml:9:15: 'odometry.heading_deg'"), std::string::npos)
      << bad.errors[0];
  EXPECT_NE(bad.errors[1].find("'odometry.z_m' is not a known key"), std::string::npos)
      << bad.errors[1];
  const ScenarioLoad none = ParseScenario(head, "n.toml");
  ASSERT_TRUE(none.scenario);
  EXPECT_FALSE(none.scenario->odometry_origin);
  const RobotPose p{12.5, -0.75, 0.3};
  const RobotPose same = OdometryPose(*none.scenario, p);  // The world's frame: as it is.
  EXPECT_EQ(same.x_m, p.x_m);
  EXPECT_EQ(same.y_m, p.y_m);
  EXPECT_EQ(same.yaw_rad, p.yaw_rad);
  const ScenarioLoad ok = ParseScenario(
      head + "[odometry]\nx_m = -600.0\ny_m = 530.0\nheading_deg = 120.0\n", "k.toml");
  ASSERT_TRUE(ok.scenario) << (ok.errors.empty() ? "" : ok.errors[0]);
  const RobotPose o = OdometryPose(*ok.scenario, p);
  // The origin itself reads (0, 0, 0); a metre along its heading reads (1, 0).
  const RobotPose zero = OdometryPose(*ok.scenario, {-600, 530, 120 * M_PI / 180});
  EXPECT_NEAR(std::hypot(zero.x_m, zero.y_m), 0, 1e-9);
  EXPECT_NEAR(zero.yaw_rad, 0, 1e-12);
  const RobotPose ahead = OdometryPose(
      *ok.scenario, {-600 + std::cos(120 * M_PI / 180), 530 + std::sin(120 * M_PI / 180), 0});
  EXPECT_NEAR(ahead.x_m, 1, 1e-9);
  EXPECT_NEAR(ahead.y_m, 0, 1e-9);
  const RobotPose back = WorldPose(*ok.scenario, o);
  EXPECT_NEAR(back.x_m, p.x_m, 1e-9);
  EXPECT_NEAR(back.y_m, p.y_m, 1e-9);
  EXPECT_NEAR(back.yaw_rad, p.yaw_rad, 1e-12);
  const std::string text = ScenarioToml(*ok.scenario);
  EXPECT_NE(text.find("[odometry]\nx_m = -600.0\ny_m = 530.0\nheading_deg = 120.0\n"),
            std::string::npos)
      << text;
  const ScenarioLoad again = ParseScenario(text, "again.toml");
  ASSERT_TRUE(again.scenario) << text;
  EXPECT_EQ(ScenarioToml(*again.scenario), text);
}

TEST(Scenario, OdometryErrorsAndLocalizationAreReadCheckedAndWrittenBack) {
  const std::string head =
      "name = \"o\"\nduration_s = 10\n[world]\nkind = \"corridor\"\n[start]\nx_m = 1\n";
  const ScenarioLoad bad = ParseScenario(
      head + "[odometry]\nscale = 1.5\nslip_m = -1\n[localization]\nstart = \"known\"\n", "o.toml");
  EXPECT_FALSE(bad.scenario);
  ASSERT_EQ(bad.errors.size(), 3u);
  EXPECT_NE(bad.errors[0].find("'odometry.scale'"), std::string::npos) << bad.errors[0];
  EXPECT_NE(bad.errors[1].find("'odometry.slip_m'"), std::string::npos) << bad.errors[1];
  // A corridor has no floor plan to find oneself on.
  EXPECT_NE(bad.errors[2].find("'localization.start' is for a floor plan"), std::string::npos)
      << bad.errors[2];
  const ScenarioLoad ok = ParseScenario(
      head + "[odometry]\nscale = 1.03\nturn_scale = 0.98\nslip_m = 0.02\nturn_slip_deg = 1.0\n"
             "seed = 9\n",
      "k.toml");
  ASSERT_TRUE(ok.scenario) << (ok.errors.empty() ? "" : ok.errors[0]);
  EXPECT_FALSE(ok.scenario->odometry_origin);  // Errors alone move no origin.
  EXPECT_EQ(ok.scenario->odometry_errors.scale, 1.03);
  EXPECT_EQ(ok.scenario->odometry_errors.seed, 9u);
  const std::string text = ScenarioToml(*ok.scenario);
  const ScenarioLoad again = ParseScenario(text, "again.toml");
  ASSERT_TRUE(again.scenario) << text;
  EXPECT_EQ(ScenarioToml(*again.scenario), text);
  EXPECT_EQ(again.scenario->odometry_errors.turn_slip_deg, 1.0);
}

// Issue 15: 10 000 obstacles ran for more than 5 minutes for 20 simulated seconds, silently.
// The scenario is bounded, and the sensors look only at what is near: far obstacles change
// nothing in the scan or the frame.
TEST(Scenario, ObstaclesAreBounded) {
  std::string text = "name = \"crowd\"\nduration_s = 5\n[world]\nkind = \"corridor\"\n";
  for (std::size_t i = 0; i <= kMaxObstacles; ++i) {
    text += "[[obstacles]]\nx_m = " + std::to_string(5 + i % 30) + "\ny_m = 0\nradius_m = 0.1\n";
  }
  const ScenarioLoad load = ParseScenario(text, "crowd.toml");
  EXPECT_FALSE(load.scenario);
  ASSERT_EQ(load.errors.size(), 1u);
  EXPECT_NE(load.errors[0].find("at most 2000"), std::string::npos) << load.errors[0];
}

TEST(SimSensors, ObstaclesOutOfRangeOrBehindChangeNothing) {
  World near = Corridor(2.4, 1000.0);
  Obstacle box;
  box.shape = Obstacle::Shape::kBox;
  box.centre_m = {4.0, 0.3};
  box.size_m = {0.5, 0.5};
  near.obstacles.push_back(box);
  World crowded = near;
  for (int i = 0; i < 1999; ++i) {
    Obstacle o;
    o.centre_m = {i % 2 ? 60.0 + i * 0.4 : -10.0 - i * 0.01, (i % 5 - 2) * 0.3};
    o.radius_m = 0.2;
    crowded.obstacles.push_back(o);
  }
  EXPECT_EQ(crowded.ObstaclesNear({1.0, 0.0}, 5.6, 0).size(), 1u);
  LidarModel m;
  SimLidar a(m), b(m);  // Same noise seed.
  EXPECT_EQ(a.Scan(near, {1.0, 0.0, 0.0}, 0).ranges_mm,
            b.Scan(crowded, {1.0, 0.0, 0.0}, 0).ranges_mm);
  SimCamera cam({});
  const cv::Mat fa = cam.Render(near, {1, 0, 0}, 0, 5), fb = cam.Render(crowded, {1, 0, 0}, 0, 5);
  EXPECT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0.0);
  // An obstacle within range but beside the camera is kept (it may be in the wide view).
  World beside = Corridor(2.4, 100.0);
  Obstacle o;
  o.centre_m = {1.0, 1.0};
  beside.obstacles.push_back(o);
  EXPECT_EQ(beside.ObstaclesNear({1.0, 0.0}, 40, 0, cv::Point2d(1, 0)).size(), 1u);
}

TEST(Scenario, PressesAreReadAndCheckedWithTheirLine) {
  const std::string head = "name = \"p\"\nduration_s = 5\n[world]\nkind = \"corridor\"\n";
  const ScenarioLoad ok = ParseScenario(
      head +
          "[[presses]]\nt_s = 1\ngesture = \"click2\"\n[[presses]]\nt_s = 2\nbutton = "
          "\"up\"\ngesture = \"hold1\"\n",
      "ok.toml");
  ASSERT_TRUE(ok.scenario) << (ok.errors.empty() ? "" : ok.errors[0]);
  ASSERT_EQ(ok.scenario->presses.size(), 2u);
  EXPECT_EQ(ok.scenario->presses[0].button, "main");
  EXPECT_EQ(ok.scenario->presses[1].gesture, "hold1");
  const ScenarioLoad bad = ParseScenario(
      head +
          "[[presses]]\nt_s = 4\ngesture = \"wiggle\"\n[[presses]]\nt_s = 2\nbutton = "
          "\"sideways\"\n",
      "bad.toml");
  EXPECT_FALSE(bad.scenario);
  std::string all;
  for (const auto& e : bad.errors) all += e + "\n";
  EXPECT_NE(all.find("bad.toml:5: 'presses[0].gesture' is \"wiggle\""), std::string::npos) << all;
  EXPECT_NE(all.find("'presses[1].button' is \"sideways\""), std::string::npos) << all;
  EXPECT_NE(all.find("comes before the press above it"), std::string::npos) << all;
}

TEST(SimWorld, AWalkerWhoYieldsStopsForTheRobotInTheirWayAndWalksOnAfter) {
  World w = Corridor();
  Obstacle person;
  person.centre_m = {6.0, 0.0};
  person.velocity_mps = {-1.0, 0.0};
  person.yields = true;
  w.obstacles = {person, person};
  w.obstacles[1].yields = false;  // The other walks on regardless.
  w.obstacles[1].centre_m.y = 0.0;
  const cv::Point2d robot(3.0, 0.0);
  const double r = 0.17;
  for (double t = 0; t < 5.0; t += 0.01) w.Yield(robot, r, t, 0.01);
  // The one who yields stopped a second's walk and 0.4 m short of the robot and stands there.
  const double gap = std::hypot(w.obstacles[0].CentreAt(5.0).x - robot.x, 0) - r - 0.25;
  EXPECT_NEAR(gap, 1.0 + 0.4, 0.1);
  EXPECT_NEAR(w.obstacles[0].held_s, 5.0 - (6.0 - 3.0 - r - 0.25 - 0.4 - 1.0), 0.2);
  EXPECT_LT(w.obstacles[1].CentreAt(5.0).x, 1.5);  // Walked through where the robot is.
  // The robot steps aside: the walker goes on.
  const double x_held = w.obstacles[0].CentreAt(5.0).x;
  for (double t = 5.0; t < 7.0; t += 0.01) w.Yield({3.0, 1.0}, r, t, 0.01);
  EXPECT_LT(w.obstacles[0].CentreAt(7.0).x, x_held - 1.5);
  // Behind them, the robot holds nobody up.
  Obstacle ahead = person;
  ahead.velocity_mps = {0.5, 0.0};
  World v = Corridor();
  v.obstacles = {ahead};
  for (double t = 0; t < 2.0; t += 0.01) v.Yield({5.6, 0.0}, r, t, 0.01);
  EXPECT_EQ(v.obstacles[0].held_s, 0.0);
}

TEST(SimWorld, AWalkerCanWaitBeforeSteppingOut) {
  Obstacle o;
  o.centre_m = {10.0, -1.0};
  o.velocity_mps = {0.0, 0.8};
  o.walks_after_s = 4.0;
  EXPECT_EQ(o.CentreAt(0.0), o.CentreAt(4.0));
  EXPECT_NEAR(o.CentreAt(5.0).y, -0.2, 1e-9);
}

TEST(RandomWorld, TheSameSeedGivesTheSameWorldAndItReadsBackFromItsFile) {
  const Scenario a = RandomScenario(7), b = RandomScenario(7), c = RandomScenario(8);
  EXPECT_EQ(ScenarioToml(a), ScenarioToml(b));
  EXPECT_NE(ScenarioToml(a), ScenarioToml(c));
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const Scenario s = RandomScenario(seed);
    const std::string text = ScenarioToml(s, "seed " + std::to_string(seed));
    const ScenarioLoad back = ParseScenario(text, "random.toml");
    ASSERT_TRUE(back.scenario) << (back.errors.empty() ? "" : back.errors[0]) << "\n" << text;
    // Written to the millimetre: the file's own round trip is exact.
    EXPECT_EQ(ScenarioToml(*back.scenario, "seed " + std::to_string(seed)), text);
    ASSERT_EQ(back.scenario->world.obstacles.size(), s.world.obstacles.size());
    for (std::size_t i = 0; i < s.world.obstacles.size(); ++i) {
      const Obstacle &x = s.world.obstacles[i], &y = back.scenario->world.obstacles[i];
      EXPECT_NEAR(x.centre_m.x, y.centre_m.x, 0.0006);
      EXPECT_NEAR(x.centre_m.y, y.centre_m.y, 0.0006);
      EXPECT_EQ(x.yields, y.yields);
      EXPECT_NEAR(x.walks_after_s, y.walks_after_s, 0.0006);
      EXPECT_EQ(x.shape, y.shape);
    }
    EXPECT_EQ(back.scenario->world.doors.size(), s.world.doors.size());
  }
}

TEST(RandomWorld, EveryWorldIsAFairTest) {
  int boxes = 0, people_standing = 0, oncoming = 0, ahead = 0, crossing = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const Scenario s = RandomScenario(seed);
    const double half = s.world.width_m / 2;
    ASSERT_TRUE(s.goal_x_m);
    for (const Obstacle& o : s.world.obstacles) {
      const double across = o.shape == Obstacle::Shape::kBox ? o.size_m.y / 2 : o.radius_m;
      if (!o.Moves()) {
        // A way past it, and nothing at the start.
        EXPECT_GE(std::max(half - (o.centre_m.y + across), (o.centre_m.y - across) + half),
                  kWayPastM - 1e-9)
            << seed;
        EXPECT_GT(o.centre_m.x - o.BoundingRadius() - s.start.x_m, 3.5) << seed;
        (o.shape == Obstacle::Shape::kBox ? boxes : people_standing) += 1;
        continue;
      }
      EXPECT_TRUE(o.yields) << seed;
      if (o.velocity_mps.x < 0) ++oncoming;
      if (o.velocity_mps.x > 0) ++ahead;
      if (o.velocity_mps.y != 0) {
        ++crossing;
        // Steps out while the robot, at its top speed, is still 3 m short of the crossing.
        EXPECT_LE(s.start.x_m + 0.5 * o.walks_after_s, o.centre_m.x - 3.0 + 1e-9) << seed;
      }
    }
  }
  // Every kind is drawn, often.
  EXPECT_GT(boxes, 100);
  EXPECT_GT(people_standing, 100);
  EXPECT_GT(oncoming, 50);
  EXPECT_GT(ahead, 20);
  EXPECT_GT(crossing, 50);
}

// Random things on the shipped floor plans (issue 15): the same seed gives the same world, it
// reads back from its file, and it is a fair test, checked apart from how it was drawn: with
// every static thing made solid, a disc 0.9 m wide still finds its way along each leg of the
// user's route (start, each press's place, the goal), nothing stands within 3.5 m of the start
// or 2.5 m of a press's place, nothing is in a wall, and everyone walking yields.
class RandomFloorPlan : public ::testing::TestWithParam<const char*> {};

// Freiburg 079's turns, seed 13: the route turns round, and someone waiting to step out across
// it on the way back stood 0.42 m from the start, on the robot (a bump at 0.1 s).
TEST(RandomFloorPlan, NoOneWaitsOnTheRobotsStart) {
  const ScenarioLoad base =
      LoadScenario(std::string(IDOG_CONFIG_DIR) + "/scenarios/freiburg_turns.toml");
  ASSERT_TRUE(base.scenario);
  const auto s = RandomFloorPlanScenario(13, *base.scenario);
  ASSERT_TRUE(s);
  const cv::Point2d start(s->start.x_m, s->start.y_m);
  for (const Obstacle& o : s->world.obstacles) {
    EXPECT_GT(cv::norm(o.centre_m - start), o.BoundingRadius() + BaseModel{}.radius_m + 0.5);
  }
}

TEST_P(RandomFloorPlan, EveryWorldIsAFairTest) {
  const std::string path = std::string(IDOG_CONFIG_DIR) + "/scenarios/" + GetParam() + ".toml";
  const ScenarioLoad base = LoadScenario(path);
  ASSERT_TRUE(base.scenario) << base.errors[0];
  const OccupancyGrid& map = *base.scenario->world.map;
  std::vector<cv::Point2d> stops = {{base.scenario->start.x_m, base.scenario->start.y_m}};
  for (const ScriptedPress& p : base.scenario->presses) {
    if (p.at_m) stops.push_back(*p.at_m);
  }
  stops.push_back(*base.scenario->goal_xy_m);
  // Each leg's clearance: 0.45 m (a way 0.9 m wide), or less where the floor plan itself
  // allows no more (a press's place 0.4 m from a wall).
  std::vector<double> clearance;
  for (std::size_t i = 1; i < stops.size(); ++i) {
    double c = 0.45;
    while (c > 0.3 && !ShortestFreePath(map, stops[i - 1], stops[i], c)) c -= 0.05;
    clearance.push_back(c);
  }
  int things = 0, walking = 0;
#ifdef IDOG_SANITIZED
  const std::uint64_t seeds = 3;  // The same code; a map's Dijkstra is slow under ASan.
#else
  const std::uint64_t seeds = 12;
#endif
  for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
    const auto s = RandomFloorPlanScenario(seed, *base.scenario);
    ASSERT_TRUE(s) << seed;
    EXPECT_EQ(ScenarioToml(*s), ScenarioToml(*RandomFloorPlanScenario(seed, *base.scenario)));
    EXPECT_EQ(s->presses.size(), base.scenario->presses.size());
    const ScenarioLoad back = ParseScenario(ScenarioToml(*s), path);
    ASSERT_TRUE(back.scenario) << back.errors[0];
    EXPECT_EQ(back.scenario->world.obstacles.size(), s->world.obstacles.size());
    cv::Mat solid(map.rows(), map.cols(), CV_8UC1);
    for (int r = 0; r < map.rows(); ++r) {
      for (int c = 0; c < map.cols(); ++c) {
        bool x = map.Solid({c, r});
        for (const Obstacle& o : s->world.obstacles) {
          if (!o.Moves()) x = x || o.SurfaceDistance(map.CentreOf({c, r}), 0) < map.resolution_m();
        }
        solid.at<std::uint8_t>(map.rows() - 1 - r, c) = x ? 255 : 0;
      }
    }
    const OccupancyGrid with_things(solid, map.resolution_m(), map.origin_m());
    for (std::size_t i = 1; i < stops.size(); ++i) {
      EXPECT_TRUE(ShortestFreePath(with_things, stops[i - 1], stops[i], clearance[i - 1]))
          << GetParam() << " seed " << seed << ": no way past on leg " << i;
    }
    for (const Obstacle& o : s->world.obstacles) {
      EXPECT_GT(map.WallDistance(o.centre_m), 0.1) << seed;
      // No one waits where the robot stands at the start (a route that turns round passes it).
      EXPECT_GT(std::hypot(o.centre_m.x - stops[0].x, o.centre_m.y - stops[0].y),
                o.BoundingRadius() + BaseModel{}.radius_m + 0.5)
          << seed;
      if (o.Moves()) {
        EXPECT_TRUE(o.yields) << seed;
        ++walking;
        continue;
      }
      ++things;
      EXPECT_GT(std::hypot(o.centre_m.x - stops[0].x, o.centre_m.y - stops[0].y), 3.5) << seed;
      for (std::size_t i = 1; i + 1 < stops.size(); ++i) {
        EXPECT_GT(std::hypot(o.centre_m.x - stops[i].x, o.centre_m.y - stops[i].y), 2.5) << seed;
      }
    }
  }
  EXPECT_GT(things, static_cast<int>(seeds) / 4) << GetParam();
  RecordProperty("things", things);
  RecordProperty("walking", walking);
}

INSTANTIATE_TEST_SUITE_P(SharedFloorPlans, RandomFloorPlan,
                         ::testing::Values("freiburg_corridor", "intel_corridor", "intel_loop",
                                           "csail_corridor", "csail_junctions"));

}  // namespace
}  // namespace idog::devices::sim
