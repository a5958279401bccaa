#include "nav_core/vision/segment_refine.hpp"

#include <numbers>
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace idog::nav {
namespace {


// A dark half-plane left of the line through `a` and `b` on a bright image, anti-aliased by
// area (4x4 supersampling), with Gaussian noise: the edge is exactly that line.
cv::Mat EdgeImage(cv::Point2d a, cv::Point2d b, double noise_sigma, unsigned seed) {
  cv::Mat img(240, 320, CV_8UC1);
  const cv::Point2d d = (b - a) / cv::norm(b - a);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_sigma);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      int dark = 0;
      for (int sy = 0; sy < 4; ++sy) {
        for (int sx = 0; sx < 4; ++sx) {
          const cv::Point2d p(x - 0.375 + 0.25 * sx, y - 0.375 + 0.25 * sy);
          const cv::Point2d w = p - a;
          dark += (d.x * w.y - d.y * w.x) < 0 ? 1 : 0;
        }
      }
      const double v = 200.0 - 140.0 * dark / 16.0 + (noise_sigma > 0 ? noise(rng) : 0.0);
      img.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(v);
    }
  }
  return img;
}

// Distance of p from the infinite line through a and b.
double Off(cv::Point2d p, cv::Point2d a, cv::Point2d b) {
  const cv::Point2d d = (b - a) / cv::norm(b - a), w = p - a;
  return std::abs(d.x * w.y - d.y * w.x);
}

TEST(RefineSegment, PutsACoarseSegmentBackOnTheEdge) {
  // Edges at several slopes, near horizontal and near vertical, each refined from a segment
  // shifted 1.2 px across it and turned by 0.7 degree (its ends 1.8 px off the edge: what a
  // segment found at 400 of 640 is off by, and more).
  for (double deg : {8.0, 27.0, 44.0, 63.0, 81.0, 118.0, 152.0}) {
    const double r = deg * std::numbers::pi / 180.0;
    const cv::Point2d c(160, 120), d(std::cos(r), std::sin(r)), n(-d.y, d.x);
    const cv::Point2d a = c - 60.0 * d, b = c + 60.0 * d;
    const cv::Mat img = EdgeImage(a, b, 3.0, static_cast<unsigned>(deg));
    const double turn = 0.7 * std::numbers::pi / 180.0;
    const cv::Point2d dt(std::cos(r + turn), std::sin(r + turn));
    ImageLine line = ImageLine::FromSegment(c + 1.2 * n - 50.0 * dt, c + 1.2 * n + 50.0 * dt);
    line.strength = 100;
    line.use = LineUse::kNearVertical;
    ASSERT_TRUE(RefineSegment(img, line, {})) << deg;
    EXPECT_LT(Off(line.p0, a, b), 0.15) << deg;
    EXPECT_LT(Off(line.p1, a, b), 0.15) << deg;
    EXPECT_NEAR(line.LengthPx(), 100.0, 1.0) << deg;
    // What it was found as stays with it.
    EXPECT_EQ(line.strength, 100);
    EXPECT_EQ(line.use, LineUse::kNearVertical);
    // rho and theta describe the refined line.
    EXPECT_NEAR(line.SignedDistance(a), 0.0, 0.15) << deg;
    EXPECT_NEAR(line.SignedDistance(b), 0.0, 0.15) << deg;
  }
}

TEST(RefineSegment, LeavesASegmentWithoutAnEdgeAsItWas) {
  const cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(128));
  const ImageLine before = ImageLine::FromSegment({40, 50}, {200, 110});
  ImageLine line = before;
  EXPECT_FALSE(RefineSegment(flat, line, {}));
  EXPECT_EQ(line.p0, before.p0);
  EXPECT_EQ(line.p1, before.p1);
  // An edge further off than the search reaches: not found, not moved.
  const cv::Mat img = EdgeImage({40, 60}, {200, 120}, 0.0, 1);
  line = before;
  EXPECT_FALSE(RefineSegment(img, line, {}));
  EXPECT_EQ(line.p0, before.p0);
  // Along only part of it (the edge ends halfway): below min_support, not refined.
  cv::Mat half = EdgeImage({40, 50}, {200, 110}, 0.0, 1);
  half.colRange(120, 320).setTo(200);
  line = before;
  EXPECT_FALSE(RefineSegment(half, line, {}));
  SegmentRefineOptions lenient;
  lenient.min_support = 0.3;
  EXPECT_TRUE(RefineSegment(half, line, lenient));
}

TEST(RefineSegment, TakesTheEdgeOfTheSegmentsPolarityBesideAnother) {
  // A dark stripe 4 px wide: two edges of opposite sign. A segment on its upper edge, found
  // 1 px off toward the stripe, stays on the upper edge.
  cv::Mat img(240, 320, CV_8UC1, cv::Scalar(200));
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const double v = 0.25 * x + 60.0;  // The upper edge; the stripe is [v, v + 4).
      if (y >= v && y < v + 4) img.at<std::uint8_t>(y, x) = 60;
    }
  }
  // Rows from v down are dark: between pixel centres the step lies at ceil(v) - 0.5, which is
  // v on average along the edge.
  const double top = 60.0;
  ImageLine line =
      ImageLine::FromSegment({40, 0.25 * 40 + top + 1.0}, {280, 0.25 * 280 + top + 1.0});
  ASSERT_TRUE(RefineSegment(img, line, {}));
  EXPECT_NEAR(line.p0.y, 0.25 * line.p0.x + top, 0.3);
  EXPECT_NEAR(line.p1.y, 0.25 * line.p1.x + top, 0.3);
}

TEST(RefineSegment, RefusesWhatItCannotRead) {
  ImageLine line = ImageLine::FromSegment({10, 10}, {100, 40});
  EXPECT_FALSE(RefineSegment(cv::Mat(), line, {}));
  EXPECT_FALSE(RefineSegment(cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(0)), line, {}));
  ImageLine tiny = ImageLine::FromSegment({10, 10}, {11, 11});
  EXPECT_FALSE(RefineSegment(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)), tiny, {}));
  // Beyond the image: sampled only where the profile fits; nothing read out of bounds.
  const cv::Mat img = EdgeImage({-100, -30}, {400, 120}, 0.0, 2);
  ImageLine out = ImageLine::FromSegment({-50, -15}, {500, 150});
  RefineSegment(img, out, {});
  SUCCEED();
}

TEST(StrongestStep, IsTheFirstLargestStepForEveryLengthBothWaysAndAtTheImagesEnd) {
  // Against the search written out: profiles of every length the refinement uses (5 to 19
  // bytes), along a row and down a column, with few grey levels so that steps tie, and along a
  // row ending at the image's last byte (where the vector's read of 16 would run past it).
  std::mt19937 rng(14);
  cv::Mat img(40, 48, CV_8UC1);
  const std::uint8_t* const end = img.ptr<std::uint8_t>(39) + img.cols;
  int ties = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const int levels = trial % 2 == 0 ? 4 : 256;
    for (int y = 0; y < img.rows; ++y) {
      for (int x = 0; x < img.cols; ++x) {
        img.at<std::uint8_t>(y, x) =
            static_cast<std::uint8_t>(rng() % levels * (255 / (levels - 1)));
      }
    }
    if (trial % 7 == 0) img.setTo(cv::Scalar(9));  // No step at all.
    const int m = 5 + trial % 15;
    const bool down = trial % 3 == 0;
    const std::ptrdiff_t stride = down ? static_cast<std::ptrdiff_t>(img.step[0]) : 1;
    const int y0 = down ? static_cast<int>(rng() % (img.rows - m + 1)) : img.rows - 1 - trial % 2;
    const int x0 =
        down ? static_cast<int>(rng() % img.cols) : img.cols - m - static_cast<int>(rng() % 4);
    const std::uint8_t* p = img.ptr<std::uint8_t>(y0) + x0;
    ProfilePeak expected{-1, 0};
    int count_best = 0;
    for (int j = 1; j < m - 1; ++j) {
      const int g = std::abs(int{p[(j + 1) * stride]} - int{p[(j - 1) * stride]});
      if (g > expected.step) {
        expected = {j, g};
        count_best = 1;
      } else if (g == expected.step && g > 0) {
        ++count_best;
      }
    }
    ties += count_best > 1;
    const ProfilePeak got = StrongestStep(p, stride, m, end);
    ASSERT_EQ(got.at, expected.at) << "trial " << trial << ", m " << m << (down ? ", down" : "");
    ASSERT_EQ(got.step, expected.step) << "trial " << trial;
  }
  EXPECT_GT(ties, 500);  // The first of equal steps was tested, not only a lone largest.
}

}  // namespace
}  // namespace idog::nav
