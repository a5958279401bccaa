// The York Urban photographs with their ground-truth vanishing points
// (../shared/data/vp/york_urban, see its README): loading gt.csv and the angular error of a
// detected pixel VP against the ground-truth direction, as the accuracy tests and
// tools/vp_accuracy measure it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

namespace idog::testing {

struct YorkUrbanImage {
  std::string name;  // File name, e.g. P1020171.jpg.
  std::string path;  // Full path.
  double focal_px = 0;
  cv::Point2d principal_point;
  cv::Point3d forward_direction;  // Unit, OpenCV camera frame (x right, y down, z forward).
  cv::Point2d forward_px;
  bool forward_in_image = false;
};

// Reads <dir>/gt.csv; empty with *error set when it cannot.
std::vector<YorkUrbanImage> LoadYorkUrban(const std::string& dir, std::string* error);

// Angle in degrees between K^-1 [x y 1] and the ground-truth forward direction (antipodes
// equal); 90 for a miss (nullopt).
double ForwardErrorDeg(const YorkUrbanImage& image, const std::optional<cv::Point2d>& vp);

// The summaries the accuracy tests, tools/vp_accuracy and bench/vp_york report, computed once:
// the percentage (0..100) of `errors_deg` at most `deg` (0 for none), and the q-quantile
// (q in 0..1) interpolated between order statistics, so that q = 0.5 is the median (the mean
// of the middle two for an even count; 0 for none).
double PercentWithin(const std::vector<double>& errors_deg, double deg);
double Quantile(std::vector<double> values, double q);

}  // namespace idog::testing
