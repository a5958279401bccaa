#include "nav_core/vision/vanishing_point.hpp"

#include <chrono>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "devices/sim/synthetic_corridor.hpp"
#include "nav_core/vision/vp_overlay.hpp"

namespace idog::nav {
namespace {

using idog::devices::sim::DrawSyntheticCorridor;
using idog::devices::sim::SyntheticCorridorOptions;

double Dist(cv::Point2d a, cv::Point2d b) { return std::hypot(a.x - b.x, a.y - b.y); }

cv::Mat Corridor(cv::Point2d vp, int clutter = 0, std::uint64_t seed = 1) {
  SyntheticCorridorOptions o;
  o.vp = vp;
  o.clutter_lines = clutter;
  o.seed = seed;
  return DrawSyntheticCorridor(o);
}

// The test corridor is one image for a seed, whatever compiler built it: its random clutter
// was drawn in an order the language leaves open, and the sanitizer build's clang drew
// another corridor than the release build's g++ (a test passed in one and failed in the other).
TEST(SyntheticCorridorImage, IsTheSameWhateverTheCompiler) {
  const cv::Mat img = Corridor({420, 260}, 8, 11);
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the pixels.
  for (int y = 0; y < img.rows; ++y) {
    const std::uint8_t* row = img.ptr<std::uint8_t>(y);
    for (std::size_t x = 0; x < img.cols * img.elemSize(); ++x) h = (h ^ row[x]) * 1099511628211ull;
  }
  EXPECT_EQ(h, 6049923930748820895ull);
}

struct Case {
  cv::Point2d vp;
  int clutter;
};

class SyntheticCorridor : public ::testing::TestWithParam<Case> {};

TEST_P(SyntheticCorridor, RobustDefaultFindsTheVanishingPointWithinTwoPixels) {
  const Case c = GetParam();
  VanishingPointEstimator est(VpOptions::Default());
  const VpReport r = est.Estimate(Corridor(c.vp, c.clutter, 11));
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_LT(Dist(*r.vp_least_squares, c.vp), 2.0);
  EXPECT_GE(r.inliers, 6);
  EXPECT_GT(r.confidence, 0.3);
}

TEST_P(SyntheticCorridor, PaperPresetFindsItWithinEightPixels) {
  const Case c = GetParam();
  VanishingPointEstimator est(VpOptions::Paper());
  const VpReport r = est.Estimate(Corridor(c.vp, c.clutter, 11));
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_LT(Dist(*r.vp_least_squares, c.vp), 8.0);
  EXPECT_LE(r.lines_detected, 30);  // Step 3: at most the 30 strongest lines.
}

INSTANTIATE_TEST_SUITE_P(Corridors, SyntheticCorridor,
                         ::testing::Values(Case{{320, 240}, 0}, Case{{250, 220}, 0},
                                           Case{{420, 260}, 4}, Case{{180, 200}, 8},
                                           Case{{500, 235}, 8}));

TEST(VanishingPoint, PaperPipelineFindsTheMeetingPointOfStepEdges) {
  // Alternating bright and dark wedges around the VP: every boundary is one edge through it
  // (thin drawn lines would give Hough two parallel edges each), plus two bright bars that
  // point elsewhere.
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(60));
  const cv::Point2d vp(300, 230);
  const double bounds[][2] = {{20, 38}, {140, 158}, {200, 215}, {322, 336}};
  for (const auto& b : bounds) {
    std::vector<cv::Point> wedge = {cv::Point(vp)};
    for (double a : {b[0], b[1]}) {
      wedge.emplace_back(cvRound(vp.x + 900 * std::cos(a * CV_PI / 180)),
                         cvRound(vp.y + 900 * std::sin(a * CV_PI / 180)));
    }
    cv::fillConvexPoly(img, wedge, 200, cv::LINE_AA);
  }
  cv::rectangle(img, cv::RotatedRect({500, 80}, {260, 30}, 25).boundingRect(), 130, cv::FILLED);
  VanishingPointEstimator est(VpOptions::Paper());
  const VpReport r = est.Estimate(img);
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_LT(Dist(*r.vp_least_squares, vp), 4.0);
  EXPECT_GE(r.inliers, 6);
}

TEST(VanishingPoint, RobustIsNotOutvotedByABundleOfParallelLines) {
  // A patch of window rows (many short parallel lines in one place, as on a facade) points at
  // every point along its direction; the corridor's lines come from all sides of the VP.
  cv::Mat img = Corridor({330, 240});
  for (int i = 0; i < 14; ++i) {
    const cv::Point a(430, 60 + 9 * i), b(600, 60 + 9 * i + 40);
    cv::line(img, a, b, cv::Scalar(20, 20, 20), 2, cv::LINE_AA);
  }
  VanishingPointEstimator est(VpOptions::Default());
  const VpReport r = est.Estimate(img);
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_LT(Dist(*r.vp_least_squares, {330, 240}), 3.0);
}

TEST(VanishingPoint, SeededRansacIsReproducible) {
  const cv::Mat img = Corridor({300, 240}, 8, 3);
  VanishingPointEstimator a(VpOptions::Paper()), b(VpOptions::Paper());
  const VpReport ra = a.Estimate(img), rb = b.Estimate(img);
  ASSERT_TRUE(ra.found && rb.found);
  EXPECT_EQ(ra.vp_least_squares->x, rb.vp_least_squares->x);
  EXPECT_EQ(ra.vp_least_squares->y, rb.vp_least_squares->y);
  EXPECT_EQ(ra.iterations, rb.iterations);
  EXPECT_EQ(ra.inliers, rb.inliers);
}

TEST(VanishingPoint, SequenceBuffersTheMedianOfTheLastFiveFrames) {
  VanishingPointEstimator est(VpOptions::Default());
  const cv::Mat good = Corridor({320, 240});
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(est.Estimate(good).found);
  // One frame whose VP is far off does not move the buffered VP.
  const VpReport odd = est.Estimate(Corridor({480, 250}));
  ASSERT_TRUE(odd.found);
  EXPECT_GT(Dist(*odd.vp_least_squares, {320, 240}), 100.0);
  EXPECT_LT(Dist(*odd.vp_buffered, {320, 240}), 3.0);
  EXPECT_NEAR(*odd.deviation, 128, 2);
  est.Reset();
  const VpReport fresh = est.Estimate(Corridor({480, 250}));
  EXPECT_LT(Dist(*fresh.vp_buffered, {480, 250}), 3.0);
}

// Temporal reuse (issue 14): a stream's search starts near the last frame's point.
VpOptions Tracking() { return VpOptions::Default(); }  // Robust(): 80 px.

VpOptions NotTracking() {
  VpOptions o = VpOptions::Default();
  o.track_radius_px = 0;
  return o;
}

TEST(VanishingPoint, TrackingFollowsADriftingPointWithTheFullSearchsAnswers) {
  VanishingPointEstimator tracking(Tracking());
  int tracked = 0, tried_tracked = 0, tried_full = 0;
  for (int k = 0; k < 20; ++k) {
    // Two pixels a frame: a robot turning at ~0.25 rad/s seen at 15 frames a second.
    const cv::Point2d vp(300.0 + 2.0 * k, 238.0 + 0.5 * k);
    const cv::Mat frame = Corridor(vp, 6, 100 + static_cast<std::uint64_t>(k));
    const VpReport t = tracking.Estimate(frame);
    VanishingPointEstimator fresh(NotTracking());
    const VpReport f = fresh.Estimate(frame);
    ASSERT_TRUE(t.found) << k << ": " << t.reason;
    ASSERT_TRUE(f.found) << k;
    EXPECT_LT(Dist(*t.vp_least_squares, vp), 2.0) << k;
    // Where the full search would answer, to a fraction of a pixel.
    EXPECT_LT(Dist(*t.vp_least_squares, *f.vp_least_squares), 0.5) << k;
    if (t.tracked) {
      ++tracked;
      tried_tracked += t.iterations;
      tried_full += f.iterations;
    }
  }
  // The first frame, and the one after ten tracked in a row, search everything: 18 of 20.
  EXPECT_EQ(tracked, 18);
  // And the tracked frames score fewer candidates (here two thirds: in a drawn corridor most
  // pairs meet near its one vanishing point).
  EXPECT_LT(tried_tracked, tried_full * 3 / 4);
}

TEST(VanishingPoint, TrackingFindsASuddenChangeInTheFrameItShows) {
  // Ten frames down one corridor, then a turn into another whose vanishing point is 160 px to
  // the right: the near search finds little there, the full search finds the new point.
  VanishingPointEstimator est(Tracking());
  const cv::Point2d before(320, 240), after(480, 230);
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(est.Estimate(Corridor(before, 6, 200 + static_cast<std::uint64_t>(k))).found);
  }
  int frames_to_frame_vp = -1, frames_to_buffered = -1;
  for (int k = 0; k < 8; ++k) {
    const VpReport r = est.Estimate(Corridor(after, 6, 300 + static_cast<std::uint64_t>(k)));
    ASSERT_TRUE(r.found) << k;
    if (frames_to_frame_vp < 0 && Dist(*r.vp_least_squares, after) < 2.0) {
      frames_to_frame_vp = k;
      EXPECT_FALSE(r.tracked) << "found by the full search";
    }
    if (frames_to_buffered < 0 && Dist(*r.vp_buffered, after) < 2.0) frames_to_buffered = k;
  }
  EXPECT_EQ(frames_to_frame_vp, 0);  // In the first frame of the new corridor.
  EXPECT_EQ(frames_to_buffered, 2);  // The median of five takes three frames to follow.
}

TEST(VanishingPoint, TrackingSearchesEverythingAgainOnSchedule) {
  VpOptions o = Tracking();
  o.track_full_every = 4;
  VanishingPointEstimator est(o);
  std::vector<bool> tracked;
  for (int k = 0; k < 12; ++k) {
    const VpReport r = est.Estimate(Corridor({320, 240}, 0, 400 + static_cast<std::uint64_t>(k)));
    ASSERT_TRUE(r.found);
    tracked.push_back(r.tracked);
  }
  const std::vector<bool> expected = {false, true, true, true, true,  false,
                                      true,  true, true, true, false, true};
  EXPECT_EQ(tracked, expected);
  // A frame without a point, and Reset(), forget where to look.
  EXPECT_FALSE(est.Estimate(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(80))).found);
  EXPECT_FALSE(est.Estimate(Corridor({320, 240})).tracked);
  EXPECT_TRUE(est.Estimate(Corridor({320, 240})).tracked);
  est.Reset();
  EXPECT_FALSE(est.Estimate(Corridor({320, 240})).tracked);
  // Off: never tracked.
  VanishingPointEstimator plain(NotTracking());
  for (int k = 0; k < 3; ++k) EXPECT_FALSE(plain.Estimate(Corridor({320, 240})).tracked);
}

TEST(VanishingPoint, DeviationFollowsTheVanishingPointAndThePrincipalPoint) {
  VanishingPointEstimator centred(VpOptions::Default());
  const VpReport left = centred.Estimate(Corridor({200, 240}));
  ASSERT_TRUE(left.found);
  EXPECT_NEAR(*left.deviation, 80, 2);  // 127.5 * 200 / 320.
  VpOptions o = VpOptions::Default();
  o.principal_point_px = cv::Point2d(200, 240);
  VanishingPointEstimator calibrated(o);
  EXPECT_NEAR(*calibrated.Estimate(Corridor({200, 240})).deviation, 128, 2);
}

TEST(VanishingPoint, SaysWhyForImagesItCannotUse) {
  VanishingPointEstimator est(VpOptions::Default());
  VpReport r = est.Estimate(cv::Mat());
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.failure, VpFailure::kEmptyImage);
  r = est.Estimate(cv::Mat(20, 20, CV_8UC3, cv::Scalar(1, 2, 3)));
  EXPECT_EQ(r.failure, VpFailure::kImageTooSmall);
  EXPECT_NE(r.reason.find("20x20"), std::string::npos);
  r = est.Estimate(cv::Mat(100, 100, CV_8UC2, cv::Scalar(1, 2)));
  EXPECT_EQ(r.failure, VpFailure::kUnsupportedImage);
  r = est.Estimate(cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)));
  EXPECT_EQ(r.failure, VpFailure::kTooFewLines);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_FALSE(r.vp_least_squares);
  EXPECT_FALSE(r.deviation);
}

TEST(VanishingPoint, ReadsGrayRgbaAndSixteenBitFrames) {
  const cv::Mat bgr = Corridor({330, 235});
  cv::Mat gray, bgra, deep;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  bgr.convertTo(deep, CV_16UC3, 257.0);
  for (const cv::Mat& img : {gray, bgra, deep}) {
    VanishingPointEstimator est(VpOptions::Default());
    const VpReport r = est.Estimate(img);
    ASSERT_TRUE(r.found) << r.reason;
    EXPECT_LT(Dist(*r.vp_least_squares, {330, 235}), 2.0);
  }
}

TEST(VanishingPoint, LargeFramesAreShrunkAndAnsweredInTheirOwnPixels) {
  SyntheticCorridorOptions o;
  o.size = {3200, 2400};
  o.vp = {1800, 1150};
  VanishingPointEstimator est(VpOptions::Default());
  const VpReport r = est.Estimate(DrawSyntheticCorridor(o));
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_LT(r.scale, 0.5);
  EXPECT_LT(Dist(*r.vp_least_squares, o.vp), 10.0);
  EXPECT_EQ(r.image_size, cv::Size(3200, 2400));
}

TEST(VanishingPoint, OutdoorSceneIgnoresTheUpperHalf) {
  // A sidewalk: converging edges in the lower half, meeting at y = 290 (the lower half's upper
  // half is rows 240-360); strong converging clutter in the sky points elsewhere.
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(90));
  const cv::Point2d vp(340, 290);
  for (double x : {-200.0, 60.0, 620.0, 900.0}) {
    cv::line(img, cv::Point(vp), cv::Point(cvRound(x), 480), 210, 3, cv::LINE_AA);
  }
  for (double x : {0.0, 200.0, 400.0, 640.0}) {
    cv::line(img, {120, 20}, cv::Point(cvRound(x), 230), 30, 3, cv::LINE_AA);
  }
  VpOptions o = VpOptions::Default();
  o.scene = VpScene::kOutdoor;
  VanishingPointEstimator est(o);
  const VpReport r = est.Estimate(img);
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_LT(Dist(*r.vp_least_squares, vp), 4.0);
  for (const ImageLine& l : r.lines) {
    EXPECT_GE(std::min(l.p0.y, l.p1.y), 239.0);
  }
  // The robust method searches from band_top down to the processed half's middle.
  EXPECT_EQ(r.candidate_region.y, 480 * o.band_top_fraction);
  EXPECT_EQ(r.candidate_region.br().y, 360.0);
}

TEST(VanishingPoint, OutdoorsARoadsPointAboveTheMiddleIsFoundFromTheLowerHalf) {
  // A camera tilted down sees the horizon above the middle row: the road's edges, all in the
  // lower half, meet at (330, 205). The paper's rule (the lower half's upper half) cannot hold
  // it; the robust method's band can.
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(90));
  const cv::Point2d vp(330, 205);
  for (double x : {-300.0, 40.0, 600.0, 950.0}) {
    const cv::Point2d bottom(x, 480);
    const cv::Point2d from = vp + (bottom - vp) * ((250.0 - vp.y) / (480.0 - vp.y));
    cv::line(img, cv::Point(from), cv::Point(bottom), 220, 3, cv::LINE_AA);
  }
  VpOptions o = VpOptions::Default();
  o.scene = VpScene::kOutdoor;
  VanishingPointEstimator est(o);
  const VpReport r = est.Estimate(img);
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_LT(Dist(*r.vp_least_squares, vp), 4.0);
  VpOptions paper = VpOptions::Paper();
  paper.scene = VpScene::kOutdoor;
  EXPECT_FALSE(CandidateRegion({640, 480}, paper).contains(vp));
}

TEST(VanishingPoint, ReportsStageTimesFromTheCallersClock) {
  auto now = std::chrono::nanoseconds{0};
  const StageClock fake = [&] {
    now += std::chrono::milliseconds(1);
    return now;
  };
  VanishingPointEstimator est(VpOptions::Default());
  const VpReport r = est.Estimate(Corridor({320, 240}), fake);
  ASSERT_TRUE(r.found);
  EXPECT_GT(r.times.total_ms, 0.0);
  EXPECT_GE(r.times.preprocess_ms, 1.0);
  EXPECT_GE(r.times.total_ms, r.times.preprocess_ms + r.times.edges_ms + r.times.lines_ms);
}

TEST(VanishingPoint, OverlayHasTheFrameAndADeviationStrip) {
  VanishingPointEstimator est(VpOptions::Default());
  const cv::Mat img = Corridor({320, 240});
  const VpReport r = est.Estimate(img, ZeroClock(), true);
  ASSERT_FALSE(r.edges.empty());
  const cv::Mat overlay = DrawVpOverlay(img, r);
  EXPECT_EQ(overlay.cols, 640);
  EXPECT_EQ(overlay.rows, 480 + 40);
  EXPECT_EQ(overlay.type(), CV_8UC3);
  // The least-squares VP is drawn as a red disc.
  int red = 0;
  for (int dy = -6; dy <= 6; ++dy) {
    for (int dx = -6; dx <= 6; ++dx) {
      const cv::Vec3b px = overlay.at<cv::Vec3b>(cvRound(r.vp_least_squares->y) + dy,
                                                 cvRound(r.vp_least_squares->x) + dx);
      red += px[2] > 200 && px[1] < 80 && px[0] < 80;
    }
  }
  EXPECT_GT(red, 10);
}

TEST(VpOptions, ValidateNamesTheFieldItRejects) {
  EXPECT_TRUE(VpOptions::Paper().Validate().ok());
  EXPECT_TRUE(VpOptions::Robust().Validate().ok());
  VpOptions o;
  o.median_kernel_px = 4;
  EXPECT_NE(o.Validate().message().find("median_kernel_px"), std::string::npos);
  o = VpOptions();
  o.consensus_fraction = 1.5;
  EXPECT_NE(o.Validate().message().find("consensus_fraction"), std::string::npos);
  o = VpOptions();
  o.band_top_fraction = 0.7;
  o.band_bottom_fraction = 0.6;
  EXPECT_NE(o.Validate().message().find("band_bottom_fraction"), std::string::npos);
}

TEST(VpOptions, PaperPresetHoldsThePapersNumbers) {
  const VpOptions p = VpOptions::Paper();
  EXPECT_EQ(p.method, VpMethod::kPaper);
  EXPECT_TRUE(p.equalize_histogram);
  EXPECT_EQ(p.median_kernel_px, 5);
  EXPECT_DOUBLE_EQ(p.canny_high_per_mean, 1.66);
  EXPECT_DOUBLE_EQ(p.canny_low_per_high, 0.4);
  EXPECT_EQ(p.max_lines, 30);
  EXPECT_DOUBLE_EQ(p.reject_vertical_deg, 5.0);
  EXPECT_DOUBLE_EQ(p.reject_horizontal_deg, 10.0);
  EXPECT_DOUBLE_EQ(p.success_probability, 0.99);
  EXPECT_GE(p.consensus_fraction, 0.5);
  EXPECT_LE(p.consensus_fraction, 0.8);
  EXPECT_DOUBLE_EQ(p.band_top_fraction, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.band_bottom_fraction, 2.0 / 3.0);
  EXPECT_EQ(p.temporal_window, 5);
  EXPECT_FALSE(p.principal_point_px);
  EXPECT_EQ(VpOptions::Default().method, VpMethod::kRobust);
}

}  // namespace
}  // namespace idog::nav
