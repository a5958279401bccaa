// The steps of the paper's vision pipeline (section 3.2, DESIGN.md items 1-9) as separate pure
// functions, so that each can be tested on its own. VanishingPointEstimator chains them.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "nav_core/vision/image_line.hpp"
#include "nav_core/vision/vanishing_point_options.hpp"

namespace idog::nav {

// Converts any 1-, 3- or 4-channel 8-bit, 16-bit or float image to 8-bit grayscale. 16-bit
// images are scaled by 1/257, float images are taken as 0..1. Returns an empty Mat and sets
// *error for anything else (2 channels, 5+ channels, other depths).
cv::Mat ToGray8(const cv::Mat& image, std::string* error);
// The same, converting into `buffer` (reused from call to call: no allocation once it has the
// frame's size); the result is `image` itself when that is 8-bit gray already, or `buffer`.
cv::Mat ToGray8(const cv::Mat& image, cv::Mat& buffer, std::string* error);

// Step 1: histogram equalisation and median filter (each as the options ask), then the
// optional Gaussian smoothing.
cv::Mat Preprocess(const cv::Mat& gray8, const VpOptions& options);
// The same into two buffers kept by the caller (which must not share `gray8`'s pixels): the
// result is `gray8` when no step is on, else one of the buffers. The Gaussian's kernel spans
// +-2 sigma (5 taps at sigma 1; OpenCV's own choice, +-3 sigma, is twice the time for weights
// under 1.1 %).
const cv::Mat& Preprocess(const cv::Mat& gray8, const VpOptions& options, cv::Mat& a, cv::Mat& b);
// The same with the Gaussian's scratch rows kept by the caller too (GaussianBlur8: OpenCV's
// pixels, faster): no allocation once the buffers have the frame's size.
const cv::Mat& Preprocess(const cv::Mat& gray8, const VpOptions& options, cv::Mat& a, cv::Mat& b,
                          std::vector<std::uint16_t>& blur_rows);

// Step 2: high = canny_high_per_mean x mean intensity, low = canny_low_per_high x high.
struct CannyThresholds {
  double low = 0.0;
  double high = 0.0;
};
CannyThresholds AdaptiveCannyThresholds(const cv::Mat& preprocessed, const VpOptions& options);

// Step 3: the standard Hough transform of an edge map; lines strongest first, with their votes
// as strength. At most `limit` lines are returned (all when limit <= 0).
std::vector<ImageLine> HoughLinesStrongestFirst(const cv::Mat& edges, const VpOptions& options,
                                                int limit);

// Step 4: marks lines near vertical / horizontal (LineUse) and returns how many stay kKept.
int RejectByAngle(std::vector<ImageLine>& lines, const VpOptions& options);

// Step 5: RANSAC sample count N = log(1 - p) / log(1 - (1 - eps)^2) for samples of two lines,
// rounded up, at least 1, and capped at `cap`.
int RansacIterations(double success_probability, double outlier_ratio, int cap);

// Step 5: the paper's inlier test, |x cos t + y sin t - rho| < t with t^2 = 3.84 sigma^2.
bool IsInlier(const ImageLine& line, cv::Point2d vp, double sigma_px);

// Steps 5-6: RANSAC over pairs of the lines `candidates` (indices into `lines`): intersect a
// random pair (from a generator seeded with options.seed), skip it unless it lies in `region`,
// count the lines passing within t of it, keep the best; stop when the count reaches
// consensus_fraction of the lines, or after the adaptive number of samples, re-estimated from
// the best consensus so far.
struct PairRansacResult {
  std::optional<cv::Point2d> vp;  // Best intersection, if any pair met inside the region.
  int inliers = 0;                // Lines consistent with it.
  int iterations = 0;             // Pairs sampled.
  int needed = 0;                 // The adaptive N when the loop ended.
  bool any_candidate = false;     // Some pair met inside the region.
};
PairRansacResult PairRansac(const std::vector<ImageLine>& lines, const std::vector<int>& candidates,
                            cv::Rect2d region, const VpOptions& options);

// Step 6: the rectangle (in the processed image) a vanishing point may lie in. Outdoors the
// paper's rule for Paper(); the robust method lets the point rise to band_top (see the .cpp).
cv::Rect2d CandidateRegion(cv::Size image_size, const VpOptions& options);

// Step 7: the point minimising the summed squared (weighted) distances to the lines, from the
// SVD of the stacked homogeneous line vectors [cos t, sin t, -rho]. Weights default to 1.
// nullopt for fewer than two lines or a solution at infinity (all lines parallel).
std::optional<cv::Point2d> LeastSquaresVp(const std::vector<ImageLine>& lines,
                                          const std::vector<double>& weights = {});

// Step 8: the median of the vanishing points of the last `window` frames. A frame without a
// vanishing point takes its place in the window but adds no point, so a run of failures ages
// the estimate out instead of freezing it.
class TemporalMedian {
 public:
  explicit TemporalMedian(int window) : window_(window < 1 ? 1 : window) {}
  // Adds this frame's result and returns the median over the window (nullopt if it is empty
  // of points).
  std::optional<cv::Point2d> Add(std::optional<cv::Point2d> vp);
  void Reset() { frames_.clear(); }
  int points() const;

 private:
  int window_;
  std::deque<std::optional<cv::Point2d>> frames_;
};

// Step 9: the VP's x against the principal point, 0 = far left, 255 = far right; the principal
// point maps to 127.5 (rounded to 128). Points beyond the image saturate.
int Deviation(double vp_x, double principal_x, int image_width);

// Which of 12 sectors of 30 degrees, counter-clockwise from +x, the direction (x, y) lies in,
// as min(11, floor((atan2(0 - y, 0 - x) + pi) / 30 deg)) puts it (so +x itself is sector 11),
// without the arc tangent (it was 3.5 % of the robust estimator's time, in the
// consensus's score); a direction within rounding of an edge may fall on its other side.
// Not for (0, 0).
inline int DirectionSector12(double x, double y) {
  constexpr double kTan30 = 0.57735026918962576, kTan60 = 1.7320508075688772;
  int quarter = 0;  // Turned by quarters into x > 0, y >= 0.
  if (y == 0 && x > 0) return 11;
  if (x <= 0 && y > 0) {
    quarter = 1;
    std::swap(x, y);
    y = -y;
  } else if (x < 0 && y <= 0) {
    quarter = 2;
    x = -x;
    y = -y;
  } else if (x >= 0 && y < 0) {
    quarter = 3;
    std::swap(x, y);
    x = -x;
  }
  const int third = y < x * kTan30 ? 0 : y < x * kTan60 ? 1 : 2;
  return 3 * quarter + third;
}

}  // namespace idog::nav
