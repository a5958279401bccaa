#include "nav_core/vision/image_line.hpp"

#include <numbers>
#include <algorithm>
#include <cmath>
#include <vector>

namespace idog::nav {
namespace {
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
}  // namespace

ImageLine ImageLine::FromSegment(cv::Point2d a, cv::Point2d b) {
  ImageLine line;
  line.p0 = a;
  line.p1 = b;
  line.is_segment = true;
  const cv::Point2d d = b - a;
  // The length as a square root, not std::hypot (whose care for overflow no pixel coordinate
  // needs, and which was 1.6 % of the robust estimator's time); the normal's cosine
  // and sine from the direction itself rather than from its angle.
  const double length = std::sqrt(d.x * d.x + d.y * d.y);
  line.strength = length;
  // The normal is the direction turned by +90 degrees; fold theta into [0, pi).
  double theta = std::atan2(d.x, -d.y);
  double rho =
      length > 0 ? (a.y * d.x - a.x * d.y) / length : a.x * std::cos(theta) + a.y * std::sin(theta);
  if (theta < 0) {
    theta += std::numbers::pi;
    rho = -rho;
  }
  if (theta >= std::numbers::pi) {
    theta -= std::numbers::pi;
    rho = -rho;
  }
  line.theta_rad = theta;
  line.rho_px = rho;
  return line;
}

ImageLine ImageLine::FromHough(double rho_px, double theta_rad, int width, int height) {
  ImageLine line;
  line.rho_px = rho_px;
  line.theta_rad = theta_rad;
  // Clip x cos t + y sin t = rho to the image rectangle for drawing.
  const double c = std::cos(theta_rad), s = std::sin(theta_rad);
  std::vector<cv::Point2d> hits;
  const double w = width, h = height;
  if (std::abs(s) > 1e-9) {
    for (double x : {0.0, w}) {
      const double y = (rho_px - x * c) / s;
      if (y >= 0 && y <= h) hits.emplace_back(x, y);
    }
  }
  if (std::abs(c) > 1e-9) {
    for (double y : {0.0, h}) {
      const double x = (rho_px - y * s) / c;
      if (x >= 0 && x <= w) hits.emplace_back(x, y);
    }
  }
  if (hits.size() >= 2) {
    auto [lo, hi] = std::minmax_element(hits.begin(), hits.end(), [](auto& p, auto& q) {
      return p.x < q.x || (p.x == q.x && p.y < q.y);
    });
    line.p0 = *lo;
    line.p1 = *hi;
  } else {
    line.p0 = line.p1 = cv::Point2d(rho_px * c, rho_px * s);
  }
  return line;
}

double ImageLine::SignedDistance(cv::Point2d p) const {
  return p.x * std::cos(theta_rad) + p.y * std::sin(theta_rad) - rho_px;
}

double ImageLine::DirectionDeg() const {
  double d = theta_rad * kRadToDeg + 90.0;
  if (d >= 180.0) d -= 180.0;
  return d;
}

double ImageLine::LengthPx() const {
  const double dx = p1.x - p0.x, dy = p1.y - p0.y;
  return std::sqrt(dx * dx + dy * dy);
}

std::optional<cv::Point2d> Intersect(const ImageLine& a, const ImageLine& b) {
  return Intersect(LineNormal{std::cos(a.theta_rad), std::sin(a.theta_rad), a.rho_px},
                   LineNormal{std::cos(b.theta_rad), std::sin(b.theta_rad), b.rho_px});
}

double AngleFromHorizontalDeg(const ImageLine& line) {
  const double d = line.DirectionDeg();
  return std::min(d, 180.0 - d);
}

double AngleFromVerticalDeg(const ImageLine& line) { return std::abs(line.DirectionDeg() - 90.0); }

}  // namespace idog::nav
