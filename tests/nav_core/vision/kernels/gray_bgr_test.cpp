// BgrToGray8 (nav_core/vision/kernels/gray_bgr.hpp) against cv::cvtColor with COLOR_BGR2GRAY: the same pixels
// for every colour, for any width (the vector steps' tails) and for views into a larger frame.
#include "nav_core/vision/kernels/gray_bgr.hpp"

#include <cstdint>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "tests/support/image_compare.hpp"

namespace idog::nav {
namespace {

using idog::test::DifferingPixels;

TEST(BgrToGray8, GivesOpenCvsPixelForEveryColour) {
  // All 2^24 colours, one a pixel, in one 4096x4096 frame.
  cv::Mat all(4096, 4096, CV_8UC3);
  std::uint8_t* p = all.ptr<std::uint8_t>(0);
  for (std::uint32_t c = 0; c < (1u << 24); ++c) {
    p[3 * c] = static_cast<std::uint8_t>(c);
    p[3 * c + 1] = static_cast<std::uint8_t>(c >> 8);
    p[3 * c + 2] = static_cast<std::uint8_t>(c >> 16);
  }
  cv::Mat expected, got;
  cv::cvtColor(all, expected, cv::COLOR_BGR2GRAY);
  BgrToGray8(all, got);
  EXPECT_EQ(DifferingPixels(expected, got), 0);
}

TEST(BgrToGray8, GivesOpenCvsPixelsForAnyWidthAndForAViewIntoAFrame) {
  std::mt19937 rng(24);
  cv::Mat got;  // Kept from call to call, as the estimator keeps its buffer.
  for (int cols = 1; cols <= 70; ++cols) {
    for (int rows : {1, 2, 5}) {
      cv::Mat frame(rows, cols, CV_8UC3);
      cv::randu(frame, 0, 256);
      cv::Mat expected;
      cv::cvtColor(frame, expected, cv::COLOR_BGR2GRAY);
      BgrToGray8(frame, got);
      ASSERT_EQ(DifferingPixels(expected, got), 0) << rows << "x" << cols;
    }
  }
  // The camera's frame, and views into it whose rows are not contiguous.
  cv::Mat frame(480, 640, CV_8UC3);
  cv::randu(frame, 0, 256);
  for (const cv::Mat& view :
       {frame, frame.rowRange(240, 480), frame.colRange(3, 617), frame(cv::Rect(1, 2, 45, 33))}) {
    cv::Mat expected;
    cv::cvtColor(view, expected, cv::COLOR_BGR2GRAY);
    BgrToGray8(view, got);
    ASSERT_EQ(DifferingPixels(expected, got), 0) << view.cols << "x" << view.rows;
  }
}

}  // namespace
}  // namespace idog::nav
