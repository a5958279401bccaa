// Straight edge segments from an image, for the robust vanishing-point method. Hough lines
// forget where a line is and how long it is, so two lines of one thick edge meet on the edge
// itself, and thirty lines can all come from one cluttered patch. Segments keep both.
//
// Method: Canny edge pixels, each with its gradient orientation, are grown into regions of
// 8-connected pixels whose orientation stays within a tolerance of the region's mean (as in
// LSD's region growing, without its a-contrario validation). A region becomes a segment when
// its pixels lie close to their principal axis; its end points are the extreme projections.
// Pieces of one edge broken at junctions are then joined (MergeCollinear).
#pragma once

#include <vector>

#include <opencv2/core/mat.hpp>

#include "nav_core/image_line.hpp"

namespace idog::nav {

struct EdgeSegmentOptions {
  double canny_low = 40.0;  // Canny hysteresis thresholds on the L2 Sobel magnitude.
  double canny_high = 100.0;
  double angle_tolerance_deg = 22.5;  // Orientation spread allowed inside one region, deg.
  double max_width_px = 1.0;          // Max RMS distance of a region's pixels from its axis.
  double min_length_px = 20.0;        // Shorter segments are dropped (after merging), px.
  double min_piece_px = 8.0;          // Pieces shorter than this are not kept for merging, px.
  // Collinear pieces (an edge broken at junctions or by noise) are joined into one segment
  // when their directions differ by less than merge_angle_deg, each end lies within
  // merge_offset_px of the other's line, and the gap between them is at most merge_gap_px.
  double merge_angle_deg = 2.0;
  double merge_offset_px = 1.5;
  double merge_gap_px = 12.0;
};

// Joins collinear pieces as described above; returns the merged list (order not kept).
std::vector<ImageLine> MergeCollinear(std::vector<ImageLine> pieces,
                                      const EdgeSegmentOptions& options);

struct EdgeSegmentResult {
  std::vector<ImageLine> segments;  // is_segment = true, strength = length in px.
  cv::Mat edges;                    // The Canny edge map (CV_8U, 0 or 255).
};

// `gray` is 8-bit single channel, already smoothed as the caller wants.
EdgeSegmentResult DetectEdgeSegments(const cv::Mat& gray, const EdgeSegmentOptions& options);

}  // namespace idog::nav
