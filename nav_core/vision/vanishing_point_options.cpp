#include "nav_core/vision/vanishing_point_options.hpp"

#include <cmath>
#include <sstream>

namespace idog::nav {
namespace {

template <typename T>
Status Range(const char* name, T value, T lo, T hi, const char* allowed) {
  if (!(value >= lo && value <= hi)) {
    std::ostringstream os;
    os << "vision option '" << name << "' is " << value << "; allowed: " << allowed;
    return Status::Error(os.str());
  }
  return Status::Ok();
}

}  // namespace

Status VpOptions::Validate() const {
  const Status checks[] = {
      Range("min_image_side_px", min_image_side_px, 8, 100000, "8 or more"),
      Range("max_processing_width_px", max_processing_width_px, 64, 100000, "64 or more"),
      Range("median_kernel_px", median_kernel_px, 0, 31, "0, 1 or an odd number up to 31"),
      Range("gaussian_sigma_px", gaussian_sigma_px, 0.0, 10.0, "0 (off) to 10"),
      Range("canny_high_per_mean", canny_high_per_mean, 1e-3, 100.0, "more than 0"),
      Range("canny_low_per_high", canny_low_per_high, 1e-3, 1.0, "more than 0, at most 1"),
      Range("hough_rho_px", hough_rho_px, 0.1, 100.0, "0.1 to 100"),
      Range("hough_theta_deg", hough_theta_deg, 0.05, 10.0, "0.05 to 10"),
      Range("hough_min_votes", hough_min_votes, 1, 100000, "1 or more"),
      Range("max_lines", max_lines, 2, 10000, "2 or more"),
      Range("reject_vertical_deg", reject_vertical_deg, 0.0, 45.0, "0 to 45"),
      Range("reject_horizontal_deg", reject_horizontal_deg, 0.0, 45.0, "0 to 45"),
      Range("sigma_px", sigma_px, 1e-3, 100.0, "more than 0, at most 100"),
      Range("consensus_fraction", consensus_fraction, 0.05, 1.0, "0.05 to 1 (paper: 0.5-0.8)"),
      Range("success_probability", success_probability, 0.5, 0.999999, "0.5 to 0.999999"),
      Range("initial_outlier_ratio", initial_outlier_ratio, 0.01, 0.99, "0.01 to 0.99"),
      Range("max_ransac_iterations", max_ransac_iterations, 1, 1000000, "1 or more"),
      Range("min_inliers", min_inliers, 2, 10000, "2 or more"),
      Range("band_top_fraction", band_top_fraction, 0.0, 0.99, "0 to 0.99"),
      Range("band_bottom_fraction", band_bottom_fraction, 0.01, 1.0, "0.01 to 1"),
      Range("temporal_window", temporal_window, 1, 100, "1 to 100 frames"),
      Range("segment_angle_tolerance_deg", segment_angle_tolerance_deg, 1.0, 45.0, "1 to 45"),
      Range("segment_max_width_px", segment_max_width_px, 0.1, 10.0, "0.1 to 10"),
      Range("min_segment_length_px", min_segment_length_px, 3.0, 1000.0, "3 to 1000"),
      Range("hypothesis_segments", hypothesis_segments, 2, 1000, "2 to 1000"),
      Range("inlier_angle_deg", inlier_angle_deg, 0.05, 20.0, "0.05 to 20"),
      Range("refine_iterations", refine_iterations, 0, 50, "0 to 50"),
      Range("track_radius_px", track_radius_px, 0.0, 10000.0, "0 (off) to 10000"),
      Range("track_keep_fraction", track_keep_fraction, 0.0, 1.0, "0 to 1"),
      Range("track_full_every", track_full_every, 1, 1000, "1 to 1000 frames"),
      Range("segment_detection_width_px", segment_detection_width_px, 0, 100000,
            "0 (the processing width) or 64 or more"),
  };
  for (const Status& s : checks) {
    if (!s.ok()) return s;
  }
  if (median_kernel_px > 1 && median_kernel_px % 2 == 0) {
    return Status::Error("vision option 'median_kernel_px' is " + std::to_string(median_kernel_px) +
                         "; allowed: 0, 1 or an odd number");
  }
  if (segment_detection_width_px > 0 && segment_detection_width_px < 64) {
    return Status::Error("vision option 'segment_detection_width_px' is " +
                         std::to_string(segment_detection_width_px) +
                         "; allowed: 0 (the processing width) or 64 or more");
  }
  if (band_bottom_fraction <= band_top_fraction) {
    return Status::Error(
        "vision option 'band_bottom_fraction' must be greater than 'band_top_fraction'");
  }
  if (principal_point_px &&
      (!std::isfinite(principal_point_px->x) || !std::isfinite(principal_point_px->y))) {
    return Status::Error("vision option 'principal_point_px' must be finite");
  }
  return Status::Ok();
}

VpOptions VpOptions::Paper() {
  VpOptions o;
  o.method = VpMethod::kPaper;
  return o;
}

VpOptions VpOptions::Robust() {
  VpOptions o;
  o.method = VpMethod::kRobust;
  o.equalize_histogram = false;
  o.median_kernel_px = 0;
  o.gaussian_sigma_px = 1.0;
  o.canny_high_per_mean = 0.5;
  o.reject_vertical_deg = 5.0;
  o.reject_horizontal_deg = 3.0;
  o.band_top_fraction = 0.15;
  o.band_bottom_fraction = 0.85;
  o.min_inliers = 3;
  o.segment_detection_width_px = 400;
  o.track_radius_px = 80.0;
  return o;
}

const char* ToString(VpMethod method) {
  switch (method) {
    case VpMethod::kPaper:
      return "paper";
    case VpMethod::kRobust:
      return "robust";
  }
  return "?";
}

std::optional<VpMethod> ParseVpMethod(const std::string& name) {
  if (name == "paper") return VpMethod::kPaper;
  if (name == "robust") return VpMethod::kRobust;
  return std::nullopt;
}

}  // namespace idog::nav
