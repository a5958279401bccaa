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

// A place drawn as wall segments (a side corridor's mouth, a niche, boxes as their four sides),
// and what a URG-04LX 0.1 m ahead of the robot's centre sees of it from a pose (x, y, yaw in the
// drawing's frame): 240 degrees in steps of 360/1024 degrees, to 5.6 m, in the robot's frame.
struct Segment {
  cv::Point2d a, b;
};

inline std::vector<Segment> BoxSides(double x, double y, double sx, double sy) {
  const cv::Point2d p0(x - sx / 2, y - sy / 2), p1(x + sx / 2, y - sy / 2),
      p2(x + sx / 2, y + sy / 2), p3(x - sx / 2, y + sy / 2);
  return {{p0, p1}, {p1, p2}, {p2, p3}, {p3, p0}};
}

inline double DistanceToSegments(cv::Point2d p, const std::vector<Segment>& world) {
  double best = 1e9;
  for (const Segment& s : world) {
    const cv::Point2d d = s.b - s.a;
    const double t = std::clamp((p - s.a).dot(d) / d.dot(d), 0.0, 1.0);
    const cv::Point2d q = s.a + d * t;
    best = std::min(best, std::hypot(p.x - q.x, p.y - q.y));
  }
  return best;
}

inline std::vector<cv::Point2d> ScanSegments(const std::vector<Segment>& world, cv::Point2d robot,
                                             double yaw) {
  std::vector<cv::Point2d> returns;
  const double c = std::cos(yaw), s = std::sin(yaw);
  const cv::Point2d o = robot + cv::Point2d(0.10 * c, 0.10 * s);
  for (int k = 0; k < 682; ++k) {
    const double a = yaw + (k - 341) * 2 * std::numbers::pi / 1024;
    const cv::Point2d d(std::cos(a), std::sin(a));
    double best = 5.6;
    for (const Segment& w : world) {
      const cv::Point2d e = w.b - w.a, v = w.a - o;
      const double den = d.x * e.y - d.y * e.x;
      if (std::abs(den) < 1e-12) continue;
      const double t = (v.x * e.y - v.y * e.x) / den, u = (v.x * d.y - v.y * d.x) / den;
      if (t > 0.02 && u >= 0 && u <= 1) best = std::min(best, t);
    }
    if (best >= 5.6) continue;
    const cv::Point2d hit = o + d * best - robot;  // Drawing frame, from the robot's centre.
    returns.push_back({c * hit.x + s * hit.y, -s * hit.x + c * hit.y});
  }
  return returns;
}

}  // namespace idog::nav::scenes
