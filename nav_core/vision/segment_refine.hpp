// Segments found on a reduced image, put back on the full-resolution one ("a reduced
// image for finding segments, refinement at full resolution"). Finding segments costs per
// pixel, so the robust estimator finds them on an image half as wide (a quarter of the
// pixels); a segment found there is off by up to a reduced pixel, and a short one's direction
// by a degree or more, which is more than the estimator's 2-degree inlier test can bear. Each
// segment is therefore measured again on the full image, along its own length only: at every
// full-resolution pixel along it, the intensity profile across it is read a few pixels either
// side (whole pixels, along the image axis nearer the segment's normal), the edge is where its
// derivative peaks (to a fraction of a pixel), and a line is fitted through those edge points,
// weighted by their contrast. The cost is a few hundred reads per segment, not a pass over the
// image.
#pragma once

#include <cstddef>
#include <cstdint>

#include <opencv2/core/mat.hpp>

#include "nav_core/vision/image_line.hpp"

namespace idog::nav {

struct SegmentRefineOptions {
  double search_px = 3.0;     // How far either side of the coarse line the edge is looked for.
  double max_shift_px = 2.0;  // A refined end may move at most this far across the line.
  double min_contrast = 6.0;  // Least intensity step over two pixels for an edge point.
  double min_support = 0.5;   // Share of the samples that must find the edge, one polarity.
};

// Refines `line` (a segment, in `gray`'s pixel coordinates) against `gray` (8-bit, one
// channel). Returns false and leaves `line` as it was when the edge is not found along enough
// of it or the fit would move it further than max_shift_px; otherwise replaces its end points
// (their projections on the refined line), rho and theta, and keeps its use and strength.
bool RefineSegment(const cv::Mat& gray, ImageLine& line, const SegmentRefineOptions& options);

// The refinement's search along one profile, exposed for its test: of the m bytes (5 to 19)
// from p, `stride` apart, the first j in 1 .. m - 2 with the largest step |p[j + 1] - p[j - 1]|,
// and that step; `at` is -1 when every step is 0. `end` is one past the image's last byte (a
// profile along a row is read sixteen bytes at once when they stay before it).
struct ProfilePeak {
  int at, step;
};
ProfilePeak StrongestStep(const std::uint8_t* p, std::ptrdiff_t stride, int m,
                          const std::uint8_t* end);

}  // namespace idog::nav
