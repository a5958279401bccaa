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

std::optional<double> Obstacle::RayEntry(cv::Point2d c, cv::Point2d o, cv::Point2d d) const {
  if (shape == Shape::kCylinder) {
    const double fx = o.x - c.x, fy = o.y - c.y;
    const double a = d.x * d.x + d.y * d.y, b = 2 * (fx * d.x + fy * d.y),
                 cc = fx * fx + fy * fy - radius_m * radius_m;
    const double disc = b * b - 4 * a * cc;
    if (disc < 0 || a < 1e-12) return std::nullopt;
    const double t = (-b - std::sqrt(disc)) / (2 * a);
    return t > 0 ? std::optional<double>(t) : std::nullopt;
  }
  // Slab test against the box.
  double t0 = 0, t1 = 1e9;
  const double lo[2] = {c.x - size_m.x / 2, c.y - size_m.y / 2},
               hi[2] = {c.x + size_m.x / 2, c.y + size_m.y / 2};
  const double org[2] = {o.x, o.y}, dir[2] = {d.x, d.y};
  for (int i = 0; i < 2; ++i) {
    if (std::abs(dir[i]) < 1e-12) {
      if (org[i] < lo[i] || org[i] > hi[i]) return std::nullopt;
      continue;
    }
    double ta = (lo[i] - org[i]) / dir[i], tb = (hi[i] - org[i]) / dir[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::nullopt;
  }
  return t0 > 0 ? std::optional<double>(t0) : std::nullopt;
}

double Obstacle::BoundingRadius() const {
  return shape == Shape::kCylinder ? radius_m : std::hypot(size_m.x, size_m.y) / 2;
}

std::vector<VisibleObstacle> World::ObstaclesNear(cv::Point2d p, double range_m, double t_s,
                                                  std::optional<cv::Point2d> facing) const {
  std::vector<VisibleObstacle> out;
  for (const Obstacle& o : obstacles) {
    const cv::Point2d c = o.CentreAt(t_s);
    const double r = o.BoundingRadius();
    const cv::Point2d d = c - p;
    if (std::hypot(d.x, d.y) - r > range_m) continue;
    if (facing && d.dot(*facing) < -r * std::hypot(facing->x, facing->y)) continue;
    out.push_back({&o, c});
  }
  return out;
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

void World::Yield(cv::Point2d p, double radius_m, double t_s, double dt_s, double gap_m) {
  for (Obstacle& o : obstacles) {
    if (!o.yields || !o.Moves() || t_s < o.walks_after_s) continue;
    const cv::Point2d c = o.CentreAt(t_s);
    const double reach = radius_m + o.BoundingRadius() + gap_m;
    const double now = std::hypot(c.x - p.x, c.y - p.y);
    bool held = false;
    for (double s = 0.1; s <= 1.0 + 1e-9 && !held; s += 0.1) {
      const cv::Point2d q = c + o.velocity_mps * s;
      const double d = std::hypot(q.x - p.x, q.y - p.y);
      held = d < reach && d < now;
    }
    if (!held) {
      o.waiting_s = 0;
      continue;
    }
    o.held_s += dt_s;
    o.waiting_s += dt_s;
    if (o.waiting_s > 2.0) {
      const double away = c.y >= p.y ? 1.0 : -1.0;
      if (kind == WorldKind::kMap) {
        // Across their way, as far as the floor plan lets them.
        const cv::Point2d q(c.x, c.y + away * 0.4 * dt_s);
        if (map && map->WallDistance(q) > o.BoundingRadius() + 0.05) o.aside_m += q.y - c.y;
        continue;
      }
      const double room = SideWallY() - o.BoundingRadius() - 0.05;
      const double y = std::clamp(c.y + away * 0.4 * dt_s, -room, room);
      o.aside_m += y - c.y;
    }
  }
}

double World::WallClearance(cv::Point2d p, double radius_m) const {
  if (kind == WorldKind::kMap) return (map ? map->WallDistance(p) : 1e9) - radius_m;
  const double side = SideWallY();
  return std::min(side - p.y, side + p.y) - radius_m;
}

double World::Clearance(cv::Point2d p, double radius_m, double t_s, bool obstacles_only) const {
  double best = 1e9;
  if (!obstacles_only) best = WallClearance(p, radius_m);
  for (const Obstacle& o : obstacles) best = std::min(best, o.SurfaceDistance(p, t_s) - radius_m);
  return best;
}

}  // namespace idog::devices::sim
