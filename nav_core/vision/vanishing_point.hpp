// The vanishing-point estimator: the vision module of the paper (section 3.2). Given a camera
// frame, it finds the corridor's vanishing point and turns it into the deviation (0..255) the
// controller steers by. It keeps the last frames' points for the temporal median (step 8), so
// one estimator serves one camera stream; Reset() starts a new stream.
//
// Pure: no I/O, no threads. Stage times are read from the StageClock the caller passes.
// Not thread-safe; use one estimator per thread.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "nav_core/vision/edge_segments.hpp"
#include "nav_core/vision/image_line.hpp"
#include "nav_core/vision/kernels/resize_linear.hpp"
#include "nav_core/vision/stage_clock.hpp"
#include "nav_core/vision/vanishing_point_options.hpp"
#include "nav_core/vision/vp_stages.hpp"

namespace idog::nav {

enum class VpFailure {
  kNone,
  kEmptyImage,        // No pixels.
  kUnsupportedImage,  // A pixel format the estimator cannot read.
  kImageTooSmall,     // Below min_image_side_px on a side.
  kTooFewLines,       // Fewer than two usable lines after step 4.
  kNoCandidate,       // No pair of lines meets inside the candidate region (step 6).
  kNoConsensus,       // Candidates exist but too few lines agree on any of them.
};
const char* ToString(VpFailure failure);

// Milliseconds spent in each stage of one Estimate() call.
struct VpStageTimes {
  double preprocess_ms = 0;  // Steps 1 (and the grayscale conversion).
  double edges_ms = 0;       // Step 2.
  double lines_ms = 0;       // Step 3 (Hough) or segment extraction.
  double filter_ms = 0;      // Step 4.
  double consensus_ms = 0;   // Steps 5-6.
  double refine_ms = 0;      // Step 7.
  double total_ms = 0;
};

struct VpReport {
  bool found = false;  // A vanishing point was found in this frame.
  VpFailure failure = VpFailure::kNone;
  std::string reason;  // Why not, in words, when !found.

  // Pixel coordinates of the input image: origin top-left, x right, y down.
  std::optional<cv::Point2d> vp_frame;          // Best candidate intersection (step 5).
  std::optional<cv::Point2d> vp_least_squares;  // Refined over the inliers (step 7).
  std::optional<cv::Point2d> vp_buffered;       // Median of the last frames (step 8).
  std::optional<int> deviation;  // Step 9, from the buffered VP: 0 far left .. 255 far right.

  int lines_detected = 0;  // Hough lines or segments found.
  int lines_kept = 0;      // Left after steps 3-4.
  int inliers = 0;         // Kept lines supporting vp_least_squares.
  double confidence = 0;   // 0..1: the supporting share of kept lines (by length for segments).
  int iterations = 0;      // Candidates tried.
  bool tracked = false;    // Found by the search near the last frame's point (robust, a stream).
  VpStageTimes times;

  cv::Size image_size;           // Of the input.
  double scale = 1.0;            // Processed pixels per input pixel (< 1 for large inputs).
  cv::Point2d principal_point;   // In input pixels.
  cv::Rect2d candidate_region;   // Step 6, in input pixels.
  std::vector<ImageLine> lines;  // Every detected line, in input pixels, with use and inlier.
  cv::Mat edges;                 // Step 2's edge map (only the processed part for outdoor
                                 // scenes), when asked for.
  double edges_scale = 1.0;      // Edge-map pixels per input pixel.
};

namespace vp_detail {
// A kept segment as the robust consensus scores it.
struct SegmentGeometry {
  cv::Point2d mid;
  cv::Point2d dir;  // Unit.
  double half_length;
  double length;
};
}  // namespace vp_detail

class VanishingPointEstimator {
 public:
  // `options` must pass Validate() (the config loader checks it before anything starts).
  explicit VanishingPointEstimator(const VpOptions& options);

  // Estimates the vanishing point of one frame of the stream. Any image is accepted; those that
  // cannot be processed come back with found = false and the reason.
  VpReport Estimate(const cv::Mat& image, const StageClock& clock = ZeroClock(),
                    bool keep_edges = false);

  // Forgets the previous frames (step 8's buffer and the point the search starts from).
  void Reset() {
    buffer_.Reset();
    track_.reset();
    tracked_frames_ = 0;
  }

  const VpOptions& options() const { return options_; }

 private:
  // One frame's search in processed pixels; fills the consensus fields of `report`.
  void EstimatePaper(std::vector<ImageLine>& lines, cv::Rect2d region, const StageClock& clock,
                     VpReport& report) const;
  void EstimateRobust(std::vector<ImageLine>& lines, cv::Rect2d region, const StageClock& clock,
                      VpReport& report);

  VpOptions options_;
  TemporalMedian buffer_;
  EdgeSegmentDetector segments_;          // The robust method's buffers, kept from frame to frame.
  cv::Mat gray_;                          // The frame in gray, when it came in colour.
  cv::Mat reduced_;                       // The frame shrunk for finding segments.
  ResizeLinearBuffers resize_buffers_;    // Its scratch.
  cv::Mat pre_a_, pre_b_;                 // Step 1's results.
  std::vector<std::uint16_t> blur_rows_;  // Step 1's Gaussian's scratch.
  std::vector<double> columns_;           // The segments' geometry in columns, for the scores.
  std::vector<LineNormal> hypothesis_;    // The candidates' lines.
  // The robust consensus's lists: the kept lines, their geometry, by length, and the
  // supporting lines and weights of a reweighted fit.
  std::vector<int> kept_, order_;
  std::vector<vp_detail::SegmentGeometry> geo_;
  std::vector<ImageLine> settle_lines_;
  std::vector<double> settle_weights_;
  // The robust method's temporal reuse: the last frame's point (processed pixels), how many
  // frames in a row were found near it, and the confidence of the last full search.
  std::optional<cv::Point2d> track_;
  int tracked_frames_ = 0;
  double track_confidence_ = 0;
};

}  // namespace idog::nav
