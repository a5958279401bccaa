#include "nav_core/vision/vp_stages.hpp"
#include "nav_core/common/geometry.hpp"

#include <numbers>
#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include "nav_core/vision/kernels/gaussian_blur.hpp"

namespace idog::nav {
namespace {
}  // namespace

cv::Mat ToGray8(const cv::Mat& image, std::string* error) {
  cv::Mat buffer;
  return ToGray8(image, buffer, error);
}

cv::Mat ToGray8(const cv::Mat& image, cv::Mat& buffer, std::string* error) {
  if (image.empty()) {
    if (error) *error = "the image is empty";
    return {};
  }
  cv::Mat depth8;
  switch (image.depth()) {
    case CV_8U:
      depth8 = image;
      break;
    case CV_16U:
      image.convertTo(depth8, CV_8U, 1.0 / 257.0);
      break;
    case CV_32F:
    case CV_64F:
      image.convertTo(depth8, CV_8U, 255.0);
      break;
    default:
      if (error) *error = "unsupported pixel depth (expected 8-bit, 16-bit or float)";
      return {};
  }
  switch (depth8.channels()) {
    case 1:
      return depth8;
    case 3:
      cv::cvtColor(depth8, buffer, cv::COLOR_BGR2GRAY);
      return buffer;
    case 4:
      cv::cvtColor(depth8, buffer, cv::COLOR_BGRA2GRAY);
      return buffer;
    default:
      if (error) {
        *error = "unsupported channel count " + std::to_string(depth8.channels()) +
                 " (expected gray, BGR or BGRA)";
      }
      return {};
  }
}

cv::Mat Preprocess(const cv::Mat& gray8, const VpOptions& options) {
  cv::Mat a, b;
  return Preprocess(gray8, options, a, b);
}

const cv::Mat& Preprocess(const cv::Mat& gray8, const VpOptions& options, cv::Mat& a, cv::Mat& b) {
  std::vector<std::uint16_t> blur_rows;
  return Preprocess(gray8, options, a, b, blur_rows);
}

const cv::Mat& Preprocess(const cv::Mat& gray8, const VpOptions& options, cv::Mat& a, cv::Mat& b,
                          std::vector<std::uint16_t>& blur_rows) {
  // Each step reads the last one's result and writes the other buffer.
  const cv::Mat* in = &gray8;
  cv::Mat* out = &a;
  const auto next = [&] {
    in = out;
    out = out == &a ? &b : &a;
  };
  if (options.equalize_histogram) {
    cv::equalizeHist(*in, *out);
    next();
  }
  if (options.median_kernel_px > 1) {
    cv::medianBlur(*in, *out, options.median_kernel_px);
    next();
  }
  if (options.gaussian_sigma_px > 0.0) {
    const int k = 2 * static_cast<int>(std::ceil(2.0 * options.gaussian_sigma_px)) + 1;
    GaussianBlur8(*in, *out, k, options.gaussian_sigma_px, blur_rows);
    next();
  }
  return *in;
}

CannyThresholds AdaptiveCannyThresholds(const cv::Mat& preprocessed, const VpOptions& options) {
  const double mean = cv::mean(preprocessed)[0];
  CannyThresholds t;
  t.high = options.canny_high_per_mean * mean;
  t.low = options.canny_low_per_high * t.high;
  return t;
}

std::vector<ImageLine> HoughLinesStrongestFirst(const cv::Mat& edges, const VpOptions& options,
                                                int limit) {
  // OpenCV's HoughLines returns its lines sorted by accumulator votes, strongest first; the
  // three-channel output carries the votes themselves.
  std::vector<cv::Vec3f> found;
  cv::HoughLines(edges, found, options.hough_rho_px, DegToRad(options.hough_theta_deg),
                 options.hough_min_votes);
  std::vector<ImageLine> lines;
  const std::size_t n = limit > 0
                            ? std::min<std::size_t>(found.size(), static_cast<std::size_t>(limit))
                            : found.size();
  lines.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    double rho = found[i][0], theta = found[i][1];
    if (theta >= std::numbers::pi) {
      theta -= std::numbers::pi;
      rho = -rho;
    }
    ImageLine line = ImageLine::FromHough(rho, theta, edges.cols, edges.rows);
    line.strength = found[i][2];
    lines.push_back(line);
  }
  return lines;
}

int RejectByAngle(std::vector<ImageLine>& lines, const VpOptions& options) {
  int kept = 0;
  for (ImageLine& line : lines) {
    if (line.use != LineUse::kKept) continue;
    if (AngleFromVerticalDeg(line) < options.reject_vertical_deg) {
      line.use = LineUse::kNearVertical;
    } else if (AngleFromHorizontalDeg(line) < options.reject_horizontal_deg) {
      line.use = LineUse::kNearHorizontal;
    } else {
      ++kept;
    }
  }
  return kept;
}

int RansacIterations(double success_probability, double outlier_ratio, int cap) {
  const double inlier = 1.0 - std::clamp(outlier_ratio, 0.0, 1.0);
  const double good_sample = inlier * inlier;  // Both lines of the pair are inliers.
  if (good_sample >= 1.0) return 1;
  if (good_sample <= 0.0) return cap;
  const double n = std::log(1.0 - success_probability) / std::log(1.0 - good_sample);
  if (!std::isfinite(n) || n >= cap) return cap;
  return std::max(1, static_cast<int>(std::ceil(n)));
}

bool IsInlier(const ImageLine& line, cv::Point2d vp, double sigma_px) {
  const double d = line.SignedDistance(vp);
  return d * d < 3.84 * sigma_px * sigma_px;
}

PairRansacResult PairRansac(const std::vector<ImageLine>& lines, const std::vector<int>& candidates,
                            cv::Rect2d region, const VpOptions& options) {
  PairRansacResult result;
  const int k = static_cast<int>(candidates.size());
  if (k < 2) return result;
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<int> pick(0, k - 1);
  int needed = RansacIterations(options.success_probability, options.initial_outlier_ratio,
                                options.max_ransac_iterations);
  int it = 0;
  while (it < needed) {
    ++it;
    const int a = pick(rng);
    int b = pick(rng);
    while (b == a) b = pick(rng);
    const auto p = Intersect(lines[candidates[a]], lines[candidates[b]]);
    // Step 6: only intersections inside the candidate region count.
    if (!p || !region.contains(*p)) continue;
    result.any_candidate = true;
    int count = 0;
    for (int i : candidates) count += IsInlier(lines[i], *p, options.sigma_px) ? 1 : 0;
    if (count > result.inliers) {
      result.inliers = count;
      result.vp = p;
      const double eps = 1.0 - static_cast<double>(count) / k;
      needed = std::min(needed, RansacIterations(options.success_probability, eps,
                                                 options.max_ransac_iterations));
    }
    if (count >= options.consensus_fraction * k) break;
  }
  result.iterations = it;
  result.needed = needed;
  return result;
}

cv::Rect2d CandidateRegion(cv::Size image_size, const VpOptions& options) {
  const double w = image_size.width, h = image_size.height;
  if (options.scene == VpScene::kOutdoor) {
    if (options.method == VpMethod::kPaper) {
      // The processed image is the lower half; the VP must lie in that half's upper half.
      return {0.0, h * 0.5, w, h * 0.25};
    }
    // The robust method keeps the lower bound but lets the point rise to band_top: the paper's
    // rule assumes a level camera, whose horizon is the image's middle row; a camera tilted
    // down (the simulator's 3 degrees, a handle's mast leaning forward) sees the horizon, and
    // a straight road's vanishing point on it, above the middle, where the lines of the lower
    // half still meet.
    return {0.0, h * options.band_top_fraction, w, h * (0.75 - options.band_top_fraction)};
  }
  return {0.0, h * options.band_top_fraction, w,
          h * (options.band_bottom_fraction - options.band_top_fraction)};
}

std::optional<cv::Point2d> LeastSquaresVp(const std::vector<ImageLine>& lines,
                                          const std::vector<double>& weights) {
  if (lines.size() < 2) return std::nullopt;
  // Rows [cos t, sin t, -rho] . [x, y, 1] = signed distance; the right singular vector of the
  // smallest singular value is the homogeneous least-squares point (paper 3.2, step 7).
  Eigen::MatrixX3d a(static_cast<Eigen::Index>(lines.size()), 3);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const double w = weights.empty() ? 1.0 : std::sqrt(std::max(0.0, weights[i]));
    const auto r = static_cast<Eigen::Index>(i);
    a(r, 0) = w * std::cos(lines[i].theta_rad);
    a(r, 1) = w * std::sin(lines[i].theta_rad);
    a(r, 2) = -w * lines[i].rho_px;
  }
  // Pixel coordinates reach ~1e3 while the normals are ~1: scale the last column so the
  // homogeneous solution is well conditioned, then undo the scale.
  constexpr double kScale = 1000.0;
  a.col(2) /= kScale;
  Eigen::JacobiSVD<Eigen::MatrixX3d> svd(a, Eigen::ComputeFullV);
  const Eigen::Vector3d v = svd.matrixV().col(2);
  const double z = v(2) / kScale;
  if (std::abs(z) < 1e-12 * std::max(std::abs(v(0)), std::abs(v(1)))) return std::nullopt;
  const cv::Point2d p(v(0) / z, v(1) / z);
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return std::nullopt;
  return p;
}

std::optional<cv::Point2d> TemporalMedian::Add(std::optional<cv::Point2d> vp) {
  frames_.push_back(vp);
  while (static_cast<int>(frames_.size()) > window_) frames_.pop_front();
  std::vector<double> xs, ys;
  for (const auto& f : frames_) {
    if (!f) continue;
    xs.push_back(f->x);
    ys.push_back(f->y);
  }
  if (xs.empty()) return std::nullopt;
  auto median = [](std::vector<double>& v) {
    std::sort(v.begin(), v.end());
    const std::size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
  };
  return cv::Point2d(median(xs), median(ys));
}

int TemporalMedian::points() const {
  return static_cast<int>(
      std::count_if(frames_.begin(), frames_.end(), [](const auto& f) { return f.has_value(); }));
}

int Deviation(double vp_x, double principal_x, int image_width) {
  const double w = image_width;
  const double cx = std::clamp(principal_x, 1.0, w - 1.0);
  // Piecewise linear so that the principal point is the middle even when it is off centre.
  const double d = vp_x < cx ? 127.5 * vp_x / cx : 127.5 + 127.5 * (vp_x - cx) / (w - cx);
  return static_cast<int>(std::lround(std::clamp(d, 0.0, 255.0)));
}

}  // namespace idog::nav
