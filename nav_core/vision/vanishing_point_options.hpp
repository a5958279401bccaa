// Every parameter of the vanishing-point estimator (paper section 3.2, the numbered list in
// DESIGN.md), in one place, with its unit and range. A default-constructed VpOptions holds the
// paper's numbers (the Paper() preset: Hough lines, pair RANSAC). Robust() is the program's
// default: it keeps the paper's steps but works on edge segments with their length and
// position, and scores candidates by how much line length points at them.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <opencv2/core/types.hpp>

#include "nav_core/common/status.hpp"

namespace idog::nav {

enum class VpMethod {
  kPaper,   // Hough lines, RANSAC over pairs, SVD least squares (paper 3.2, steps 1-9).
  kRobust,  // Edge segments, length-weighted angular consensus, reweighted least squares.
};

enum class VpScene {
  kIndoor,   // Whole image processed, VP searched in a horizontal band (middle third for Paper()).
  kOutdoor,  // Only the lower half processed, VP searched in that half's upper half (paper 3.2;
             // the robust method also above it, up to band_top: a camera tilted down).
};

struct VpOptions {
  VpMethod method = VpMethod::kPaper;
  VpScene scene = VpScene::kIndoor;

  // Input handling.
  int min_image_side_px = 32;          // Smaller images are refused (too little to see), >= 8.
  int max_processing_width_px = 1280;  // Wider images are shrunk for processing, >= 64.

  // Step 1: grayscale, histogram equalisation, median filter.
  bool equalize_histogram = true;  // Paper: yes.
  int median_kernel_px = 5;        // Odd, 0 or 1 = off. Paper: 5 (5x5).
  double gaussian_sigma_px = 0.0;  // Extra Gaussian smoothing before edges, 0 = off, px.

  // Step 2: Canny with thresholds adapted to the image: high = k * mean intensity.
  double canny_high_per_mean = 1.66;  // Paper: 1.66. > 0.
  double canny_low_per_high = 0.4;    // Paper: 0.4. In (0, 1].

  // Step 3 (Paper method): standard Hough transform.
  double hough_rho_px = 1.0;     // Accumulator resolution in rho, px, > 0.
  double hough_theta_deg = 1.0;  // Accumulator resolution in theta, degrees, > 0.
  int hough_min_votes = 60;      // Accumulator threshold for a line to exist, >= 1.
  int max_lines = 30;            // Keep at most this many strongest lines. Paper: 30.

  // Step 4: reject lines that cannot point at a forward vanishing point.
  double reject_vertical_deg = 5.0;     // Lines within this of vertical are dropped. Paper: 5.
  double reject_horizontal_deg = 10.0;  // Lines within this of horizontal. Paper: 10.

  // Step 5 (Paper method): RANSAC over pairs of lines.
  double sigma_px = 2.0;               // Line-position noise; inlier if distance^2 < 3.84 sigma^2.
  double consensus_fraction = 0.65;    // Stop once this fraction of lines agree. Paper: 0.5-0.8.
  double success_probability = 0.99;   // p in N = log(1-p)/log(1-(1-eps)^2). Paper: 0.99.
  double initial_outlier_ratio = 0.5;  // eps before any consensus is seen, in (0, 1).
  int max_ransac_iterations = 1000;    // Hard cap on N, >= 1.
  std::uint64_t seed = 20110525;       // RANSAC generator seed: same input, same output.
  int min_inliers = 2;  // Lines that must support a VP (the sampled pair counts), >= 2.

  // Step 6: where a vanishing point may lie, as fractions of the (processed) image height.
  // Indoor: rows [band_top, band_bottom] of the whole image. Outdoor: the lower half is
  // processed and the VP must lie in its upper half, whatever these say.
  double band_top_fraction = 1.0 / 3.0;     // Paper: middle third. In [0, 1).
  double band_bottom_fraction = 2.0 / 3.0;  // In (band_top, 1].

  // Step 8: temporal median over the last frames.
  int temporal_window = 5;  // Frames, >= 1. Paper: 5.

  // Step 9: the principal point the deviation is measured from; image centre when unset.
  std::optional<cv::Point2d> principal_point_px;

  // Robust method only.
  double segment_angle_tolerance_deg = 22.5;  // Edge pixels join a segment within this, deg.
  double segment_max_width_px = 1.0;          // RMS distance of a segment's pixels from its line.
  double min_segment_length_px = 20.0;        // Shorter segments are ignored, px (at 640 wide).
  int hypothesis_segments = 40;               // Pairs of the N longest segments are candidates.
  double inlier_angle_deg = 2.0;  // A segment supports a VP when it points at it within this.
  int refine_iterations = 3;      // Reweighted least-squares rounds after the best candidate.
  // Segments are found on the frame shrunk to this width (Robust(): 400, 39% of a 640x480
  // frame's pixels, twice as fast, the same York accuracy) and each is then measured again on
  // the full-resolution frame; 0 finds them at the processing width.
  int segment_detection_width_px = 0;
  // Temporal reuse in a stream: candidates are first looked for within this many
  // pixels (at 640 wide) of the last frame's point; that answer stands when its confidence is
  // at least track_keep_fraction of the last full search's, and the whole region is searched
  // again otherwise, after a frame without a point, and every track_full_every frames.
  // 0 = every frame searches the whole region (Paper()); Robust(): 80 px, four times what a
  // robot turning at 0.5 rad/s moves the point between two frames at 15 fps.
  double track_radius_px = 0.0;
  double track_keep_fraction = 0.75;
  int track_full_every = 10;

  // Checks every field; the message names the one it rejects and what is allowed.
  Status Validate() const;

  // The pipeline as the paper describes it, every number from its section 3.2.
  static VpOptions Paper();
  // The program's default: the paper's steps on edge segments instead of Hough lines.
  static VpOptions Robust();
  static VpOptions Default() { return Robust(); }
};

const char* ToString(VpMethod method);
std::optional<VpMethod> ParseVpMethod(const std::string& name);

}  // namespace idog::nav
