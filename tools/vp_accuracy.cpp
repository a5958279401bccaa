// Measures the vanishing-point estimator against the York Urban ground truth: for each image
// whose forward VP lies in the frame (or all with --all), the angle between the detected and
// the true forward direction, then the share within 2, 5 and 10 degrees and the median.
//   vp_accuracy [--method robust|paper] [--all] [--verbose] [--set NAME=VALUE]... YORK_URBAN_DIR
// --set changes one numeric option (by its field name in VpOptions) for tuning experiments.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "app/allocator_tuning.hpp"
#include "nav_core/vision/vanishing_point.hpp"
#include "tests/support/york_urban.hpp"

int main(int argc, char** argv) {
  idog::app::TuneAllocatorForFrames();
  std::string method = "robust", dir;
  bool all = false, verbose = false;
  std::vector<std::pair<std::string, double>> sets;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--set") && i + 1 < argc) {
      const std::string kv = argv[++i];
      const auto eq = kv.find('=');
      if (eq == std::string::npos) {
        std::fprintf(stderr, "vp_accuracy: --set wants NAME=VALUE, got %s\n", kv.c_str());
        return 2;
      }
      sets.emplace_back(kv.substr(0, eq), std::stod(kv.substr(eq + 1)));
      continue;
    }
    if (!std::strcmp(argv[i], "--method") && i + 1 < argc) {
      method = argv[++i];
    } else if (!std::strcmp(argv[i], "--all")) {
      all = true;
    } else if (!std::strcmp(argv[i], "--verbose")) {
      verbose = true;
    } else {
      dir = argv[i];
    }
  }
  const auto m = idog::nav::ParseVpMethod(method);
  if (dir.empty() || !m) {
    std::fprintf(stderr, "usage: vp_accuracy [--method robust|paper] [--all] [--verbose] DIR\n");
    return 2;
  }
  std::string error;
  const auto images = idog::testing::LoadYorkUrban(dir, &error);
  if (images.empty()) {
    std::fprintf(stderr, "vp_accuracy: %s\n", error.c_str());
    return 1;
  }
  idog::nav::VpOptions options = *m == idog::nav::VpMethod::kPaper ? idog::nav::VpOptions::Paper()
                                                                   : idog::nav::VpOptions::Robust();
  {
    idog::nav::VpOptions& o = options;
    const std::map<std::string, double*> doubles = {
        {"canny_high_per_mean", &o.canny_high_per_mean},
        {"canny_low_per_high", &o.canny_low_per_high},
        {"gaussian_sigma_px", &o.gaussian_sigma_px},
        {"reject_vertical_deg", &o.reject_vertical_deg},
        {"reject_horizontal_deg", &o.reject_horizontal_deg},
        {"sigma_px", &o.sigma_px},
        {"band_top_fraction", &o.band_top_fraction},
        {"band_bottom_fraction", &o.band_bottom_fraction},
        {"segment_angle_tolerance_deg", &o.segment_angle_tolerance_deg},
        {"segment_max_width_px", &o.segment_max_width_px},
        {"min_segment_length_px", &o.min_segment_length_px},
        {"inlier_angle_deg", &o.inlier_angle_deg}};
    const std::map<std::string, int*> ints = {
        {"median_kernel_px", &o.median_kernel_px},
        {"hough_min_votes", &o.hough_min_votes},
        {"max_lines", &o.max_lines},
        {"hypothesis_segments", &o.hypothesis_segments},
        {"refine_iterations", &o.refine_iterations},
        {"min_inliers", &o.min_inliers},
        {"max_processing_width_px", &o.max_processing_width_px},
        {"segment_detection_width_px", &o.segment_detection_width_px}};
    for (const auto& [name, value] : sets) {
      if (doubles.count(name)) {
        *doubles.at(name) = value;
      } else if (ints.count(name)) {
        *ints.at(name) = static_cast<int>(value);
      } else if (name == "equalize_histogram") {
        o.equalize_histogram = value != 0.0;
      } else {
        std::fprintf(stderr, "vp_accuracy: no numeric option %s\n", name.c_str());
        return 2;
      }
    }
    if (const auto s = o.Validate(); !s.ok()) {
      std::fprintf(stderr, "vp_accuracy: %s\n", s.message().c_str());
      return 2;
    }
  }
  std::vector<double> errors;
  double total_ms = 0;
  for (const auto& im : images) {
    if (!all && !im.forward_in_image) continue;
    idog::nav::VpOptions o = options;
    o.principal_point_px = im.principal_point;
    idog::nav::VanishingPointEstimator estimator(o);
    const cv::Mat img = cv::imread(im.path);
    const auto t0 = std::chrono::steady_clock::now();
    const auto report = estimator.Estimate(img);
    total_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const double e = idog::testing::ForwardErrorDeg(im, report.vp_least_squares);
    errors.push_back(e);
    if (verbose) {
      std::printf("%s gt (%.0f, %.0f) got %s (%.0f, %.0f) err %.2f deg, %d/%d lines\n",
                  im.name.c_str(), im.forward_px.x, im.forward_px.y, report.found ? "" : "none",
                  report.vp_least_squares ? report.vp_least_squares->x : 0.0,
                  report.vp_least_squares ? report.vp_least_squares->y : 0.0, e, report.inliers,
                  report.lines_kept);
    }
  }
  const auto share = [&](double deg) { return idog::testing::PercentWithin(errors, deg); };
  const std::size_t n = errors.size();
  const double median = idog::testing::Quantile(errors, 0.5);
  std::printf(
      "method %s, %zu images: within 2 deg %.1f%%, within 5 deg %.1f%%, within 10 deg %.1f%%, "
      "median %.2f deg; estimator %.2f ms an image on average\n",
      method.c_str(), n, share(2), share(5), share(10), median, total_ms / static_cast<double>(n));
  return 0;
}
