#include <cmath>

#include <gtest/gtest.h>

#include "nav_core/laser/laser_scan.hpp"
#include "nav_core/laser/scan_filters.hpp"

namespace idog::nav {
namespace {

LaserScan ScanOf(std::vector<std::uint16_t> ranges) {
  LaserScan s;
  s.ranges_mm = std::move(ranges);
  return s;
}

TEST(ScanGeometry, Urg04lxSpansTwoHundredFortyDegrees) {
  const ScanGeometry g;
  EXPECT_DOUBLE_EQ(g.StepAngleRad() * 180 / M_PI, 0.3515625);
  EXPECT_NEAR(g.BeamAngleRad(0) * 180 / M_PI, -119.53125, 1e-9);
  EXPECT_NEAR(g.BeamAngleRad(681) * 180 / M_PI, 119.8828125, 1e-9);
  EXPECT_NEAR(g.BeamAngleRad(384 - 44), 0.0, 1e-12);  // Step 384 is straight ahead.
}

TEST(ScanToPoints, ErrorCodesAreNoReturnNeverObstaclesAtZero) {
  LaserScan s = ScanOf(std::vector<std::uint16_t>(682, 0));
  s.ranges_mm[340] = 1000;  // Straight ahead, 1 m.
  s.ranges_mm[341] = 7;     // Error code 7.
  s.ranges_mm[342] = 19;    // Still an error code.
  s.ranges_mm[343] = 20;    // The shortest real distance.
  const auto pts = ScanToPoints(s, LaserMount{0.1, 0.0, 0.0});
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_NEAR(pts[0].x, 1.1, 1e-9);
  EXPECT_NEAR(pts[0].y, 0.0, 1e-9);
}

TEST(ScanFilters, MedianRemovesASpikeAverageSmooths) {
  LaserScan s = ScanOf({1000, 1000, 300, 1000, 1000});
  EXPECT_EQ(MovingMedian(s, 3).ranges_mm[2], 1000);
  EXPECT_EQ(MovingAverage(s, 3).ranges_mm[2], 767);   // (1000 + 300 + 1000) / 3.
  EXPECT_EQ(MovingAverage(s, 3).ranges_mm[0], 1000);  // Edge: only the beams there are.
  EXPECT_EQ(MovingMedian(s, 1).ranges_mm[2], 300);    // Window 1 = unchanged.
}

TEST(ScanFilters, ErrorCodesStayOutOfTheWindowsAndStayErrors) {
  LaserScan s = ScanOf({1000, 0, 1200, 3, 1400});
  const LaserScan avg = MovingAverage(s, 3);
  EXPECT_EQ(avg.ranges_mm[1], 0);  // Still no return.
  EXPECT_EQ(avg.ranges_mm[3], 3);
  EXPECT_EQ(avg.ranges_mm[2], 1200);  // Its neighbours were errors: only itself counts.
  EXPECT_EQ(avg.ranges_mm[0], 1000);
  const LaserScan med = MovingMedian(ScanOf({1000, 0, 1200, 1300, 1400}), 5);
  EXPECT_EQ(med.ranges_mm[2], 1250);  // Median of 1000, 1200, 1300, 1400.
}

}  // namespace
}  // namespace idog::nav
