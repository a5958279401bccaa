// The picture an engineer looks at to see what the vision did, like the paper's figure 5:
// edges, detected lines (rejected ones dimmed), inliers, the per-frame, least-squares and
// buffered vanishing points, the search band and the deviation bar, with a legend.
#pragma once

#include <opencv2/core/mat.hpp>

#include "nav_core/vision/vanishing_point.hpp"

namespace idog::nav {

// `image` is the frame the report came from (any format Estimate() accepts). Returns an 8-bit
// BGR image of the same size with a 40-pixel strip below it for the deviation bar and legend.
// Draw the report with keep_edges = true to see the edges.
cv::Mat DrawVpOverlay(const cv::Mat& image, const VpReport& report);

}  // namespace idog::nav
