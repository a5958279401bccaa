// The way to a place: A* over a floor plan's free floor kept to corridors' middles, and the
// turns read off it; on drawn plans, and on the real buildings' plans against the turns the
// shipped scenarios' users asked for at the same junctions.
#include "nav_core/route/route_planner.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "devices/sim/occupancy_map.hpp"

namespace idog::nav {
namespace {

// A plan drawn in image coordinates (row 0 at the top, 5 cm cells, origin at the lower-left
// corner (0, 0)): everything occupied but the free rectangles given, in metres (x, y of the
// lower-left corner, width, height).
std::shared_ptr<const FloorPlan> Drawn(double w_m, double h_m,
                                       const std::vector<cv::Rect2d>& free) {
  const double res = 0.05;
  const int cols = static_cast<int>(std::lround(w_m / res));
  const int rows = static_cast<int>(std::lround(h_m / res));
  cv::Mat f(rows, cols, CV_8UC1, cv::Scalar(0)), o(rows, cols, CV_8UC1, cv::Scalar(255));
  for (const cv::Rect2d& r : free) {
    const int x0 = static_cast<int>(std::lround(r.x / res));
    const int x1 = static_cast<int>(std::lround((r.x + r.width) / res));
    const int y1 = rows - static_cast<int>(std::lround(r.y / res));
    const int y0 = rows - static_cast<int>(std::lround((r.y + r.height) / res));
    f(cv::Rect(x0, y0, x1 - x0, y1 - y0)).setTo(255);
    o(cv::Rect(x0, y0, x1 - x0, y1 - y0)).setTo(0);
  }
  return std::make_shared<FloorPlan>(f, o, res, cv::Point2d(0, 0));
}

std::string Sides(const Route& r) {
  std::string s;
  for (const RouteTurn& t : r.turns) s += t.left() ? "L" : "R";
  return s;
}

TEST(RoutePlanner, AnLShapedCorridorIsOneTurnAtItsCornerDownTheMiddle) {
  // A 2 m corridor east along y 9..11 from x 0.5 to 12, then south along x 10..12 to y 0.5.
  const auto plan = Drawn(14, 14, {{0.5, 9, 11.5, 2}, {10, 0.5, 2, 10.5}});
  const RoutePlanner planner(plan, {});
  const Route r = planner.Plan({1.5, 10}, {11, 1.5});
  ASSERT_TRUE(r.found) << r.why;
  EXPECT_EQ(Sides(r), "R");
  ASSERT_EQ(r.turns.size(), 1u);
  EXPECT_NEAR(r.turns[0].at_m.x, 11, 0.6);
  EXPECT_NEAR(r.turns[0].at_m.y, 10, 0.6);
  EXPECT_NEAR(r.turns[0].angle_rad, -std::numbers::pi / 2, 0.3);
  // Down the middle: along the straight stretches the way is at the corridor's middle.
  int middle = 0, stretch = 0;
  for (const cv::Point2d& p : r.path_m) {
    if (p.x > 2 && p.x < 9) {
      ++stretch;
      middle += std::abs(p.y - 10) < 0.1 ? 1 : 0;
    }
  }
  EXPECT_GT(stretch, 100);
  EXPECT_EQ(middle, stretch);
  EXPECT_NEAR(r.length_m, 9.5 + 8.5, 1.0);
}

TEST(RoutePlanner, AtATJunctionTheWayTurnsToTheSideThePlaceIsOn) {
  // A corridor north (x 5..7) meeting one east-west (y 10..12) at its top.
  const auto plan = Drawn(14, 14, {{5, 0.5, 2, 10}, {0.5, 10, 13, 2}});
  const RoutePlanner planner(plan, {});
  const Route west = planner.Plan({6, 1}, {1, 11});
  ASSERT_TRUE(west.found) << west.why;
  EXPECT_EQ(Sides(west), "L");
  const Route east = planner.Plan({6, 1}, {13, 11});
  ASSERT_TRUE(east.found);
  EXPECT_EQ(Sides(east), "R");
  // Straight on along a corridor: no turn.
  EXPECT_EQ(Sides(planner.Plan({1, 11}, {13, 11})), "");
}

TEST(RoutePlanner, APassageNarrowerThanTheRobotNeedsIsNoWay) {
  // Two rooms joined by a 0.5 m gap (clearance 0.35 m wants 0.7 m).
  const auto plan = Drawn(12, 6, {{0.5, 0.5, 5, 5}, {5.5, 2.75, 1, 0.5}, {6.5, 0.5, 5, 5}});
  const RoutePlanner planner(plan, {});
  const Route r = planner.Plan({2, 3}, {10, 3});
  EXPECT_FALSE(r.found);
  EXPECT_NE(r.why.find("no way there"), std::string::npos) << r.why;
  RouteOptions thin;
  thin.clearance_m = 0.2;
  thin.prefer_m = 0.5;
  EXPECT_TRUE(RoutePlanner(plan, thin).Plan({2, 3}, {10, 3}).found);
  // A place inside a wall is said so.
  EXPECT_NE(planner.Plan({2, 3}, {6, 5.8}).why.find("not on free floor"), std::string::npos);
}

TEST(RoutePlanner, OptionsAreChecked) {
  EXPECT_TRUE(RouteOptions{}.Validate().ok());
  RouteOptions o;
  o.prefer_m = 0.2;
  EXPECT_NE(o.Validate().message().find("prefer_m"), std::string::npos);
  o = {};
  o.turn_deg = 5;
  EXPECT_FALSE(o.Validate().ok());
}

#if defined(IDOG_MAPS_DIR)

std::shared_ptr<const FloorPlan> RealPlan(const std::string& name) {
  const auto load = devices::sim::LoadOccupancyMap(std::string(IDOG_MAPS_DIR) + "/" + name);
  if (!load.map) return nullptr;
  return std::make_shared<FloorPlan>(load.free_mask, load.occupied_mask, load.resolution_m,
                                     load.origin_m);
}

TEST(RoutePlanner, OnTheRealFloorPlansTheTurnsAreTheOnesTheScenariosUsersAskedFor) {
  // intel_corridor.toml: west to east along the Intel lab's north corridor, right at the hall's
  // corner (the user asked at 8.6, -0.3), down the east corridor to (13, -12).
  const auto intel = RealPlan("intel.yaml");
  ASSERT_TRUE(intel);
  const Route i = RoutePlanner(intel, {}).Plan({-7.0, -0.3}, {13.0, -12.0});
  ASSERT_TRUE(i.found) << i.why;
  EXPECT_EQ(Sides(i), "R");
  ASSERT_FALSE(i.turns.empty());
  EXPECT_LT(std::hypot(i.turns[0].at_m.x - 8.6, i.turns[0].at_m.y + 0.3), 3.0) << i.turns[0].at_m;
  // csail_junctions.toml: south down CSAIL's long corridor, left at (22.4, 12.5), right at
  // (25.5, 8.7), to (30, 0).
  const auto csail = RealPlan("csail.yaml");
  ASSERT_TRUE(csail);
  const Route c = RoutePlanner(csail, {}).Plan({22.85, 15.5}, {30.0, 0.0});
  ASSERT_TRUE(c.found) << c.why;
  std::string at;
  for (const RouteTurn& t : c.turns) {
    at += (t.left() ? "L(" : "R(") + std::to_string(t.at_m.x) + ", " + std::to_string(t.at_m.y) +
          ") ";
  }
  std::printf("intel: %.1f m, turns %s at (%.1f, %.1f); csail: %.1f m, turns %s\n", i.length_m,
              Sides(i).c_str(), i.turns[0].at_m.x, i.turns[0].at_m.y, c.length_m, at.c_str());
  EXPECT_EQ(Sides(c).substr(0, 2), "LR") << at;
  EXPECT_GE(c.length_m, 17.0);
}

#endif

}  // namespace
}  // namespace idog::nav
