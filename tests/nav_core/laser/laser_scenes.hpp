// The laser scenes the way-past tests are made of (issue 12): a straight corridor's walls
// and discs (boxes, people, a barrier's posts) as a laser sees them, and the camera's
// deviation for a corridor at a yaw. Header-only, for the tests in this folder.
#pragma once

#include <numbers>
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <opencv2/core/types.hpp>

namespace idog::nav::scenes {

// What a laser at `robot` (x along the corridor, y across, turned `yaw` from +x) sees of walls at
// y = +-half_width and of discs (centre, radius): one return every 0.5 degree, the nearest.
struct Disc {
  cv::Point2d centre;
  double radius;
};
// The nearest of `best` and where the beam from `from` along unit `d` meets a disc.
inline double NearestDisc(cv::Point2d from, cv::Point2d d, const std::vector<Disc>& discs,
                          double best) {
  for (const Disc& c : discs) {
    const cv::Point2d o = from - c.centre;
    const double b = o.dot(d), cc = o.dot(o) - c.radius * c.radius;
    const double disc = b * b - cc;
    if (disc < 0) continue;
    const double t = -b - std::sqrt(disc);
    if (t > 0) best = std::min(best, t);
  }
  return best;
}

// The deviation a camera gives for a corridor running `yaw` to the robot's right (60 degree
// field of view); none beyond it.
inline std::optional<int> DeviationFor(double yaw) {
  const double t30 = std::tan(std::numbers::pi / 6);
  if (std::abs(yaw) >= std::numbers::pi / 6) return std::nullopt;
  return static_cast<int>(std::lround(std::clamp(127.5 + 127.5 * std::tan(yaw) / t30, 0.0, 255.0)));
}

inline std::vector<cv::Point2d> Scan(double half_width, const std::vector<Disc>& discs,
                                     cv::Point2d robot = {0, 0}, double yaw = 0) {
  std::vector<cv::Point2d> points;
  for (double a = -120; a <= 120; a += 0.5) {
    const double ar = a * std::numbers::pi / 180;
    const cv::Point2d d(std::cos(yaw + ar), std::sin(yaw + ar));
    double best = 5.6;
    if (d.y > 1e-9) best = std::min(best, (half_width - robot.y) / d.y);
    if (d.y < -1e-9) best = std::min(best, (-half_width - robot.y) / d.y);
    best = NearestDisc(robot, d, discs, best);
    // In the robot's frame.
    if (best < 5.6) points.push_back(cv::Point2d(std::cos(ar), std::sin(ar)) * best);
  }
  return points;
}

// A barrier across a 2.6 m corridor 3 m ahead with one gap in it, its edges at y = -0.24 and
// 0.64: 0.88 m, less than the robot's 0.34 m and the pass clearance both sides (0.94 m), more
// than with the narrow clearance (0.84 m).
inline std::vector<Disc> BarrierWithAGap() {
  std::vector<Disc> barrier;
  for (double y = -1.25; y <= -0.29; y += 0.08) barrier.push_back({{3.0, y}, 0.06});
  for (double y = 0.70; y <= 1.25; y += 0.08) barrier.push_back({{3.0, y}, 0.06});
  return barrier;
}

}  // namespace idog::nav::scenes
