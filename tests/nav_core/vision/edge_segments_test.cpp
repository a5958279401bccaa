#include "nav_core/vision/edge_segments.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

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

// The edge map is Canny's, pixel for pixel: OpenCV's cv::Canny on the same derivatives with
// the L2 magnitude is the reference (issue 14 replaced its hysteresis, not its answer).
int CannyMismatches(const cv::Mat& gray, double low, double high) {
  cv::Mat dx, dy, ours, theirs;
  cv::Sobel(gray, dx, CV_16S, 1, 0, 3);
  cv::Sobel(gray, dy, CV_16S, 0, 1, 3);
  CannyFromDerivatives(dx, dy, low, high, ours);
  cv::Canny(dx, dy, theirs, low, high, true);
  EXPECT_EQ(ours.size(), theirs.size());
  EXPECT_EQ(ours.type(), theirs.type());
  if (ours.size() != theirs.size() || ours.type() != theirs.type()) return -1;
  return cv::countNonZero(ours != theirs);
}

TEST(EdgeSegments, CannyIsOpenCvsPixelForPixel) {
  cv::RNG rng(14);
  // Shapes at every angle (ties between neighbours in every sector), noise, and sizes that
  // do not fill a vector register; thresholds ordinary, swapped, zero and beyond 32767.
  for (int trial = 0; trial < 24; ++trial) {
    const int rows = 3 + rng.uniform(0, 200), cols = 3 + rng.uniform(0, 300);
    cv::Mat img(rows, cols, CV_8UC1, cv::Scalar(rng.uniform(0, 256)));
    for (int k = 0; k < 6; ++k) {
      const cv::Point c(rng.uniform(0, cols), rng.uniform(0, rows));
      cv::ellipse(img, c, cv::Size(rng.uniform(1, 80), rng.uniform(1, 80)), rng.uniform(0, 180), 0,
                  360, cv::Scalar(rng.uniform(0, 256)), -1, k % 2 ? cv::LINE_AA : cv::LINE_8);
    }
    cv::Mat noise(rows, cols, CV_8UC1);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 1 + trial * 4);
    img += noise;
    if (trial % 3 == 0) cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
    const double thresholds[][2] = {{40, 100}, {100, 40}, {0, 0}, {5, 9}, {300, 900}, {1e5, 2e5}};
    for (const auto& t : thresholds) {
      EXPECT_EQ(CannyMismatches(img, t[0], t[1]), 0)
          << "trial " << trial << ", " << rows << "x" << cols << ", thresholds " << t[0] << " "
          << t[1];
    }
  }
}

TEST(EdgeSegments, DerivativesOutOfRangeAreRefusedNotOverflowed) {
  cv::Mat dx(8, 8, CV_16SC1, cv::Scalar(0)), dy = dx.clone(), edges;
  dx.at<std::int16_t>(3, 3) = -32768;
  EXPECT_THROW(CannyFromDerivatives(dx, dy, 10, 20, edges), cv::Exception);
  dx.at<std::int16_t>(3, 3) = 23170;
  EXPECT_NO_THROW(CannyFromDerivatives(dx, dy, 10, 20, edges));
  EXPECT_EQ(edges.size(), dx.size());
}

TEST(EdgeSegments, ADetectorReusedAcrossSizesAnswersAsAFreshOne) {
  cv::Mat big(300, 400, CV_8UC1, cv::Scalar(50)), small(120, 90, CV_8UC1, cv::Scalar(50));
  cv::fillConvexPoly(big, std::vector<cv::Point>{{40, 40}, {360, 260}, {380, 30}}, 200,
                     cv::LINE_AA);
  cv::fillConvexPoly(small, std::vector<cv::Point>{{10, 10}, {80, 100}, {85, 5}}, 220, cv::LINE_AA);
  const EdgeSegmentOptions o;
  EdgeSegmentDetector reused;
  for (const cv::Mat* img : {&big, &small, &big}) {
    const cv::Mat edges = reused.Edges(*img, o.canny_low, o.canny_high).clone();
    const std::vector<ImageLine> segments = reused.Segments(o);
    const EdgeSegmentResult fresh = DetectEdgeSegments(*img, o);
    EXPECT_EQ(cv::countNonZero(edges != fresh.edges), 0);
    ASSERT_EQ(segments.size(), fresh.segments.size());
    ASSERT_FALSE(segments.empty());
    for (std::size_t i = 0; i < segments.size(); ++i) {
      EXPECT_EQ(segments[i].p0, fresh.segments[i].p0);
      EXPECT_EQ(segments[i].p1, fresh.segments[i].p1);
    }
  }
}

TEST(EdgeSegments, JoinsAtTheLimitsOfGapAndOffsetAtAnAngle) {
  // The bounding-box test that skips far pieces must not skip these: a diagonal edge, the
  // second piece just inside the gap and offset limits.
  EdgeSegmentOptions o;
  const cv::Point2d u(std::cos(0.6), std::sin(0.6)), n(-u.y, u.x);
  const cv::Point2d a0(20, 20), a1 = a0 + 100 * u;
  const cv::Point2d b0 = a1 + (o.merge_gap_px - 0.05) * u + 1.4 * n, b1 = b0 + 80 * u;
  const auto merged =
      MergeCollinear({ImageLine::FromSegment(a0, a1), ImageLine::FromSegment(b0, b1)}, o);
  EXPECT_EQ(merged.size(), 1u);
  const cv::Point2d c0 = a1 + (o.merge_gap_px + 0.05) * u, c1 = c0 + 80 * u;
  EXPECT_EQ(
      MergeCollinear({ImageLine::FromSegment(a0, a1), ImageLine::FromSegment(c0, c1)}, o).size(),
      2u);
}

TEST(EdgeSegments, LaterMergingPassesMakeTheJoinsOfPassesOverEveryPair) {
  // From the second pass on, a piece that did not change looks only at those that did (issue
  // 14): the same joins in the same order as passes over every pair, to the bit, and nothing
  // left to join. Random pieces: near-parallel crowds, chains broken by small gaps.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> at(0, 300), angle(0, 3.14159), length(4, 40),
      jitter(-1, 1), gap(1, 11);
  EdgeSegmentOptions every;
  every.merge_every_pair_each_pass = true;
  int joined_sets = 0;
  for (int t = 0; t < 60; ++t) {
    std::vector<ImageLine> pieces;
    for (int c = 0; c < 20 + t; ++c) {
      // A chain of pieces along one line, each a little askew and aside (within what joins
      // allow), some crowded with parallel neighbours: joins in one pass turn the pieces so
      // that more join in the next.
      const double a = c % 2 == 0 ? angle(rng) : 0.002 * (c % 9);
      cv::Point2d p(at(rng), at(rng));
      for (int k = 0; k < 6; ++k) {
        const double ak = a + jitter(rng) * 1.8 * 3.14159 / 180;
        const cv::Point2d u(std::cos(ak), std::sin(ak)), n(-u.y, u.x);
        const double l = length(rng);
        const cv::Point2d q = p + n * (0.8 * jitter(rng));
        pieces.push_back(ImageLine::FromSegment(q, q + u * l));
        p = q + u * (l + gap(rng));
      }
    }
    const std::vector<ImageLine> merged = MergeCollinear(pieces, EdgeSegmentOptions{});
    const std::vector<ImageLine> reference = MergeCollinear(pieces, every);
    ASSERT_EQ(merged.size(), reference.size()) << t;
    for (std::size_t i = 0; i < merged.size(); ++i) {
      ASSERT_EQ(merged[i].p0, reference[i].p0) << t << " " << i;
      ASSERT_EQ(merged[i].p1, reference[i].p1) << t << " " << i;
    }
    EXPECT_EQ(MergeCollinear(merged, EdgeSegmentOptions{}).size(), merged.size()) << t;
    joined_sets += merged.size() < pieces.size() ? 1 : 0;
  }
  EXPECT_EQ(joined_sets, 60) << "some sets had nothing to join: the test tests less";
}

TEST(EdgeSegments, StableSortByLengthIsStableSortsOrder) {
  // Against std::stable_sort, with lengths drawn from few values so that most tie, for every
  // size from 0 to 300 (runs of 8 and their merges), one buffer kept throughout.
  std::mt19937 rng(14);
  std::vector<std::size_t> buffer;
  for (std::size_t n = 0; n <= 300; ++n) {
    std::vector<double> len(n);
    for (double& l : len) l = static_cast<double>(rng() % (n % 3 == 0 ? 4 : 1000));
    std::vector<std::size_t> order(n), expected(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = expected[i] = (i * 7919) % n;  // Not sorted.
    std::stable_sort(expected.begin(), expected.end(),
                     [&](std::size_t a, std::size_t b) { return len[a] > len[b]; });
    StableSortByLength(order, len, buffer);
    ASSERT_EQ(order, expected) << n;
  }
}

TEST(EdgeSegments, AMergeWithItsColumnsKeptIsAFreshMergeCallAfterCall) {
  // The detector keeps the merge's columns from frame to frame: large sets, small ones and
  // none in turn through one scratch give what a merge of its own gives each.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> at(0, 300), angle(0, 3.14159), length(4, 40),
      jitter(-1, 1);
  MergeScratch scratch;
  for (int t = 0; t < 40; ++t) {
    std::vector<ImageLine> pieces;
    const int chains = t % 4 == 3 ? 0 : (t % 2 == 0 ? 60 : 5);
    for (int c = 0; c < chains; ++c) {
      const double a = angle(rng);
      cv::Point2d p(at(rng), at(rng));
      for (int k = 0; k < 5; ++k) {
        const double ak = a + jitter(rng) * 1.5 * 3.14159 / 180;
        const cv::Point2d u(std::cos(ak), std::sin(ak));
        const double l = length(rng);
        pieces.push_back(ImageLine::FromSegment(p, p + u * l));
        p = p + u * (l + 3.0);
      }
    }
    const std::vector<ImageLine> fresh = MergeCollinear(pieces, EdgeSegmentOptions{});
    MergeCollinear(pieces, EdgeSegmentOptions{}, scratch);
    ASSERT_EQ(pieces.size(), fresh.size()) << t;
    for (std::size_t i = 0; i < fresh.size(); ++i) {
      ASSERT_EQ(pieces[i].p0, fresh[i].p0) << t << " " << i;
      ASSERT_EQ(pieces[i].p1, fresh[i].p1) << t << " " << i;
    }
  }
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
