#include "nav_core/vision/vp_stages.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace idog::nav {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

ImageLine LineThrough(cv::Point2d p, double direction_deg, double length = 200) {
  const cv::Point2d d(std::cos(direction_deg * kDeg), std::sin(direction_deg * kDeg));
  return ImageLine::FromSegment(p - d * length, p - d * (length * 0.2));
}

TEST(ToGray8, ReadsEveryCommonPixelFormat) {
  std::string error;
  const cv::Mat bgr(10, 10, CV_8UC3, cv::Scalar(10, 20, 30));
  EXPECT_EQ(ToGray8(bgr, &error).type(), CV_8UC1);
  const cv::Mat bgra(10, 10, CV_8UC4, cv::Scalar(10, 20, 30, 255));
  EXPECT_EQ(ToGray8(bgra, &error).type(), CV_8UC1);
  const cv::Mat deep(10, 10, CV_16UC1, cv::Scalar(257 * 200));
  const cv::Mat g16 = ToGray8(deep, &error);
  ASSERT_EQ(g16.type(), CV_8UC1);
  EXPECT_EQ(g16.at<std::uint8_t>(3, 3), 200);
  const cv::Mat flt(10, 10, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5));
  EXPECT_NEAR(ToGray8(flt, &error).at<std::uint8_t>(0, 0), 128, 1);
}

TEST(ToGray8, RefusesTwoChannelImagesWithAReason) {
  std::string error;
  EXPECT_TRUE(ToGray8(cv::Mat(10, 10, CV_8UC2), &error).empty());
  EXPECT_NE(error.find("channel"), std::string::npos);
  EXPECT_TRUE(ToGray8(cv::Mat(), &error).empty());
  EXPECT_NE(error.find("empty"), std::string::npos);
}

TEST(Preprocess, MedianFilterRemovesSaltNoise) {
  cv::Mat img(50, 50, CV_8UC1, cv::Scalar(100));
  img.at<std::uint8_t>(20, 20) = 255;
  VpOptions o = VpOptions::Paper();
  o.equalize_histogram = false;
  EXPECT_EQ(Preprocess(img, o).at<std::uint8_t>(20, 20), 100);
  o.median_kernel_px = 0;
  EXPECT_EQ(Preprocess(img, o).at<std::uint8_t>(20, 20), 255);
}

TEST(Preprocess, EqualisationSpreadsTheHistogram) {
  cv::Mat img(40, 40, CV_8UC1);
  for (int y = 0; y < 40; ++y) img.row(y).setTo(100 + y / 4);  // Values 100..109.
  VpOptions o = VpOptions::Paper();
  o.median_kernel_px = 0;
  double lo, hi;
  cv::minMaxLoc(Preprocess(img, o), &lo, &hi);
  EXPECT_GT(hi - lo, 200);
}

TEST(ToGray8, ConvertsIntoTheCallersBufferFrameAfterFrame) {
  std::string error;
  cv::Mat buffer;
  const cv::Mat bgr(30, 40, CV_8UC3, cv::Scalar(10, 20, 30));
  const cv::Mat first = ToGray8(bgr, buffer, &error);
  ASSERT_EQ(first.type(), CV_8UC1);
  EXPECT_EQ(first.data, buffer.data);
  EXPECT_EQ(cv::norm(first, ToGray8(bgr, &error), cv::NORM_INF), 0.0);
  const std::uint8_t* const pixels = buffer.data;
  ToGray8(cv::Mat(30, 40, CV_8UC3, cv::Scalar(90, 20, 30)), buffer, &error);
  EXPECT_EQ(buffer.data, pixels);  // The same frame size: no new allocation.
  // Gray comes back as itself, untouched and uncopied.
  const cv::Mat gray(30, 40, CV_8UC1, cv::Scalar(7));
  EXPECT_EQ(ToGray8(gray, buffer, &error).data, gray.data);
}

TEST(Preprocess, WithBuffersGivesWhatTheAllocatingFormGives) {
  cv::Mat img(60, 80, CV_8UC1);
  cv::randu(img, 0, 255);
  cv::Mat a, b;
  for (VpOptions o : {VpOptions::Paper(), VpOptions::Robust()}) {
    const cv::Mat expected = Preprocess(img, o);
    const cv::Mat& got = Preprocess(img, o, a, b);
    EXPECT_TRUE(&got == &a || &got == &b);
    EXPECT_EQ(cv::norm(got, expected, cv::NORM_INF), 0.0);
    EXPECT_NE(got.data, img.data);
    const std::uint8_t* const pixels = got.data;
    EXPECT_EQ(Preprocess(img, o, a, b).data, pixels);  // The second frame reuses the buffer.
  }
  VpOptions none = VpOptions::Paper();
  none.equalize_histogram = false;
  none.median_kernel_px = 0;
  EXPECT_EQ(&Preprocess(img, none, a, b), &img);
}

TEST(Preprocess, TheGaussianSpansTwoSigmaEachSide) {
  // A bright column spreads over 5 columns at sigma 1 (OpenCV's own kernel, +-3 sigma, puts
  // 1 in the columns 3 away), its sum kept.
  cv::Mat img(21, 21, CV_8UC1, cv::Scalar(0));
  img.col(10).setTo(255);
  VpOptions o = VpOptions::Robust();
  o.gaussian_sigma_px = 1.0;
  const cv::Mat out = Preprocess(img, o);
  EXPECT_GT(out.at<std::uint8_t>(10, 12), 0);
  EXPECT_EQ(out.at<std::uint8_t>(10, 13), 0);
  EXPECT_EQ(out.at<std::uint8_t>(10, 7), 0);
  EXPECT_NEAR(cv::sum(out.row(10))[0], 255.0, 3.0);
  cv::Mat wide;
  cv::GaussianBlur(img, wide, cv::Size(0, 0), 1.0);
  EXPECT_GT(wide.at<std::uint8_t>(10, 13), 0);  // What the test tells apart.
}

TEST(AdaptiveCannyThresholds, FollowThePaperRatios) {
  const cv::Mat img(20, 20, CV_8UC1, cv::Scalar(100));
  const CannyThresholds t = AdaptiveCannyThresholds(img, VpOptions::Paper());
  EXPECT_NEAR(t.high, 166.0, 1e-9);
  EXPECT_NEAR(t.low, 66.4, 1e-9);
}

TEST(HoughLinesStrongestFirst, ReturnsTheLongestLineFirstAndHonoursTheLimit) {
  cv::Mat edges(300, 300, CV_8UC1, cv::Scalar(0));
  cv::line(edges, {10, 10}, {290, 250}, 255, 1);   // Long.
  cv::line(edges, {20, 280}, {120, 200}, 255, 1);  // Short.
  VpOptions o = VpOptions::Paper();
  o.hough_min_votes = 30;
  const auto all = HoughLinesStrongestFirst(edges, o, 0);
  ASSERT_GE(all.size(), 2u);
  for (std::size_t i = 1; i < all.size(); ++i) EXPECT_GE(all[i - 1].strength, all[i].strength);
  // The strongest is the long line: both its ends are within a pixel or two of it.
  EXPECT_LT(std::abs(all[0].SignedDistance({10, 10})), 2.0);
  EXPECT_LT(std::abs(all[0].SignedDistance({290, 250})), 2.0);
  EXPECT_EQ(HoughLinesStrongestFirst(edges, o, 1).size(), 1u);
}

TEST(RejectByAngle, DropsNearVerticalAndNearHorizontalLines) {
  const VpOptions o = VpOptions::Paper();  // 5 and 10 degrees.
  std::vector<ImageLine> lines = {LineThrough({0, 0}, 90 + 3),  LineThrough({0, 0}, 90 + 6),
                                  LineThrough({0, 0}, 8),       LineThrough({0, 0}, 12),
                                  LineThrough({0, 0}, 180 - 9), LineThrough({0, 0}, 45)};
  EXPECT_EQ(RejectByAngle(lines, o), 3);
  EXPECT_EQ(lines[0].use, LineUse::kNearVertical);
  EXPECT_EQ(lines[1].use, LineUse::kKept);
  EXPECT_EQ(lines[2].use, LineUse::kNearHorizontal);
  EXPECT_EQ(lines[3].use, LineUse::kKept);
  EXPECT_EQ(lines[4].use, LineUse::kNearHorizontal);
  EXPECT_EQ(lines[5].use, LineUse::kKept);
}

TEST(RansacIterations, FollowsTheFormula) {
  // log(0.01) / log(1 - 0.5^2) = 16.008..., rounded up.
  EXPECT_EQ(RansacIterations(0.99, 0.5, 1000), 17);
  // eps = 0.2: log(0.01) / log(1 - 0.64) = 4.508...
  EXPECT_EQ(RansacIterations(0.99, 0.2, 1000), 5);
  EXPECT_EQ(RansacIterations(0.99, 0.0, 1000), 1);
  EXPECT_EQ(RansacIterations(0.99, 0.99, 1000), 1000);
  EXPECT_EQ(RansacIterations(0.99, 0.9, 50), 50);
}

TEST(IsInlier, UsesChiSquareThresholdOf3Point84SigmaSquared) {
  const ImageLine l = ImageLine::FromSegment({0, 100}, {500, 100});
  const double t = std::sqrt(3.84) * 2.0;  // sigma = 2 px: t = 3.919 px.
  EXPECT_TRUE(IsInlier(l, {200, 100 + t - 0.01}, 2.0));
  EXPECT_FALSE(IsInlier(l, {200, 100 + t + 0.01}, 2.0));
}

// Lines through `vp` with a little position noise, and lines that miss it by far.
std::vector<ImageLine> InliersAndOutliers(cv::Point2d vp, int inliers, int outliers,
                                          std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, 360.0), off(40.0, 200.0);
  std::normal_distribution<double> jitter(0.0, 0.7);
  std::vector<ImageLine> lines;
  for (int i = 0; i < inliers; ++i) {
    const double a = angle(rng) * kDeg;
    const cv::Point2d d(std::cos(a), std::sin(a));
    lines.push_back(ImageLine::FromSegment(vp + d * 30 + cv::Point2d(jitter(rng), jitter(rng)),
                                           vp + d * 300 + cv::Point2d(jitter(rng), jitter(rng))));
  }
  for (int i = 0; i < outliers; ++i) {
    // Passing 40 to 200 px from the VP.
    const double a = angle(rng) * kDeg;
    const cv::Point2d n(std::cos(a), std::sin(a)), d(-n.y, n.x);
    const cv::Point2d foot = vp + n * off(rng);
    lines.push_back(ImageLine::FromSegment(foot - d * 150, foot + d * 150));
  }
  return lines;
}

TEST(PairRansac, FindsTheVanishingPointAmongFortyPercentOutliers) {
  const cv::Point2d vp(320, 240);
  VpOptions o = VpOptions::Paper();
  const cv::Rect2d region(0, 0, 640, 480);
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    const std::vector<ImageLine> lines = InliersAndOutliers(vp, 12, 8, seed);
    std::vector<int> all(lines.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    o.seed = seed;
    const PairRansacResult r = PairRansac(lines, all, region, o);
    ASSERT_TRUE(r.vp) << "seed " << seed;
    EXPECT_LT(std::hypot(r.vp->x - vp.x, r.vp->y - vp.y), 4.0) << "seed " << seed;
    EXPECT_GE(r.inliers, 11) << "seed " << seed;
    // Outliers pass 40+ px from the VP: none may be counted.
    EXPECT_LE(r.inliers, 12) << "seed " << seed;
    EXPECT_LE(r.iterations, r.needed);
  }
}

TEST(PairRansac, StopsEarlyOnceTheConsensusFractionAgrees) {
  const std::vector<ImageLine> lines = InliersAndOutliers({320, 240}, 20, 0, 4);
  std::vector<int> all(lines.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const PairRansacResult r = PairRansac(lines, all, {0, 0, 640, 480}, VpOptions::Paper());
  EXPECT_EQ(r.iterations, 1);  // The first pair already agrees with all 20 lines.
  EXPECT_EQ(r.inliers, 20);
}

TEST(PairRansac, IgnoresPairsMeetingOutsideTheRegion) {
  const std::vector<ImageLine> lines = InliersAndOutliers({320, 40}, 10, 0, 5);
  std::vector<int> all(lines.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const PairRansacResult r = PairRansac(lines, all, {0, 160, 640, 160}, VpOptions::Paper());
  EXPECT_FALSE(r.vp);
  EXPECT_FALSE(r.any_candidate);
}

TEST(PairRansac, SameSeedSameAnswer) {
  const std::vector<ImageLine> lines = InliersAndOutliers({300, 250}, 10, 10, 6);
  std::vector<int> all(lines.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const PairRansacResult a = PairRansac(lines, all, {0, 0, 640, 480}, VpOptions::Paper());
  const PairRansacResult b = PairRansac(lines, all, {0, 0, 640, 480}, VpOptions::Paper());
  ASSERT_TRUE(a.vp && b.vp);
  EXPECT_EQ(a.vp->x, b.vp->x);
  EXPECT_EQ(a.iterations, b.iterations);
}

TEST(CandidateRegion, IsTheMiddleThirdIndoorsAndTheLowerHalfsUpperHalfOutdoors) {
  VpOptions o = VpOptions::Paper();
  const cv::Rect2d in = CandidateRegion({640, 480}, o);
  EXPECT_DOUBLE_EQ(in.y, 160.0);
  EXPECT_DOUBLE_EQ(in.height, 160.0);
  EXPECT_DOUBLE_EQ(in.width, 640.0);
  o.scene = VpScene::kOutdoor;
  const cv::Rect2d out = CandidateRegion({640, 480}, o);
  EXPECT_DOUBLE_EQ(out.y, 240.0);
  EXPECT_DOUBLE_EQ(out.height, 120.0);
  // The robust method: from band_top to the same lower bound (a camera tilted down).
  VpOptions r = VpOptions::Robust();
  r.scene = VpScene::kOutdoor;
  const cv::Rect2d robust = CandidateRegion({640, 480}, r);
  EXPECT_DOUBLE_EQ(robust.y, 480 * r.band_top_fraction);
  EXPECT_DOUBLE_EQ(robust.br().y, 360.0);
}

TEST(LeastSquaresVp, RecoversThePointFromNoisyLines) {
  const cv::Point2d vp(333.0, 222.0);
  std::mt19937 rng(3);
  std::normal_distribution<double> jitter(0.0, 0.5);
  std::vector<ImageLine> lines;
  for (double a : {20.0, 35.0, 150.0, 160.0, 200.0, 215.0, 330.0, 340.0}) {
    const cv::Point2d d(std::cos(a * kDeg), std::sin(a * kDeg));
    lines.push_back(ImageLine::FromSegment(vp + d * 50 + cv::Point2d(jitter(rng), jitter(rng)),
                                           vp + d * 250 + cv::Point2d(jitter(rng), jitter(rng))));
  }
  const auto p = LeastSquaresVp(lines);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, vp.x, 1.5);
  EXPECT_NEAR(p->y, vp.y, 1.5);
}

TEST(LeastSquaresVp, WeightsPullTowardsTheHeavierLines) {
  // Three lines that do not meet in one point; weighting two of them pulls the answer to
  // their intersection.
  const ImageLine a = ImageLine::FromSegment({0, 0}, {100, 100});
  const ImageLine b = ImageLine::FromSegment({0, 200}, {100, 100});
  const ImageLine c = ImageLine::FromSegment({0, 120}, {200, 120});
  const auto heavy = LeastSquaresVp({a, b, c}, {1000, 1000, 1});
  ASSERT_TRUE(heavy);
  EXPECT_NEAR(heavy->x, 100, 0.5);
  EXPECT_NEAR(heavy->y, 100, 0.5);
  const auto even = LeastSquaresVp({a, b, c});
  ASSERT_TRUE(even);
  EXPECT_GT(std::abs(even->y - 100), 2.0);
}

TEST(LeastSquaresVp, ParallelOrTooFewLinesGiveNothing) {
  EXPECT_FALSE(LeastSquaresVp({ImageLine::FromSegment({0, 0}, {10, 10})}));
  EXPECT_FALSE(LeastSquaresVp({ImageLine::FromSegment({0, 0}, {100, 50}),
                               ImageLine::FromSegment({0, 10}, {100, 60}),
                               ImageLine::FromSegment({0, 30}, {100, 80})}));
}

TEST(TemporalMedian, RejectsAOneFrameOutlier) {
  TemporalMedian m(5);
  m.Add(cv::Point2d(320, 240));
  m.Add(cv::Point2d(322, 241));
  m.Add(cv::Point2d(600, 20));  // A bad frame.
  m.Add(cv::Point2d(318, 239));
  const auto p = m.Add(cv::Point2d(321, 240));
  ASSERT_TRUE(p);
  EXPECT_DOUBLE_EQ(p->x, 321);
  EXPECT_DOUBLE_EQ(p->y, 240);
}

TEST(TemporalMedian, WindowForgetsOldFramesAndFailuresAgeItOut) {
  TemporalMedian m(5);
  m.Add(cv::Point2d(100, 100));
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(m.Add(std::nullopt));
  EXPECT_EQ(m.points(), 1);
  const auto last = m.Add(std::nullopt);  // Fifth frame: the point is still inside.
  ASSERT_TRUE(last);
  EXPECT_FALSE(m.Add(std::nullopt));  // Sixth: it has left the window.
  EXPECT_EQ(m.points(), 0);
}

TEST(Deviation, MapsLeftCentreRightTo0To255) {
  EXPECT_EQ(Deviation(0, 320, 640), 0);
  EXPECT_EQ(Deviation(320, 320, 640), 128);
  EXPECT_EQ(Deviation(640, 320, 640), 255);
  EXPECT_EQ(Deviation(-500, 320, 640), 0);
  EXPECT_EQ(Deviation(5000, 320, 640), 255);
  EXPECT_EQ(Deviation(160, 320, 640), 64);
}

TEST(Deviation, PrincipalPointOffCentreIsStillTheMiddle) {
  EXPECT_EQ(Deviation(400, 400, 640), 128);
  EXPECT_EQ(Deviation(200, 400, 640), 64);
  EXPECT_EQ(Deviation(520, 400, 640), 191);
}

TEST(VpStages, TheDirectionsSectorIsTheArcTangentsWithoutIt) {
  // The consensus's score gathers support by sector (issue 14): the same sector as the score's
  // arc tangent gave, min(11, floor((atan2(0 - y, 0 - x) + pi) / 30 deg)), for every direction
  // but those within rounding of an edge (either side's then), and on the axes.
  const double pi = 3.14159265358979323846;
  auto by_atan2 = [&](double x, double y) {
    const double a = std::atan2(0.0 - y, 0.0 - x) + pi;
    return std::min(11, static_cast<int>(a / (2.0 * pi) * 12));
  };
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-500, 500);
  for (int i = 0; i < 200000; ++i) {
    const double x = u(rng), y = u(rng);
    ASSERT_EQ(DirectionSector12(x, y), by_atan2(x, y)) << x << " " << y;
  }
  for (int k = 0; k < 12; ++k) {
    for (const double off : {-1e-6, 0.0, 1e-6}) {
      const double a = (30.0 * k + off) * pi / 180;
      for (const double r : {0.5, 7.0, 300.0}) {
        const double x = r * std::cos(a), y = r * std::sin(a);
        const int s = DirectionSector12(x, y), t = by_atan2(x, y);
        if (off == 0.0) {  // On the edge: this sector or the one before it.
          EXPECT_TRUE(s == k || s == (k + 11) % 12) << k << " " << r << " " << s;
          EXPECT_TRUE(t == k || t == (k + 11) % 12) << k << " " << r << " " << t;
        } else {
          EXPECT_EQ(s, t) << k << " " << off << " " << r;
        }
      }
    }
  }
  for (const auto& [x, y] :
       std::vector<std::pair<double, double>>{{1, 0}, {0, 1}, {-1, 0}, {0, -1}}) {
    EXPECT_EQ(DirectionSector12(x, y), by_atan2(x, y)) << x << " " << y;
  }
}

}  // namespace
}  // namespace idog::nav
