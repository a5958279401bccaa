#include "nav_core/edge_segments.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace idog::nav {
namespace {

// Distance from p to the nearer end of the segment.
double EndError(const ImageLine& s, cv::Point2d p) {
  return std::min(std::hypot(s.p0.x - p.x, s.p0.y - p.y), std::hypot(s.p1.x - p.x, s.p1.y - p.y));
}

TEST(EdgeSegments, FindsAStraightEdgeWithItsEnds) {
  // A bright quadrilateral whose lower-left edge runs from (100, 100) to (400, 300).
  cv::Mat img(400, 500, CV_8UC1, cv::Scalar(60));
  std::vector<cv::Point> poly = {{100, 100}, {400, 300}, {450, 50}, {120, 20}};
  cv::fillConvexPoly(img, poly, 200, cv::LINE_AA);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  const EdgeSegmentResult r = DetectEdgeSegments(img, EdgeSegmentOptions{});
  const ImageLine* best = nullptr;
  for (const ImageLine& s : r.segments) {
    if (!best || s.LengthPx() > best->LengthPx()) best = &s;
  }
  ASSERT_NE(best, nullptr);
  EXPECT_NEAR(best->LengthPx(), std::hypot(300.0, 200.0), 12.0);
  EXPECT_LT(EndError(*best, {100, 100}), 6.0);
  EXPECT_LT(EndError(*best, {400, 300}), 6.0);
  EXPECT_LT(std::abs(best->SignedDistance({250, 200})), 1.5);
}

TEST(EdgeSegments, JoinsCollinearPiecesAcrossASmallGap) {
  EdgeSegmentOptions o;
  std::vector<ImageLine> pieces = {ImageLine::FromSegment({10, 10}, {110, 60}),
                                   ImageLine::FromSegment({118, 64}, {210, 110})};
  const auto merged = MergeCollinear(pieces, o);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_NEAR(merged[0].LengthPx(), std::hypot(200.0, 100.0), 1.0);
}

TEST(EdgeSegments, KeepsParallelNeighboursApart) {
  EdgeSegmentOptions o;
  // Two parallel edges 5 px apart (the two sides of a door frame), and a collinear piece too far
  // along to be the same edge.
  std::vector<ImageLine> pieces = {ImageLine::FromSegment({10, 10}, {210, 10}),
                                   ImageLine::FromSegment({10, 15}, {210, 15}),
                                   ImageLine::FromSegment({260, 10}, {360, 10})};
  EXPECT_EQ(MergeCollinear(pieces, o).size(), 3u);
}

TEST(EdgeSegments, NoiseGivesAlmostNothing) {
  cv::Mat img(240, 320, CV_8UC1);
  cv::RNG rng(5);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  EdgeSegmentOptions o;
  o.canny_low = 20;
  o.canny_high = 50;
  const EdgeSegmentResult r = DetectEdgeSegments(img, o);
  double total = 0;
  for (const ImageLine& s : r.segments) total += s.LengthPx();
  EXPECT_LT(r.segments.size(), 15u);
  EXPECT_LT(total, 400.0);
}

}  // namespace
}  // namespace idog::nav
