// How many pixels two images differ in, for the tests of our own copies of OpenCV's passes
// (the Gaussian, the reduction, the gray conversion), which must give its pixels to the bit.
#pragma once

#include <opencv2/core.hpp>

namespace idog::test {

// The pixels that differ; -1 when the sizes or types do.
inline int DifferingPixels(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return -1;
  return cv::countNonZero(a != b);
}

}  // namespace idog::test
