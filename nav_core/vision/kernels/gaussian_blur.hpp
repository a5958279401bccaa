// Step 1's Gaussian smoothing of an 8-bit gray image (paper 3.2), giving the pixels of OpenCV's
// cv::GaussianBlur on 8-bit images to the bit, faster (0.075 ms at 400x300 through
// OpenCV, for 120 thousand pixels).
//
// OpenCV smooths 8-bit images in fixed point: the kernel in 8 fractional bits (the rounding
// error of each weight carried into the next, the centre taking what makes the sum one), a
// horizontal pass exact in 16 bits, a vertical pass exact in 32, one rounding at the end. The
// same integer arithmetic here, in passes written to be vectorised; the border is
// BORDER_REFLECT_101 (OpenCV's default: ... 2 1 | 0 1 2 ...).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace idog::nav {

// The kernel of `taps` (odd, >= 1) weights for `sigma_px` (> 0) in 8 fractional bits, summing
// to 256: OpenCV's for 8-bit images.
std::vector<std::uint16_t> GaussianKernelFixed8(int taps, double sigma_px);

// Smooths `src` (CV_8UC1) into `dst` with a taps x taps kernel of `sigma_px` in both
// directions. `rows` is scratch kept by the caller (taps rows of 16-bit sums; no allocation once
// it has the size). `dst` must not share `src`'s pixels. What the fast path does not take goes to
// cv::GaussianBlur itself: an image with a side under `taps` (its border reflects more than
// once), more than 63 taps, and a view into a larger image (OpenCV then reads the pixels
// around the view instead of reflecting, and not in fixed point).
void GaussianBlur8(const cv::Mat& src, cv::Mat& dst, int taps, double sigma_px,
                   std::vector<std::uint16_t>& rows);

}  // namespace idog::nav
