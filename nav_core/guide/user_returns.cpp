#include "nav_core/guide/user_returns.hpp"

#include <algorithm>
#include <cmath>

namespace idog::nav {
namespace {

// A person at a handle: turned about their hand, across; a step behind their place, along;
// and a short step ahead.
constexpr double kPlayAcrossM = 0.10;
constexpr double kPlayBackM = 0.30;
constexpr double kPlayAheadM = 0.10;

double SegmentDistance(cv::Point2d p, cv::Point2d a, cv::Point2d b) {
  const cv::Point2d ab = b - a;
  const double len2 = ab.dot(ab);
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  const cv::Point2d q = a + ab * t;
  return std::hypot(p.x - q.x, p.y - q.y);
}

}  // namespace

UserZone ZoneOfUser(const PassingOptions& o, double robot_radius_m, bool behind) {
  UserZone z;
  const double r = o.user_width_m / 2;
  z.beside_m = {-o.user_behind_m, o.user_side * o.user_beside_m};
  z.radius_m = r + kPlayAcrossM;
  z.back_m = kPlayBackM;
  z.front_m = r + kPlayAheadM;
  z.behind = behind;
  // Following: their body from the robot's back to a step beyond their own width.
  z.behind_radius_m = robot_radius_m + 2 * r + kPlayBackM;
  return z;
}

bool InUserZone(const UserZone& zone, cv::Point2d p) {
  if (p.x > zone.beside_m.x + zone.front_m) return false;
  const cv::Point2d back = zone.beside_m - cv::Point2d(zone.back_m, 0);
  if (SegmentDistance(p, back, zone.beside_m) <= zone.radius_m) return true;
  return zone.behind && p.x <= zone.behind_x_m && std::hypot(p.x, p.y) <= zone.behind_radius_m;
}

std::vector<bool> UserReturns(const std::vector<cv::Point2d>& points, const UserZone& zone,
                              double gap_m) {
  std::vector<bool> user(points.size(), false);
  std::size_t begin = 0;
  while (begin < points.size()) {
    // One run of neighbouring returns: [begin, end).
    std::size_t end = begin + 1;
    while (end < points.size()) {
      const cv::Point2d d = points[end] - points[end - 1];
      if (std::hypot(d.x, d.y) > gap_m) break;
      ++end;
    }
    bool all_in = true;
    for (std::size_t i = begin; i < end && all_in; ++i) all_in = InUserZone(zone, points[i]);
    if (all_in) std::fill(user.begin() + static_cast<std::ptrdiff_t>(begin),
                          user.begin() + static_cast<std::ptrdiff_t>(end), true);
    begin = end;
  }
  return user;
}

std::vector<cv::Point2d> WithoutTheUser(const std::vector<cv::Point2d>& points,
                                        const UserZone& zone) {
  const std::vector<bool> user = UserReturns(points, zone);
  std::vector<cv::Point2d> kept;
  kept.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!user[i]) kept.push_back(points[i]);
  return kept;
}

}  // namespace idog::nav
