// Lines in image pixel coordinates (origin top-left, x right, y down) and the geometry the
// vanishing-point estimator needs: normal form, intersection, point-to-line distance, the
// angle at which a segment points at a point.
#pragma once

#include <cmath>
#include <optional>
#include <vector>

#include <opencv2/core/types.hpp>

namespace idog::nav {

// Why a detected line was not used.
enum class LineUse {
  kKept,            // Used by the estimator.
  kNearVertical,    // Within reject_vertical_deg of vertical (step 4).
  kNearHorizontal,  // Within reject_horizontal_deg of horizontal (step 4).
};

// A line x cos(theta) + y sin(theta) = rho, with theta in [0, pi), as Hough gives it; for a
// segment also its end points. `strength` is Hough votes or segment length in px.
struct ImageLine {
  double rho_px = 0.0;
  double theta_rad = 0.0;
  cv::Point2d p0, p1;       // End points (segments) or the line clipped to the image (Hough).
  bool is_segment = false;  // True when p0, p1 are a real measured extent.
  double strength = 0.0;
  LineUse use = LineUse::kKept;
  bool inlier = false;  // Supports the reported vanishing point.

  // The line through two points, as a segment.
  static ImageLine FromSegment(cv::Point2d a, cv::Point2d b);
  // A Hough line (rho, theta), clipped to a width x height image for drawing.
  static ImageLine FromHough(double rho_px, double theta_rad, int width, int height);

  // Signed distance of p from the line, px.
  double SignedDistance(cv::Point2d p) const;
  // Direction of the line as an angle from the image x axis, in [0, 180) degrees.
  double DirectionDeg() const;
  double LengthPx() const;
  cv::Point2d Midpoint() const { return (p0 + p1) * 0.5; }
};

// Intersection of two lines; nullopt when they are parallel (within ~0.01 degrees).
std::optional<cv::Point2d> Intersect(const ImageLine& a, const ImageLine& b);
// The same from the lines' normals (cos theta, sin theta) and rho, worked out beforehand: the
// same arithmetic, so the same point.
struct LineNormal {
  double c, s, rho;
};
inline std::optional<cv::Point2d> Intersect(const LineNormal& a, const LineNormal& b) {
  const double det = a.c * b.s - b.c * a.s;  // sin of the angle between the lines.
  if (std::abs(det) < 2e-4) return std::nullopt;
  return cv::Point2d((a.rho * b.s - b.rho * a.s) / det, (a.c * b.rho - b.c * a.rho) / det);
}

// Smallest angle, degrees in [0, 90], between a line direction and the horizontal / vertical.
double AngleFromHorizontalDeg(const ImageLine& line);
double AngleFromVerticalDeg(const ImageLine& line);

}  // namespace idog::nav
