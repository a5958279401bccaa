#include "nav_core/vision/image_line.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace idog::nav {
namespace {

TEST(ImageLine, SegmentNormalFormPassesThroughItsEndPoints) {
  for (const auto& [a, b] : {std::pair{cv::Point2d(10, 20), cv::Point2d(200, 90)},
                             std::pair{cv::Point2d(300, 10), cv::Point2d(40, 400)},
                             std::pair{cv::Point2d(50, 50), cv::Point2d(50, 300)},
                             std::pair{cv::Point2d(5, 70), cv::Point2d(400, 70)}}) {
    const ImageLine l = ImageLine::FromSegment(a, b);
    EXPECT_NEAR(l.SignedDistance(a), 0.0, 1e-9);
    EXPECT_NEAR(l.SignedDistance(b), 0.0, 1e-9);
    EXPECT_GE(l.theta_rad, 0.0);
    EXPECT_LT(l.theta_rad, 3.14159265358979323846);
    EXPECT_NEAR(l.LengthPx(), std::hypot(b.x - a.x, b.y - a.y), 1e-9);
  }
}

TEST(ImageLine, DistanceIsSignedPixels) {
  const ImageLine l = ImageLine::FromSegment({0, 100}, {500, 100});  // y = 100
  EXPECT_NEAR(std::abs(l.SignedDistance({250, 103})), 3.0, 1e-9);
  EXPECT_NEAR(l.SignedDistance({250, 103}), -l.SignedDistance({250, 97}), 1e-9);
}

TEST(ImageLine, IntersectsAtTheCommonPoint) {
  const ImageLine a = ImageLine::FromSegment({0, 0}, {100, 100});
  const ImageLine b = ImageLine::FromSegment({0, 200}, {100, 100});
  const auto p = Intersect(a, b);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, 100.0, 1e-9);
  EXPECT_NEAR(p->y, 100.0, 1e-9);
}

TEST(ImageLine, ParallelLinesDoNotIntersect) {
  const ImageLine a = ImageLine::FromSegment({0, 0}, {100, 50});
  const ImageLine b = ImageLine::FromSegment({0, 10}, {100, 60});
  EXPECT_FALSE(Intersect(a, b));
}

TEST(ImageLine, HoughLineIsClippedToTheImage) {
  // theta = 45 degrees, rho = 100 / sqrt(2): the line x + y = 100.
  const ImageLine l = ImageLine::FromHough(100.0 / std::sqrt(2.0), 3.14159265358979 / 4, 640, 480);
  EXPECT_NEAR(l.p0.x + l.p0.y, 100.0, 1e-6);
  EXPECT_NEAR(l.p1.x + l.p1.y, 100.0, 1e-6);
  EXPECT_NEAR(l.LengthPx(), 100.0 * std::sqrt(2.0), 1e-6);
}

TEST(ImageLine, AnglesFromTheAxes) {
  const ImageLine steep =
      ImageLine::FromSegment({100, 0}, {100 + std::tan(3 * M_PI / 180) * 100, 100});
  EXPECT_NEAR(AngleFromVerticalDeg(steep), 3.0, 1e-9);
  EXPECT_NEAR(AngleFromHorizontalDeg(steep), 87.0, 1e-9);
  const ImageLine flat =
      ImageLine::FromSegment({0, 100}, {100, 100 - std::tan(8 * M_PI / 180) * 100});
  EXPECT_NEAR(AngleFromHorizontalDeg(flat), 8.0, 1e-9);
}

}  // namespace
}  // namespace idog::nav
