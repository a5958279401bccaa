#include "nav_core/vision/kernels/gaussian_blur.hpp"

#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "tests/support/image_compare.hpp"

namespace idog::nav {
namespace {

using idog::test::DifferingPixels;

TEST(GaussianKernelFixed8, IsOpenCvsKernelInEightFractionalBits) {
  // Sigma 1 over +-2 sigma, the shipped kernel: 256 x (0.0545, 0.2442, 0.4026) with the
  // first weight's rounding error carried into the second.
  EXPECT_EQ(GaussianKernelFixed8(5, 1.0), (std::vector<std::uint16_t>{14, 62, 104, 62, 14}));
  for (const int taps : {1, 3, 7, 9, 13}) {
    int sum = 0;
    for (const std::uint16_t w : GaussianKernelFixed8(taps, 1.7)) sum += w;
    EXPECT_EQ(sum, 256) << taps << " taps";
  }
}

TEST(GaussianBlur8, GivesOpenCvsPixelsToTheBit) {
  std::mt19937 rng(14);
  std::vector<std::uint16_t> rows;
  for (int trial = 0; trial < 600; ++trial) {
    const int cols = 1 + static_cast<int>(rng() % 90), height = 1 + static_cast<int>(rng() % 60);
    const int taps = 1 + 2 * static_cast<int>(rng() % 8);
    const double sigma = 0.3 + static_cast<double>(rng() % 1000) / 300.0;
    cv::Mat src(height, cols, CV_8UC1);
    cv::randu(src, 0, 256);
    if (trial % 3 == 0) src = (src > 128);  // Hard edges of 0 and 255: the sums' extremes.
    if (trial % 7 == 0) src.setTo(255);     // The largest sums of all.
    cv::Mat expected, got;
    cv::GaussianBlur(src, expected, cv::Size(taps, taps), sigma, sigma);
    GaussianBlur8(src, got, taps, sigma, rows);
    ASSERT_EQ(DifferingPixels(expected, got), 0)
        << cols << "x" << height << ", " << taps << " taps, sigma " << sigma;
  }
}

TEST(GaussianBlur8, GivesOpenCvsPixelsOnACameraSizedFrame) {
  // The size the estimator smooths (a 640x480 frame shrunk to 400 wide), with texture and
  // edges at every scale.
  cv::Mat src(300, 400, CV_8UC1);
  cv::randu(src, 0, 256);
  cv::GaussianBlur(src, src, cv::Size(0, 0), 3.0);
  cv::rectangle(src, {50, 40}, {300, 200}, cv::Scalar(255), cv::FILLED);
  cv::line(src, {0, 299}, {399, 0}, cv::Scalar(0), 3);
  std::vector<std::uint16_t> rows;
  cv::Mat expected, got;
  cv::GaussianBlur(src, expected, cv::Size(5, 5), 1.0);
  GaussianBlur8(src, got, 5, 1.0, rows);
  EXPECT_EQ(DifferingPixels(expected, got), 0);
  // Frame after frame: the scratch and the output keep their memory.
  const void* scratch = rows.data();
  const void* pixels = got.data;
  GaussianBlur8(src, got, 5, 1.0, rows);
  EXPECT_EQ(rows.data(), scratch);
  EXPECT_EQ(got.data, pixels);
}

TEST(GaussianBlur8, LeavesAViewIntoALargerImageToOpenCv) {
  // OpenCV reads the pixels around a view instead of reflecting at its edge; a view must come
  // out as OpenCV makes it, not as a reflected copy would.
  cv::Mat whole(60, 80, CV_8UC1);
  cv::randu(whole, 0, 256);
  const cv::Mat view = whole(cv::Rect(10, 10, 50, 30));
  std::vector<std::uint16_t> rows;
  cv::Mat expected, got, of_copy;
  cv::GaussianBlur(view, expected, cv::Size(5, 5), 1.0);
  GaussianBlur8(view, got, 5, 1.0, rows);
  EXPECT_EQ(DifferingPixels(expected, got), 0);
  GaussianBlur8(view.clone(), of_copy, 5, 1.0, rows);
  EXPECT_GT(DifferingPixels(expected, of_copy), 0);  // The two borders do differ.
}

}  // namespace
}  // namespace idog::nav
