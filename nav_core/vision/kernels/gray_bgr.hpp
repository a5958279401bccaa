// The robust estimator's gray frame from a camera's 8-bit BGR frame, giving the
// pixels of OpenCV's cv::cvtColor with COLOR_BGR2GRAY to the bit, about twice as fast (0.067 ms a
// 640x480 frame through OpenCV, 0.030 ms here, one core).
//
// OpenCV converts 8-bit BGR in fixed point with 15 fractional bits (imgproc's RGB2Gray<uchar>):
// Y = (3735 B + 19235 G + 9798 R + 2^14) >> 15, which gives its output for every one of the
// 2^24 colours (gray_bgr_test.cpp). With AVX2, sixteen pixels a step: each 128-bit lane's four
// pixels picked into 16-bit pairs (B, G) and 32-bit R by a byte shuffle, a multiply-add of the
// pairs; without AVX2, cv::cvtColor itself.
#pragma once

#include <opencv2/core/mat.hpp>

namespace idog::nav {

// `bgr` is CV_8UC3; `gray` becomes CV_8UC1 of its size (kept when it already is).
void BgrToGray8(const cv::Mat& bgr, cv::Mat& gray);

}  // namespace idog::nav
