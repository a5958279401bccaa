#include "devices/sim/random_world.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace idog::devices::sim {
namespace {

// Uniform draws from the generator's own bits, the same on every standard library.
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ull + 0x1234567ull) {}
  double Unit() {  // [0, 1)
    return static_cast<double>(Next() >> 11) * (1.0 / 9007199254740992.0);
  }
  double Range(double lo, double hi) { return lo + (hi - lo) * Unit(); }
  int Count(int lo, int hi) {  // lo..hi inclusive
    return lo + static_cast<int>(Next() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  bool Chance(double p) { return Unit() < p; }
  std::uint64_t Next() {  // splitmix64
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

 private:
  std::uint64_t state_;
};

double HalfAcross(const Obstacle& o) {
  return o.shape == Obstacle::Shape::kCylinder ? o.radius_m : o.size_m.y / 2;
}
double HalfAlong(const Obstacle& o) {
  return o.shape == Obstacle::Shape::kCylinder ? o.radius_m : o.size_m.x / 2;
}

// The wider of the two ways past an obstacle across [-half, half].
double WayPast(double y, double across, double half) {
  return std::max(half - (y + across), (y - across) + half);
}

}  // namespace

Scenario RandomScenario(std::uint64_t seed) {
  Draw d(seed);
  Scenario s;
  s.name = "random world " + std::to_string(seed);
  World& w = s.world;
  const bool sidewalk = d.Chance(0.2);
  w.kind = sidewalk ? WorldKind::kSidewalk : WorldKind::kCorridor;
  w.width_m = sidewalk ? d.Range(2.0, 3.5) : d.Range(1.8, 3.2);
  w.length_m = 45;
  w.lighting = d.Chance(0.25) ? d.Range(0.35, 0.7) : d.Range(0.8, 1.3);
  w.texture_seed = d.Next() % 100000;
  s.outdoor = sidewalk;
  const double half = w.width_m / 2;
  s.start = {1.0, d.Range(-0.25, 0.25), d.Range(-12, 12) * 3.14159265358979323846 / 180};
  s.goal_x_m = 35.0;
  s.duration_s = 180;

  // Static things: boxes, bins and people standing, each leaving a way past.
  std::vector<Obstacle> fixed;
  const int n_fixed = d.Count(1, 7);
  double x = d.Range(4.5, 7.0);
  for (int i = 0; i < n_fixed && x < *s.goal_x_m - 1.0; ++i) {
    Obstacle o;
    const double kind = d.Unit();
    if (kind < 0.45) {  // A box or a trolley.
      o.shape = Obstacle::Shape::kBox;
      o.size_m = {d.Range(0.3, 0.9), d.Range(0.3, 0.7)};
      o.height_m = d.Range(0.4, 1.2);
    } else if (kind < 0.65) {  // A bin.
      o.radius_m = d.Range(0.15, 0.3);
      o.height_m = d.Range(0.5, 1.0);
    } else {  // Someone standing.
      o.radius_m = d.Range(0.2, 0.28);
      o.height_m = d.Range(1.5, 1.9);
    }
    o.shade = d.Count(30, 160);
    const double across = HalfAcross(o);
    bool placed = false;
    for (int attempt = 0; attempt < 20 && !placed; ++attempt) {
      const double where = d.Unit();
      double y;
      if (where < 0.35) {
        y = half - across - d.Range(0.0, 0.1);  // Against the left wall.
      } else if (where < 0.7) {
        y = -half + across + d.Range(0.0, 0.1);  // Against the right wall.
      } else {
        y = d.Range(-half + across, half - across);  // Anywhere across.
      }
      if (WayPast(y, across, half) >= kWayPastM) {
        o.centre_m = {x + o.BoundingRadius(), y};
        placed = true;
      }
    }
    if (placed) fixed.push_back(o);
    x += 2 * o.BoundingRadius() + d.Range(2.5, 6.0);
  }

  // A lane for a walker: clear of every static obstacle by 0.15 m, with room beside it.
  auto lane = [&](double radius) -> std::optional<double> {
    for (int attempt = 0; attempt < 30; ++attempt) {
      const double y = d.Range(-half + radius + 0.1, half - radius - 0.1);
      if (WayPast(y, radius, half) < kWayPastM) continue;
      bool clear = true;
      for (const Obstacle& o : fixed) {
        if (std::abs(o.centre_m.y - y) < HalfAcross(o) + radius + 0.15) clear = false;
      }
      if (clear) return y;
    }
    return std::nullopt;
  };

  std::vector<Obstacle> walkers;
  // People walking toward the robot.
  for (int i = d.Count(0, 2); i > 0; --i) {
    Obstacle o;
    o.radius_m = d.Range(0.2, 0.27);
    o.height_m = d.Range(1.5, 1.9);
    o.shade = d.Count(30, 120);
    o.velocity_mps = {-d.Range(0.6, 1.3), 0};
    o.yields = true;
    const double x0 = d.Range(15.0, 44.0);
    if (const auto y = lane(o.radius_m)) {
      o.centre_m = {x0, *y};
      walkers.push_back(o);
    }
  }
  // Someone walking ahead, slower than the robot.
  if (d.Chance(0.3)) {
    Obstacle o;
    o.radius_m = d.Range(0.2, 0.27);
    o.height_m = d.Range(1.5, 1.9);
    o.shade = d.Count(30, 120);
    o.velocity_mps = {d.Range(0.12, 0.25), 0};
    o.yields = true;
    const double x0 = d.Range(5.0, 12.0);
    if (const auto y = lane(o.radius_m)) {
      o.centre_m = {x0, *y};
      walkers.push_back(o);
    }
  }
  // People stepping out to cross, from one side to the other.
  for (int i = d.Count(0, 2); i > 0; --i) {
    Obstacle o;
    o.radius_m = d.Range(0.2, 0.27);
    o.height_m = d.Range(1.5, 1.9);
    o.shade = d.Count(30, 120);
    const double cross_x = d.Range(8.0, *s.goal_x_m - 2.0);
    bool clear = true;
    for (const Obstacle& f : fixed) {
      if (std::abs(f.centre_m.x - cross_x) < HalfAlong(f) + o.radius_m + 0.5) clear = false;
    }
    if (!clear) continue;
    // They step out so as to be in the middle when the robot, at the shipped guiding speed,
    // is 2.5 to 6 m short of them; and never later than when the robot, at its top speed
    // from the start, would still be 3 m short.
    const bool from_right = d.Chance(0.5);
    const double speed = d.Range(0.5, 1.1);
    const double edge = (sidewalk ? w.SideWallY() : half) - 0.05;
    const double guiding = 0.35, top_speed = 0.5;  // DESIGN: at most 0.5 m/s.
    const double mid_s = (cross_x - d.Range(2.5, 6.0) - s.start.x_m) / guiding;
    const double latest = (cross_x - 3.0 - s.start.x_m) / top_speed;
    const double out_s = std::min(mid_s - edge / speed, latest);
    if (out_s < 1.0) continue;
    o.centre_m = {cross_x, from_right ? -edge : edge};
    o.velocity_mps = {0, from_right ? speed : -speed};
    o.walks_after_s = out_s;
    o.yields = true;
    walkers.push_back(o);
  }

  w.obstacles = fixed;
  w.obstacles.insert(w.obstacles.end(), walkers.begin(), walkers.end());
  w.Build();
  return s;
}

}  // namespace idog::devices::sim
