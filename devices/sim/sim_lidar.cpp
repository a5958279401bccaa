#include "devices/sim/sim_lidar.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace idog::devices::sim {

nav::LaserScan SimLidar::Scan(const World& w, const RobotPose& pose, double t_s) {
  nav::LaserScan scan;
  scan.geometry = model_.geometry;
  scan.ranges_mm.assign(static_cast<std::size_t>(model_.beams), model_.no_return_code);
  scan.stamp = std::chrono::nanoseconds(static_cast<std::int64_t>(t_s * 1e9));
  const double cyaw = std::cos(pose.yaw_rad), syaw = std::sin(pose.yaw_rad);
  const double ox = pose.x_m + model_.mount.x_m * cyaw - model_.mount.y_m * syaw;
  const double oy = pose.y_m + model_.mount.x_m * syaw + model_.mount.y_m * cyaw;
  const double side = w.SideWallY();
  const bool corridor = w.kind == WorldKind::kCorridor;
  std::normal_distribution<double> noise(0.0, model_.noise_mm);
  const double max_m = model_.geometry.max_range_mm / 1000.0;
  const std::vector<VisibleObstacle> near = w.ObstaclesNear({ox, oy}, max_m, t_s);
  // The user at the handle, an upright cylinder as any other.
  Obstacle user_body;
  if (w.user) user_body.radius_m = w.user->radius_m;

  for (int i = 0; i < model_.beams; ++i) {
    const double a = pose.yaw_rad + model_.mount.yaw_rad + model_.geometry.BeamAngleRad(i);
    const double dx = std::cos(a), dy = std::sin(a);
    double best = 1e9;
    if (w.kind == WorldKind::kMap) {
      if (w.map) {
        if (const auto hit = w.map->Cast({ox, oy}, {dx, dy}, max_m)) best = hit->t;
      }
    } else if (std::abs(dy) > 1e-9) {
      const double t = ((dy > 0 ? side : -side) - oy) / dy;
      if (t > 0) best = std::min(best, t);
    }
    if (corridor && std::abs(dx) > 1e-9) {
      const double t = ((dx > 0 ? w.length_m : -2.0) - ox) / dx;
      if (t > 0) best = std::min(best, t);
    }
    if (w.user) {
      if (const auto t = user_body.RayEntry(w.user->centre_m, {ox, oy}, {dx, dy})) {
        best = std::min(best, *t);
      }
    }
    for (const VisibleObstacle& v : near) {
      if (const auto t = v.obstacle->RayEntry(v.centre_m, {ox, oy}, {dx, dy})) {
        best = std::min(best, *t);
      }
    }
    if (best > max_m) continue;  // No return: the error code stays.
    const double mm = best * 1000.0 + noise(rng_);
    scan.ranges_mm[static_cast<std::size_t>(i)] =
        static_cast<std::uint16_t>(std::clamp(std::lround(mm), 20L, 5600L));
  }
  return scan;
}

}  // namespace idog::devices::sim
