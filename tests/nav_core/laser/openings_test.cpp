// The opening finder (issue 13): on drawn corridors (a side corridor, a door behind someone,
// a dead end, a T), and on real scans of the corridor of Freiburg building 079
// (../shared/data/lidar, a SICK laser clipped to the URG-04LX's 5.6 m), hand-labelled from
// the floor plan made from the same log (../shared/data/maps/freiburg-079.png).
#include "nav_core/laser/openings.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/support/carmen_log.hpp"

namespace idog::nav {
namespace {

// The returns of a laser at the origin, beams every 0.35 degrees over +-120, in a world of
// segments (x0, y0, x1, y1), nearest hit within 5.6 m.
struct Segment {
  double x0, y0, x1, y1;
};
std::vector<cv::Point2d> Scan(const std::vector<Segment>& world) {
  std::vector<cv::Point2d> out;
  for (double a = -120; a <= 120; a += 0.3515625) {
    const double dx = std::cos(a * M_PI / 180), dy = std::sin(a * M_PI / 180);
    double best = 5.6;
    for (const Segment& s : world) {
      const double ex = s.x1 - s.x0, ey = s.y1 - s.y0;
      const double den = dx * ey - dy * ex;
      if (std::abs(den) < 1e-12) continue;
      const double t = (s.x0 * ey - s.y0 * ex) / den;  // Along the beam.
      const double u = (s.x0 * dy - s.y0 * dx) / den;  // Along the segment.
      if (t > 0.02 && u >= 0 && u <= 1) best = std::min(best, t);
    }
    if (best < 5.6) out.push_back({best * dx, best * dy});
  }
  return out;
}

TEST(Openings, ASideCorridorOnTheLeftIsFoundWithItsEdges) {
  // Walls at +-1.2; on the left a corridor 1.5 m wide from x = 2.0 to 3.5, 6 m deep.
  const auto pts = Scan({{-2, 1.2, 2.0, 1.2},
                         {3.5, 1.2, 8, 1.2},
                         {2.0, 1.2, 2.0, 7.2},
                         {3.5, 1.2, 3.5, 7.2},
                         {-2, -1.2, 8, -1.2}});
  const OpeningsReport r = FindOpenings(pts, 0.0, {}, {});
  ASSERT_TRUE(r.left_wall_m && r.right_wall_m);
  EXPECT_NEAR(*r.left_wall_m, 1.2, 0.02);
  EXPECT_NEAR(*r.right_wall_m, -1.2, 0.02);
  ASSERT_EQ(r.openings.size(), 1u);
  EXPECT_EQ(r.openings[0].side, Side::kLeft);
  EXPECT_NEAR(r.openings[0].start_m, 2.0, 0.05);
  EXPECT_NEAR(r.openings[0].end_m, 3.5, 0.05);
  EXPECT_GE(r.openings[0].depth_m, 0.8);
  EXPECT_EQ(r.ahead, AheadKind::kGoesOn);
  // Turned 10 degrees to the left of the corridor (heading -10 degrees: it runs to the right),
  // the same opening.
  std::vector<cv::Point2d> turned;
  const double a = -10 * M_PI / 180;
  for (const auto& p : pts) {
    turned.push_back(
        {std::cos(a) * p.x - std::sin(a) * p.y, std::sin(a) * p.x + std::cos(a) * p.y});
  }
  const OpeningsReport t = FindOpenings(turned, a, {}, {});
  ASSERT_EQ(t.openings.size(), 1u);
  EXPECT_NEAR(t.openings[0].start_m, 2.0, 0.05);
  EXPECT_NEAR(t.openings[0].end_m, 3.5, 0.05);
}

TEST(Openings, ABeamThroughAGapMakesTheDepthButNotThePassableDepth) {
  // On the left, beside the robot, a recess 1.4 m wide (x from -0.1 to 1.3) and 0.6 m deep
  // with a slot 0.2 m wide at its near end going on 4 m (Freiburg 079's recess, whose beams
  // into the room beyond made it 5 m deep).
  const auto recess_scan = Scan({{-2, 1.2, -0.1, 1.2},
                                 {-0.1, 1.2, -0.1, 5.8},
                                 {0.1, 1.8, 0.1, 5.8},
                                 {0.1, 1.8, 1.3, 1.8},
                                 {1.3, 1.2, 1.3, 1.8},
                                 {1.3, 1.2, 8, 1.2},
                                 {-2, -1.2, 8, -1.2}});
  const OpeningsReport r = FindOpenings(recess_scan, 0.0, 1.2, -1.2);
  ASSERT_EQ(r.openings.size(), 1u);
  const Opening& recess = r.openings[0];
  EXPECT_EQ(recess.side, Side::kLeft);
  EXPECT_GE(recess.depth_m, 2.0) << "the beam down the slot was not seen: the test tests nothing";
  EXPECT_NEAR(recess.passable_depth_m, 0.6, 0.1);
  // A side corridor 1.5 m wide and 6 m deep, beside the robot: deep all across.
  const auto side_scan = Scan({{-2, 1.2, -0.75, 1.2},
                               {-0.75, 1.2, -0.75, 7.2},
                               {0.75, 1.2, 0.75, 7.2},
                               {0.75, 1.2, 8, 1.2},
                               {-2, -1.2, 8, -1.2}});
  const OpeningsReport s = FindOpenings(side_scan, 0.0, 1.2, -1.2);
  ASSERT_EQ(s.openings.size(), 1u);
  EXPECT_GE(s.openings[0].passable_depth_m, 1.0);
  EXPECT_LE(s.openings[0].passable_depth_m, s.openings[0].depth_m);
}

TEST(Openings, SomeoneInFrontOfTheWallIsNotAnOpeningNorIsANiche) {
  // A person (a 0.5 m square, near enough) beside the right wall at x = 2 hides the wall
  // behind them; a niche 0.3 m deep on the left is not a way on.
  const auto pts = Scan({{-2, 1.2, 2.0, 1.2},
                         {2.0, 1.5, 3.5, 1.5},
                         {2.0, 1.2, 2.0, 1.5},
                         {3.5, 1.2, 3.5, 1.5},
                         {3.5, 1.2, 8, 1.2},
                         {-2, -1.2, 8, -1.2},
                         {1.8, -0.9, 2.3, -0.9},
                         {1.8, -0.9, 1.8, -0.4},
                         {1.8, -0.4, 2.3, -0.4}});
  const OpeningsReport r = FindOpenings(pts, 0.0, 1.2, -1.2);
  for (const Opening& o : r.openings) {
    ADD_FAILURE() << ToString(o.side) << " " << o.start_m << ".." << o.end_m << " depth "
                  << o.depth_m;
  }
}

TEST(Openings, ADeadEndAndATAreToldApart) {
  // Ends 4 m ahead with no way on.
  const auto dead = Scan({{-2, 1.2, 4, 1.2}, {-2, -1.2, 4, -1.2}, {4, -1.2, 4, 1.2}});
  const OpeningsReport d = FindOpenings(dead, 0.0, {}, {});
  ASSERT_TRUE(d.end_m);
  EXPECT_NEAR(*d.end_m, 4.0, 0.05);
  EXPECT_EQ(d.ahead, AheadKind::kEnds);
  EXPECT_TRUE(d.openings.empty());
  // A T: the corridor meets one across it, 1.6 m wide, from x = 2.4 to 4.0.
  const auto tee = Scan({{-2, 1.2, 2.4, 1.2},
                         {-2, -1.2, 2.4, -1.2},
                         {2.4, 1.2, 2.4, 6},
                         {2.4, -1.2, 2.4, -6},
                         {4.0, -6, 4.0, 6}});
  const OpeningsReport t = FindOpenings(tee, 0.0, {}, {});
  ASSERT_TRUE(t.end_m);
  EXPECT_NEAR(*t.end_m, 4.0, 0.05);
  EXPECT_EQ(t.ahead, AheadKind::kEndsT);
  ASSERT_EQ(t.openings.size(), 2u);
  for (const Opening& o : t.openings) {
    EXPECT_NEAR(o.start_m, 2.4, 0.05);
    EXPECT_NEAR(o.end_m, 4.0, 0.1);
    EXPECT_GE(o.width_m(), 1.2);  // Wide enough to turn into (min_turn_width_m).
  }
  // Only the left way on.
  const auto ell =
      Scan({{-2, 1.2, 2.4, 1.2}, {-2, -1.2, 4.0, -1.2}, {2.4, 1.2, 2.4, 6}, {4.0, -1.2, 4.0, 6}});
  EXPECT_EQ(FindOpenings(ell, 0.0, {}, {}).ahead, AheadKind::kEndsLeft);
}

TEST(Openings, ANarrowingIsNotTheCorridorsEnd) {
  // Door jambs 2 m ahead, one from each wall of a 3 m corridor, leave 0.8 m between them: a
  // way through, not a wall across, though they cover more of the width (70%) than a wall
  // across needs (end_cover). A pillar and a stub across a corridor of Freiburg's building
  // 079 did so, and iDog stopped there to ask the way. The corridor ends at its wall 4.5 m on.
  // The jambs reach from the walls to `inner` either side of the middle, 0.2 m deep.
  const auto jambs = [](double inner) {
    return Scan({{-2, 1.5, 8, 1.5},
                 {-2, -1.5, 8, -1.5},
                 {2.0, 1.5, 2.0, inner},
                 {2.0, inner, 2.2, inner},
                 {2.2, inner, 2.2, 1.5},
                 {2.0, -1.5, 2.0, -inner},
                 {2.0, -inner, 2.2, -inner},
                 {2.2, -inner, 2.2, -1.5},
                 {4.5, -1.5, 4.5, 1.5}});
  };
  const OpeningsReport r = FindOpenings(jambs(0.4), 0.0, 1.5, -1.5);
  ASSERT_TRUE(r.end_m);
  EXPECT_NEAR(*r.end_m, 4.5, 0.05);
  // Closed to a door's width (0.6 m, under min_width_m), it is a wall across.
  const OpeningsReport s = FindOpenings(jambs(0.3), 0.0, 1.5, -1.5);
  ASSERT_TRUE(s.end_m);
  EXPECT_NEAR(*s.end_m, 2.0, 0.05);
}

#ifdef IDOG_LIDAR_DIR
constexpr double kFreiburgCorridorRad = -4.8 * M_PI / 180;

// The corridor's direction relative to the robot, the way it faces along it.
double CorridorHeading(const testing::CarmenScan& s) {
  const double east = std::remainder(kFreiburgCorridorRad - s.theta_rad, 2 * M_PI);
  const double west = std::remainder(kFreiburgCorridorRad + M_PI - s.theta_rad, 2 * M_PI);
  const double h = std::abs(east) < std::abs(west) ? east : west;
  return std::abs(h) < 20 * M_PI / 180 ? h : 0.0;  // Across the corridor: its own frame.
}

struct Label {
  int scan;
  std::vector<std::pair<Side, std::pair<double, double>>> openings;  // Side, start, end.
  AheadKind ahead;
};

TEST(Openings, RealFreiburgScansMatchTheirHandLabels) {
  // Each scan looked at over the floor plan around its pose: the doorways there (open doors
  // into offices, as the map shows free floor beyond a break in the wall's line), their
  // edges read off the map along the wall's line; found to 0.2 m (a cell is 0.05 m, a
  // doorway's jamb a few cells).
  const std::vector<Label> labels = {
      {50, {{Side::kRight, {3.05, 3.85}}}, AheadKind::kGoesOn},
      {325, {{Side::kLeft, {0.4, 1.3}}, {Side::kRight, {0.3, 1.2}}}, AheadKind::kGoesOn},
      // Two doors on the left (a post between the first and a gap too narrow to count).
      {600,
       {{Side::kLeft, {1.5, 2.4}}, {Side::kLeft, {3.75, 4.55}}, {Side::kRight, {1.5, 2.35}}},
       AheadKind::kGoesOn},
      // Facing the corridor's west end: it meets a passage across, a T.
      {1400, {{Side::kLeft, {1.0, 2.3}}, {Side::kRight, {1.9, 3.4}}}, AheadKind::kEndsT},
  };
  std::vector<int> wanted;
  for (const Label& l : labels) wanted.push_back(l.scan);
  // The corridor runs at -4.8 degrees in the map's frame (east) or 175.2 (west); the scan at
  // 1400 faces the west end, in the passage across it.
  const auto scans = testing::LoadCarmenScans(
      std::string(IDOG_LIDAR_DIR) + "/freiburg-079/freiburg-079-corrected.log", wanted);
  ASSERT_EQ(scans.size(), labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const Label& l = labels[i];
    const OpeningsReport r = FindOpenings(scans[i].Points(), CorridorHeading(scans[i]), {}, {});
    EXPECT_EQ(r.ahead, l.ahead) << "scan " << l.scan;
    ASSERT_EQ(r.openings.size(), l.openings.size()) << "scan " << l.scan;
    for (std::size_t k = 0; k < l.openings.size(); ++k) {
      EXPECT_EQ(r.openings[k].side, l.openings[k].first) << "scan " << l.scan;
      EXPECT_NEAR(r.openings[k].start_m, l.openings[k].second.first, 0.2) << "scan " << l.scan;
      EXPECT_NEAR(r.openings[k].end_m, l.openings[k].second.second, 0.2) << "scan " << l.scan;
    }
  }
}

TEST(Openings, RealFreiburgDoorsAreFoundAsItPassesThem) {
  // Scans 2900 to 2922: iDog's way east past two open doors facing each other, read off the
  // floor plan along the walls' lines at world x 7.26 to 8.05 (left, north) and 7.08 to 7.92
  // (right), until the corridor's east end is in view.
  std::vector<int> wanted;
  for (int i = 2900; i <= 2922; i += 2) wanted.push_back(i);
  const auto scans = testing::LoadCarmenScans(
      std::string(IDOG_LIDAR_DIR) + "/freiburg-079/freiburg-079-corrected.log", wanted);
  ASSERT_EQ(scans.size(), wanted.size());
  int found[2] = {0, 0};
  for (const auto& scan : scans) {
    const OpeningsReport r = FindOpenings(scan.Points(), CorridorHeading(scan), {}, {});
    for (const Opening& o : r.openings) {
      const double y = o.side == Side::kLeft ? *r.left_wall_m : *r.right_wall_m;
      const double c = kFreiburgCorridorRad;
      auto world_x = [&](double along) { return scan.x_m + std::cos(c) * along - std::sin(c) * y; };
      const double lo = o.side == Side::kLeft ? 7.26 : 7.08,
                   hi = o.side == Side::kLeft ? 8.05 : 7.92;
      EXPECT_NEAR(world_x(o.start_m), lo, 0.15) << "scan " << scan.index << " " << ToString(o.side);
      EXPECT_NEAR(world_x(o.end_m), hi, 0.15) << "scan " << scan.index << " " << ToString(o.side);
      ++found[o.side == Side::kLeft ? 0 : 1];
    }
  }
  // Seen from 2.5 m (the right) and from alongside (the left, whose far jamb hides it until
  // then), in most of the dozen scans.
  EXPECT_GE(found[0], 5);
  EXPECT_GE(found[1], 9);
}
#endif

}  // namespace
}  // namespace idog::nav
