// The robust estimator's reduction of the frame before its segments are found (640 to
// 400 wide, bilinear), giving the pixels of OpenCV's cv::resize with INTER_LINEAR on 8-bit gray
// images to the bit, faster (0.065 ms a 640x480 frame through OpenCV, 0.040 ms here).
//
// OpenCV shrinks 8-bit images in fixed point (imgproc/src/resize.cpp, resizeGeneric_ with
// HResizeLinear and VResizeLinear): for each output column its source column sx = floor(fx),
// fx = (x + 0.5) * (src / dst) - 0.5 taken in single precision, and the weights 1 - fx and fx
// in 11 fractional bits; a horizontal pass exact in 32 bits; the vertical pass of its vector
// loop (its arithmetic held for every column of 1500 sizes tried, resize_linear_test.cpp): each
// horizontal sum shifted right by 4, times the row's weight, the high 16 bits kept, the two
// added, rounded off by 2 bits. Here the same integers: with AVX2, the horizontal pass eight
// columns at a time (one 16-byte load, a byte shuffle, a multiply-add of pairs) and the
// vertical one sixteen at a time in 16-bit lanes; without, one column at a time.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace idog::nav {

// Scratch kept by the caller (no allocation once they have the sizes).
struct ResizeLinearBuffers {
  std::vector<std::int32_t> columns;     // Per output column: its source column.
  std::vector<std::int16_t> weights;     // Per output column, then row: the two weights.
  std::vector<std::int32_t> rows;        // Per output row: its source row.
  std::vector<std::int32_t> sums;        // Two rows of horizontal sums.
  std::vector<std::uint8_t> shuffles;    // The AVX2 pass's byte picks, 32 per eight columns.
  std::vector<char> vector_group;        // Per eight columns: 1 where the AVX2 pass makes them,
  std::vector<std::int32_t> group_base;  // from the 16 bytes from this input on.
};

// Shrinks `src` (CV_8UC1) to `size` into `dst`. Anything but a shrink of a gray 8-bit image
// in both directions (at most 2 times, at least 1) goes to cv::resize itself.
void ResizeLinear8(const cv::Mat& src, cv::Mat& dst, cv::Size size, ResizeLinearBuffers& buffers);

}  // namespace idog::nav
