// Accuracy on real photographs: the York Urban images whose forward vanishing point lies in
// the frame (../shared/data/vp/york_urban, forward_in_image = 1). Error is the angle between
// K^-1 [x y 1] and the ground-truth direction; a miss counts as 90 degrees.
#include <algorithm>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "nav_core/vision/edge_segments.hpp"
#include "nav_core/vision/vanishing_point.hpp"
#include "nav_core/vision/vp_stages.hpp"
#include "tests/support/york_urban.hpp"

namespace idog::nav {
namespace {

struct Accuracy {
  int images = 0;
  double within5 = 0;  // Share within 5 degrees.
  double median_deg = 90;
};

Accuracy Measure(const VpOptions& preset) {
  std::string error;
  const auto images = idog::testing::LoadYorkUrban(IDOG_YORK_URBAN_DIR, &error);
  EXPECT_FALSE(images.empty()) << error;
  std::vector<double> errors;
  for (const auto& im : images) {
    if (!im.forward_in_image) continue;
    const cv::Mat img = cv::imread(im.path);
    EXPECT_FALSE(img.empty()) << im.path;
    VpOptions o = preset;
    o.principal_point_px = im.principal_point;
    VanishingPointEstimator est(o);
    errors.push_back(idog::testing::ForwardErrorDeg(im, est.Estimate(img).vp_least_squares));
  }
  Accuracy a;
  a.images = static_cast<int>(errors.size());
  if (errors.empty()) return a;
  a.within5 = idog::testing::PercentWithin(errors, 5.0) / 100.0;
  a.median_deg = idog::testing::Quantile(errors, 0.5);
  return a;
}

TEST(YorkUrban, TheSummariesAreTheUsualOnes) {
  using idog::testing::PercentWithin;
  using idog::testing::Quantile;
  EXPECT_DOUBLE_EQ(Quantile({3, 1, 2}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(Quantile({10, 0}, 0.9), 9.0);
  EXPECT_DOUBLE_EQ(Quantile({}, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(PercentWithin({1, 5, 6, 90}, 5.0), 50.0);
  EXPECT_DOUBLE_EQ(PercentWithin({}, 5.0), 0.0);
}

// The robust method's own Canny (issue 14) marks what OpenCV's marks on every photograph, as
// the estimator prepares it, with one detector reused from photograph to photograph.
TEST(YorkUrban, EdgeMapIsOpenCvsCannyOnEveryPhotograph) {
  std::string error;
  const auto images = idog::testing::LoadYorkUrban(IDOG_YORK_URBAN_DIR, &error);
  ASSERT_FALSE(images.empty()) << error;
  const VpOptions o;
  EdgeSegmentDetector detector;
  for (const auto& im : images) {
    const cv::Mat pre = Preprocess(ToGray8(cv::imread(im.path), nullptr), o);
    ASSERT_FALSE(pre.empty()) << im.path;
    const CannyThresholds t = AdaptiveCannyThresholds(pre, o);
    const cv::Mat& ours = detector.Edges(pre, t.low, t.high);
    cv::Mat dx, dy, theirs;
    cv::Sobel(pre, dx, CV_16S, 1, 0, 3);
    cv::Sobel(pre, dy, CV_16S, 0, 1, 3);
    cv::Canny(dx, dy, theirs, t.low, t.high, true);
    EXPECT_EQ(cv::countNonZero(ours != theirs), 0) << im.name;
    EXPECT_GT(cv::countNonZero(ours), 1000) << im.name;
  }
}

TEST(YorkUrban, RobustDefaultFindsNinetyPercentWithinFiveDegrees) {
  const Accuracy a = Measure(VpOptions::Default());
  ASSERT_GE(a.images, 20);
  EXPECT_GE(a.within5, 0.90);
  EXPECT_LE(a.median_deg, 1.0);
}

TEST(YorkUrban, SegmentsFoundAtFullWidthKeepTheAccuracy) {
  // Issue 14: the default finds its segments on the frame shrunk to 400 of 640 and measures
  // them again at full resolution (without the refinement the reduction gives 86%, 3 misses of
  // 22); a caregiver's config may set 0, finding them at full width, as before.
  VpOptions o = VpOptions::Robust();
  ASSERT_EQ(o.segment_detection_width_px, 400);
  o.segment_detection_width_px = 0;
  const Accuracy a = Measure(o);
  ASSERT_GE(a.images, 20);
  EXPECT_GE(a.within5, 0.90);
  EXPECT_LE(a.median_deg, 0.5);
}

TEST(YorkUrban, PaperPresetStaysNearItsPublishedBehaviour) {
  // The faithful pipeline finds about 60% within 5 degrees; a drop would mean a broken step.
  const Accuracy a = Measure(VpOptions::Paper());
  ASSERT_GE(a.images, 20);
  EXPECT_GE(a.within5, 0.50);
  EXPECT_LE(a.median_deg, 5.0);
}

}  // namespace
}  // namespace idog::nav
