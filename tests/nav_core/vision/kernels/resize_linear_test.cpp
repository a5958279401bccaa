// ResizeLinear8 (nav_core/vision/kernels/resize_linear.hpp) against cv::resize with INTER_LINEAR: the same
// pixels, for the estimator's reduction of a camera frame and for any shrink it may be given.
#include "nav_core/vision/kernels/resize_linear.hpp"

#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "tests/support/image_compare.hpp"

namespace idog::nav {
namespace {

using idog::test::DifferingPixels;

cv::Mat Random(int rows, int cols, std::mt19937& rng, int trial) {
  cv::Mat m(rows, cols, CV_8UC1);
  cv::randu(m, 0, 256);
  if (trial % 3 == 0) m = (m > 128);  // Hard edges of 0 and 255: the sums' extremes.
  if (trial % 7 == 0) m.setTo(255);   // The largest sums of all.
  if (trial % 5 == 0) cv::GaussianBlur(m, m, cv::Size(0, 0), 1.0 + static_cast<double>(rng() % 4));
  return m;
}

TEST(ResizeLinear8, GivesOpenCvsPixelsForTheCameraFrame) {
  // 640x480 to 400x300, as the estimator reduces a frame; and the lower half alone (a view
  // into the frame), as it does outdoors.
  std::mt19937 rng(400);
  ResizeLinearBuffers buffers;
  for (int trial = 0; trial < 30; ++trial) {
    const cv::Mat frame = Random(480, 640, rng, trial);
    for (const cv::Mat& src : {frame, frame.rowRange(240, 480)}) {
      const cv::Size size(400, src.rows * 400 / 640);
      cv::Mat expected, got;
      cv::resize(src, expected, size, 0, 0, cv::INTER_LINEAR);
      ResizeLinear8(src, got, size, buffers);
      ASSERT_EQ(DifferingPixels(expected, got), 0)
          << "trial " << trial << ", " << src.rows << " rows";
    }
  }
}

TEST(ResizeLinear8, GivesOpenCvsPixelsForAnyShrinkAndLeavesTheRestToIt) {
  // Sizes from 1 to 300 pixels a side, shrunk by 1 to 2 times (the fast path), and grown or
  // shrunk by more (cv::resize's own); widths that are and are not multiples of eight.
  std::mt19937 rng(8);
  ResizeLinearBuffers buffers;
  for (int trial = 0; trial < 1500; ++trial) {
    const int cols = 1 + static_cast<int>(rng() % 300), rows = 1 + static_cast<int>(rng() % 120);
    const auto factor = [&](bool any) {
      const double r = static_cast<double>(rng() % 1000) / 1000.0;
      return any ? 0.2 + 3.0 * r : 0.5 + 0.5 * r;  // Any size, or a shrink of 1 to 2 times.
    };
    const double fx = factor(trial % 10 == 0), fy = factor(trial % 10 == 1);
    const cv::Size size(std::max(1, static_cast<int>(cols * fx)),
                        std::max(1, static_cast<int>(rows * fy)));
    const cv::Mat src = Random(rows, cols, rng, trial);
    cv::Mat expected, got;
    cv::resize(src, expected, size, 0, 0, cv::INTER_LINEAR);
    ResizeLinear8(src, got, size, buffers);
    ASSERT_EQ(DifferingPixels(expected, got), 0)
        << cols << "x" << rows << " to " << size.width << "x" << size.height;
  }
}

}  // namespace
}  // namespace idog::nav
