#include "devices/sim/random_world.hpp"

#include "devices/sim/route.hpp"
#include "devices/sim/sim_base.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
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

// Someone walking: their body drawn from the seed (radius, height, shade, in that order), and
// they stop for a robot in their way, as people do.
Obstacle Walker(Draw& d) {
  Obstacle o;
  o.radius_m = d.Range(0.2, 0.27);
  o.height_m = d.Range(1.5, 1.9);
  o.shade = d.Count(30, 120);
  o.yields = true;
  return o;
}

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
    Obstacle o = Walker(d);
    o.velocity_mps = {-d.Range(0.6, 1.3), 0};
    const double x0 = d.Range(15.0, 44.0);
    if (const auto y = lane(o.radius_m)) {
      o.centre_m = {x0, *y};
      walkers.push_back(o);
    }
  }
  // Someone walking ahead, slower than the robot.
  if (d.Chance(0.3)) {
    Obstacle o = Walker(d);
    o.velocity_mps = {d.Range(0.12, 0.25), 0};
    const double x0 = d.Range(5.0, 12.0);
    if (const auto y = lane(o.radius_m)) {
      o.centre_m = {x0, *y};
      walkers.push_back(o);
    }
  }
  // People stepping out to cross, from one side to the other.
  for (int i = d.Count(0, 2); i > 0; --i) {
    Obstacle o = Walker(d);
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
    walkers.push_back(o);
  }

  w.obstacles = fixed;
  w.obstacles.insert(w.obstacles.end(), walkers.begin(), walkers.end());
  w.Build();
  return s;
}

namespace {

// The route as points every 0.1 m, each with its direction (over +-1 m: the cells' staircase
// smoothed) and the distance along the route.
struct RoutePoint {
  cv::Point2d p, dir;
  double s = 0;
};

std::vector<RoutePoint> Resample(const std::vector<cv::Point2d>& points) {
  std::vector<RoutePoint> out;
  if (points.size() < 2) return out;
  double s = 0;
  out.push_back({points[0], {1, 0}, 0});
  for (std::size_t i = 1; i < points.size(); ++i) {
    const cv::Point2d a = points[i - 1], b = points[i];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len <= 0) continue;
    for (double t = 0.1 - (s - out.back().s); t <= len; t += 0.1) {
      out.push_back({a + (b - a) * (t / len), {1, 0}, s + t});
    }
    s += len;
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::size_t lo = i >= 10 ? i - 10 : 0, hi = std::min(out.size() - 1, i + 10);
    const cv::Point2d d = out[hi].p - out[lo].p;
    const double n = std::hypot(d.x, d.y);
    out[i].dir = n > 0 ? d / n : cv::Point2d(1, 0);
  }
  return out;
}

// True when the route's direction stays within `tol_deg` of point i's from i - back to i + ahead
// (points of 0.1 m).
bool Straight(const std::vector<RoutePoint>& r, std::size_t i, int back, int ahead,
              double tol_deg) {
  const double cos_tol = std::cos(tol_deg * 3.14159265358979323846 / 180);
  const auto lo = static_cast<std::ptrdiff_t>(i) - back,
             hi = static_cast<std::ptrdiff_t>(i) + ahead;
  if (lo < 0 || hi >= static_cast<std::ptrdiff_t>(r.size())) return false;
  for (auto j = lo; j <= hi; ++j) {
    const cv::Point2d d = r[static_cast<std::size_t>(j)].dir;
    if (d.dot(r[i].dir) < cos_tol) return false;
  }
  return true;
}

// Free distance from p along dir to the first wall, at most cap_m.
double FreeTo(const OccupancyGrid& map, cv::Point2d p, cv::Point2d dir, double cap_m) {
  const auto hit = map.Cast(p, dir, cap_m);
  return hit ? hit->t : cap_m;
}

}  // namespace

std::optional<Scenario> RandomFloorPlanScenario(std::uint64_t seed, const Scenario& floor_plan) {
  if (!floor_plan.world.map || !floor_plan.goal_xy_m) return std::nullopt;
  const OccupancyGrid& map = *floor_plan.world.map;
  Draw d(seed);
  Scenario s = floor_plan;
  s.name = floor_plan.name + ", random things " + std::to_string(seed);
  s.world.obstacles.clear();
  s.world.texture_seed = d.Next() % 100000;
  if (d.Chance(0.25)) s.world.lighting = d.Range(0.4, 0.7);

  // The user's way: start, the places of the presses, the goal.
  std::vector<cv::Point2d> stops = {{floor_plan.start.x_m, floor_plan.start.y_m}};
  std::vector<cv::Point2d> turns;
  for (const ScriptedPress& p : floor_plan.presses) {
    if (p.at_m) {
      stops.push_back(*p.at_m);
      turns.push_back(*p.at_m);
    }
  }
  stops.push_back(*floor_plan.goal_xy_m);
  std::vector<cv::Point2d> way;
  for (std::size_t i = 1; i < stops.size(); ++i) {
    const auto leg = ShortestFreePath(map, stops[i - 1], stops[i], 0.35);
    if (!leg) return std::nullopt;
    way.insert(way.end(), leg->points.begin(), leg->points.end());
  }
  const std::vector<RoutePoint> route = Resample(way);
  if (route.size() < 50) return std::nullopt;
  const double length = route.back().s;
  auto near_turn = [&](cv::Point2d p, double within) {
    for (const cv::Point2d& t : turns) {
      if (std::hypot(p.x - t.x, p.y - t.y) < within) return true;
    }
    return false;
  };
  auto index_at = [&](double along) {
    return std::min(route.size() - 1, static_cast<std::size_t>(std::max(0.0, along / 0.1)));
  };
  // The free room to the left and right of the route at point i, capped at 2.5 m a side.
  auto room = [&](std::size_t i) {
    const cv::Point2d n(-route[i].dir.y, route[i].dir.x);
    return std::pair<double, double>{FreeTo(map, route[i].p, n, 2.5),
                                     FreeTo(map, route[i].p, -n, 2.5)};
  };

  // Static things, each leaving a way past at its ends and middle.
  std::vector<Obstacle> fixed;
  double along = d.Range(4.5, 7.0);
  for (int n = d.Count(1, 6); n > 0 && along < length - 2.5; --n) {
    Obstacle o;
    const double kind = d.Unit();
    if (kind < 0.3) {
      o.radius_m = d.Range(0.15, 0.3);  // A bin.
      o.height_m = d.Range(0.5, 1.0);
    } else if (kind < 0.6) {
      o.shape = Obstacle::Shape::kBox;  // A box, turned square to the route below.
      const double l = d.Range(0.3, 0.8), w = d.Range(0.3, 0.6);
      o.size_m = {l, w};
      o.height_m = d.Range(0.4, 1.2);
    } else {
      o.radius_m = d.Range(0.2, 0.28);  // Someone standing.
      o.height_m = d.Range(1.5, 1.9);
    }
    o.shade = d.Count(30, 160);
    const std::size_t i = index_at(along);
    const cv::Point2d dir = route[i].dir, nrm(-dir.y, dir.x);
    bool placed = false;
    // A box only where the route runs along an axis of the map (boxes are square to the axes).
    const bool axis = std::max(std::abs(dir.x), std::abs(dir.y)) > std::cos(0.15);
    if (o.shape == Obstacle::Shape::kBox) {
      if (!axis) {
        o.shape = Obstacle::Shape::kCylinder;
        o.radius_m = 0.25;
      }
      if (axis && std::abs(dir.y) > std::abs(dir.x)) std::swap(o.size_m.x, o.size_m.y);
    }
    const double across = o.shape == Obstacle::Shape::kBox
                              ? (std::abs(dir.x) > std::abs(dir.y) ? o.size_m.y : o.size_m.x) / 2
                              : o.radius_m;
    const double half_along = o.BoundingRadius();
    const int span = static_cast<int>(std::ceil(half_along / 0.1)) + 1;
    if (Straight(route, i, 20, 20, 12) && !near_turn(route[i].p, 2.5) &&
        std::hypot(route[i].p.x - stops[0].x, route[i].p.y - stops[0].y) > 3.5) {
      // The room beside it, the least over its length and 0.5 m either side, every 0.1 m (a
      // ray through a doorway would see room that is not a way past).
      double left = 2.5, right = 2.5;
      for (int k = -span - 5; k <= span + 5; ++k) {
        const cv::Point2d q = route[i].p + dir * (k * 0.1);
        left = std::min(left, FreeTo(map, q, nrm, 2.5));
        right = std::min(right, FreeTo(map, q, -nrm, 2.5));
      }
      for (int attempt = 0; attempt < 20 && !placed; ++attempt) {
        const double where = d.Unit();
        double y;
        if (where < 0.35) {
          y = left - across - d.Range(0.02, 0.1);
        } else if (where < 0.7) {
          y = -right + across + d.Range(0.02, 0.1);
        } else {
          y = d.Range(-right + across, left - across);
        }
        const double past = std::max(left - (y + across), (y - across) + right);
        if (past < kWayPastM) continue;
        o.centre_m = route[i].p + nrm * y;
        if (map.WallDistance(o.centre_m) < across) continue;
        placed = true;
      }
    }
    if (placed) fixed.push_back(o);
    along += 2 * o.BoundingRadius() + d.Range(2.5, 6.0);
  }

  // People walking toward the robot, on straight stretches of the route, in lanes clear of the
  // static things, starting where the robot will not be for a while.
  std::vector<Obstacle> walkers;
  for (int n = d.Count(0, 2); n > 0; --n) {
    Obstacle o = Walker(d);
    const double at = d.Range(12.0, std::max(12.5, length - 2.0));
    const std::size_t i = index_at(at);
    if (!Straight(route, i, 40, 0, 15) || near_turn(route[i].p, 2.5)) continue;
    const cv::Point2d dir = route[i].dir, nrm(-dir.y, dir.x);
    const auto [left, right] = room(i);
    const double y = d.Range(-right + o.radius_m + 0.1, left - o.radius_m - 0.1);
    if (std::max(left - (y + o.radius_m), (y - o.radius_m) + right) < kWayPastM) continue;
    const cv::Point2d c = route[i].p + nrm * y;
    bool clear = map.WallDistance(c) > o.radius_m + 0.05;
    for (const Obstacle& f : fixed) {
      // Off the static things' lanes by 0.15 m, along the 6 m it walks.
      const cv::Point2d rel = f.centre_m - c;
      const double ahead = -rel.dot(dir), side = rel.dot(nrm);
      if (ahead > -1 && ahead < 7 && std::abs(side) < f.BoundingRadius() + o.radius_m + 0.15)
        clear = false;
    }
    if (!clear) continue;
    o.centre_m = c;
    o.velocity_mps = -dir * d.Range(0.6, 1.2);
    walkers.push_back(o);
  }
  // People stepping out across the way, timed as in RandomScenario.
  for (int n = d.Count(0, 2); n > 0; --n) {
    Obstacle o = Walker(d);
    const double at = d.Range(8.0, std::max(8.5, length - 2.0));
    const std::size_t i = index_at(at);
    if (!Straight(route, i, 15, 15, 10) || near_turn(route[i].p, 3.0)) continue;
    const cv::Point2d dir = route[i].dir, nrm(-dir.y, dir.x);
    const auto [left, right] = room(i);
    if (left + right > 4.0) continue;  // Across a hall, not a corridor.
    bool clear = true;
    for (const Obstacle& f : fixed) {
      const cv::Point2d rel = f.centre_m - route[i].p;
      if (std::abs(rel.dot(dir)) < f.BoundingRadius() + o.radius_m + 0.5) clear = false;
    }
    if (!clear) continue;
    const bool from_right = d.Chance(0.5);
    const double speed = d.Range(0.5, 1.1);
    const double edge = (from_right ? right : left) - o.radius_m - 0.05;
    const double guiding = 0.35, top_speed = 0.5;
    const double mid_s = (at - d.Range(2.5, 6.0)) / guiding;
    const double latest = (at - 3.0) / top_speed;
    const double out_s = std::min(mid_s - edge / speed, latest);
    if (out_s < 1.0 || edge <= 0) continue;
    o.centre_m = route[i].p + nrm * (from_right ? -edge : edge);
    o.velocity_mps = nrm * (from_right ? speed : -speed);
    o.walks_after_s = out_s;
    walkers.push_back(o);
  }
  s.world.obstacles = fixed;
  s.world.obstacles.insert(s.world.obstacles.end(), walkers.begin(), walkers.end());
  // Nothing where the robot stands at the start, nor within half a metre of it: a route that
  // turns round comes back past its start, and someone waiting there to step out would stand
  // on the robot (a bump at 0.1 s, no test of guiding).
  const cv::Point2d start(s.start.x_m, s.start.y_m);
  std::erase_if(s.world.obstacles, [&](const Obstacle& o) {
    return cv::norm(o.centre_m - start) < o.BoundingRadius() + BaseModel{}.radius_m + 0.5;
  });
  s.world.Build();
  return s;
}

}  // namespace idog::devices::sim
