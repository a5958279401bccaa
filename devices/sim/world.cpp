#include "devices/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace idog::devices::sim {

double Obstacle::SurfaceDistance(cv::Point2d p, double t_s) const {
  const cv::Point2d c = CentreAt(t_s);
  if (shape == Shape::kCylinder) return std::hypot(p.x - c.x, p.y - c.y) - radius_m;
  const double dx = std::abs(p.x - c.x) - size_m.x / 2, dy = std::abs(p.y - c.y) - size_m.y / 2;
  if (dx <= 0 && dy <= 0) return std::max(dx, dy);
  return std::hypot(std::max(dx, 0.0), std::max(dy, 0.0));
}

void World::Build() {
  doors.clear();
  if (kind != WorldKind::kCorridor) return;
  std::mt19937_64 rng(texture_seed);
  std::uniform_real_distribution<double> gap(3.0, 7.0);
  for (bool left : {true, false}) {
    for (double x = gap(rng) * 0.5; x < length_m - 1.0; x += gap(rng)) {
      doors.push_back({x, 0.9, left});
    }
  }
}

double World::Clearance(cv::Point2d p, double radius_m, double t_s, bool obstacles_only) const {
  double best = 1e9;
  if (!obstacles_only) {
    const double side = SideWallY();
    best = std::min(side - p.y, side + p.y) - radius_m;
  }
  for (const Obstacle& o : obstacles) best = std::min(best, o.SurfaceDistance(p, t_s) - radius_m);
  return best;
}

}  // namespace idog::devices::sim
