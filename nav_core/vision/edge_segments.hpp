// Straight edge segments from an image, for the robust vanishing-point method. Hough lines
// forget where a line is and how long it is, so two lines of one thick edge meet on the edge
// itself, and thirty lines can all come from one cluttered patch. Segments keep both.
//
// Method: Canny edge pixels, each with its gradient orientation, are grown into regions of
// 8-connected pixels whose orientation stays within a tolerance of the region's mean (as in
// LSD's region growing, without its a-contrario validation). A region becomes a segment when
// its pixels lie close to their principal axis; its end points are the extreme projections.
// Pieces of one edge broken at junctions are then joined (MergeCollinear).
//
// Speed: the edge map is Canny's (the same pixels as OpenCV's cv::Canny on the
// same derivatives, L2 magnitude; tested on every York photograph), computed here without
// OpenCV's deque-based hysteresis: non-maximum suppression and both thresholds in one
// branch-free pass per row, then one flood fill from the strong pixels. A detector keeps its
// buffers from frame to frame, so a camera stream allocates nothing per frame once warm.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "nav_core/vision/image_line.hpp"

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
  // From the second pass on, a piece that did not change in the last one looks only at those
  // that did (the same joins, sooner); true: every pass looks at every pair, as a reference.
  bool merge_every_pair_each_pass = false;
};

// Joins collinear pieces as described above; returns the merged list (order not kept).
std::vector<ImageLine> MergeCollinear(std::vector<ImageLine> pieces,
                                      const EdgeSegmentOptions& options);

// The merge's working columns, kept by a caller that merges frame after frame.
struct MergeScratch {
  std::vector<double> dir, len, kdir, kx0, ky0, kx1, ky1;
  std::vector<std::size_t> by_dir, by_len, pos, dirty_at, sort_buffer;
  std::vector<char> gone, joined, kgone, knear, dirty, next_dirty;
  std::vector<ImageLine> kept;
};
// The same, in place, with no allocation once `scratch` and `pieces` have the sizes.
void MergeCollinear(std::vector<ImageLine>& pieces, const EdgeSegmentOptions& options,
                    MergeScratch& scratch);

// The merge's order of pieces, exposed for its test: `order` (indices into `len`) sorted by
// length, longest first, equal lengths keeping their order (std::stable_sort's answer), through
// `buffer` kept by the caller instead of a buffer of its own each call.
void StableSortByLength(std::vector<std::size_t>& order, const std::vector<double>& len,
                        std::vector<std::size_t>& buffer);

struct EdgeSegmentResult {
  std::vector<ImageLine> segments;  // is_segment = true, strength = length in px.
  cv::Mat edges;                    // The Canny edge map (CV_8U, 0 or 255).
};

// Canny's edge map from 16-bit derivatives with the L2 magnitude and thresholds `low` and
// `high` on it: the pixels cv::Canny(dx, dy, edges, low, high, true) marks. `edges` is
// reallocated only when its size or type differ. The derivatives must lie within +-23170 (so
// that the squared magnitude fits an int, as in OpenCV): any Sobel or Scharr derivative of an
// 8-bit image does.
void CannyFromDerivatives(const cv::Mat& dx, const cv::Mat& dy, double low, double high,
                          cv::Mat& edges);

// Finds segments frame after frame with the same buffers. Not thread-safe.
class EdgeSegmentDetector {
 public:
  struct Pixel {  // Not initialised: the growing's buffers are allocated without a pass.
    int x, y;
  };

  // Stage 1: 3x3 Sobel derivatives of `gray` (8-bit, one channel, smoothed as the caller
  // wants) and Canny's edge map from them. The map stays valid until the next call.
  const cv::Mat& Edges(const cv::Mat& gray, double low, double high);
  // Stage 2: the segments of the last Edges() (its thresholds in `options` are not used).
  std::vector<ImageLine> Segments(const EdgeSegmentOptions& options);

 private:
  cv::Mat dx_, dy_, edges_;
  std::vector<std::int32_t> mag_;    // Three rolling rows of squared magnitudes, bordered.
  std::vector<std::uint8_t> state_;  // Per pixel, bordered by one: classes, then growing.
  std::vector<std::int32_t> flood_;  // The flood fill's stack of bordered indices.
  std::vector<std::uint8_t> busy_;   // Per 16 pixels of a row: any above the low threshold.
  std::vector<std::uint8_t> seeds_;  // Per pixel of a row: weak beside a strong one.
  std::vector<ImageLine> pieces_;    // The regions' segments, before merging.
  MergeScratch merge_;               // The merge's columns.
  // The growing's, rows x cols each (not zeroed): its stack, a pixel a word (y high, x low),
  // and the region's pixels.
  std::unique_ptr<std::uint64_t[]> stack_;
  std::unique_ptr<Pixel[]> region_;
  std::size_t pixels_capacity_ = 0;
};

// `gray` is 8-bit single channel, already smoothed as the caller wants. One call, one frame:
// a stream keeps an EdgeSegmentDetector instead.
EdgeSegmentResult DetectEdgeSegments(const cv::Mat& gray, const EdgeSegmentOptions& options);

}  // namespace idog::nav
