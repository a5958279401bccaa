#include "nav_core/guide/free_space.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace idog::nav {
namespace {

// The user's body is kept this much more than min_clearance_m from things (their steps wander
// from the handle's place), as in the corridor search.
constexpr double kUserSlackM = 0.03;
// The cost's weights, per metre along: distance from the line; room short of the comfortable
// clearance (the robot: pass_clearance_m and this much more; the user: min_clearance_m and this
// much more); going across; a place not yet seen (beyond must_see_m); and, once, ending away
// from the line.
constexpr double kComfortM = 0.2;
constexpr double kLineWeight = 1.0;
constexpr double kRoomWeight = 5.0;
constexpr double kAcrossWeight = 0.5;
constexpr double kUnseenWeight = 0.5;
constexpr double kEndWeight = 2.0;
// Off the line costs nothing where the line is shut within this far ahead.
constexpr double kLineShutWithinM = 2.0;
// The clearance asked for, from pass_clearance_m down, in steps of this.
constexpr double kClearanceStepM = 0.05;
// The side a path passes on is judged within this far ahead.
constexpr double kSideWithinM = 2.0;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Lattice {
  int stations = 0, places = 0, centre = 0;
  int reach = 1;  // Places across, at most, from one station to the next.
  std::vector<double> robot_room, user_room;  // Clearance of each disc, [station][place].
  std::vector<bool> seen;
  // How far ahead the safety envelope is clear leaving each place in each direction (to the
  // place d across at the next station, d = -reach..reach): [station][place][d], measured when
  // first asked (NaN until then: only the places a way reaches are asked about).
  mutable std::vector<float> envelope_free;
  const LocalGrid* grid = nullptr;
  std::function<cv::Point2d(double, double)> world;
  const RobotShape* robot = nullptr;
  double longest_m = 0, step_m = 0.1, across_m = 0.05;
  double At(const std::vector<double>& v, int i, int j) const { return v[i * places + j]; }
  float Free(int i, int j, int d) const {
    float& f =
        envelope_free[(static_cast<std::size_t>(i) * places + j) * (2 * reach + 1) + d + reach];
    if (std::isnan(f)) {
      const double x = i * step_m, y = (j - centre) * across_m;
      const double a = std::atan2(d * across_m, step_m);
      const cv::Point2d from = world(x, y);
      const cv::Point2d direction = world(x + std::cos(a), y + std::sin(a)) - from;
      f = static_cast<float>(EnvelopeFreeAlong(*grid, from, direction, *robot, longest_m));
    }
    return f;
  }
};

Lattice Measure(const LocalGrid& grid, const FreeSpaceQuery& q, const RobotShape& robot,
                const PassingOptions& p, const FreeSpaceOptions& o, double longest_envelope_m) {
  Lattice l;
  l.reach = std::max(1, static_cast<int>(o.step_m * q.tan_steepest / o.across_m + 1e-9));
  l.stations = static_cast<int>(std::lround(o.horizon_m / o.step_m)) + 1;
  l.centre = static_cast<int>(std::lround(o.reach_m / o.across_m));
  l.places = 2 * l.centre + 1;
  const std::size_t n = static_cast<std::size_t>(l.stations) * l.places;
  l.robot_room.assign(n, 0);
  l.user_room.assign(n, 0);
  l.seen.assign(n, false);
  // The corridor's frame in the robot's: along and across (to the left).
  const cv::Point2d along(std::cos(q.heading_rad), std::sin(q.heading_rad));
  const cv::Point2d across(-along.y, along.x);
  // Kept in the lattice for the envelope's lazy samples: by value.
  const Pose2d pose = q.pose;
  auto world = [pose, along, across](double x, double y) {
    return pose.ToWorld(along * x + across * y);
  };
  const double user_r = p.user_width_m / 2;
  for (int i = 0; i < l.stations; ++i) {
    const double x = i * o.step_m;
    for (int j = 0; j < l.places; ++j) {
      const double y = (j - l.centre) * o.across_m;
      const std::size_t k = static_cast<std::size_t>(i) * l.places + j;
      const cv::Point2d at = world(x, y);
      l.robot_room[k] = grid.Clearance(at) - robot.radius_m;
      l.seen[k] = grid.Seen(at);
      l.user_room[k] =
          grid.Clearance(world(x - p.user_behind_m, y + p.user_side * p.user_beside_m)) - user_r;
    }
  }
  // The envelope: the robot's width and its side margins, ahead of its centre.
  l.envelope_free.assign(n * static_cast<std::size_t>(2 * l.reach + 1),
                         std::numeric_limits<float>::quiet_NaN());
  l.grid = &grid;
  l.world = world;
  l.robot = &robot;
  l.longest_m = longest_envelope_m;
  l.step_m = o.step_m;
  l.across_m = o.across_m;
  return l;
}

// The best path at one clearance: the across place per station, or none.
std::optional<std::vector<int>> Search(const Lattice& l, const FreeSpaceQuery& q,
                                       const RobotShape& robot, const PassingOptions& p,
                                       const FreeSpaceOptions& o, double clearance,
                                       double envelope_m, bool single_file) {
  const double user_need = p.min_clearance_m + kUserSlackM;
  // In single file the user walks the robot's path: it must leave their disc (centred where
  // the robot's is) its room too.
  const double robot_need =
      single_file ? std::max(clearance, p.user_width_m / 2 + user_need - robot.radius_m)
                  : clearance;
  const int reach = l.reach;
  const int S = l.stations, P = l.places;
  // The envelope must be clear ahead as far as it reaches at this clearance's speed (less the
  // last sample's step: it is sampled, and a disc of its half width covers that much more).
  const double envelope_need = envelope_m - kEnvelopeStepM;
  auto possible = [&](int i, int j) {
    if (i == 0) return j == l.centre;  // Where the robot is.
    if (l.At(l.robot_room, i, j) < robot_need) return false;
    if (!single_file && l.At(l.user_room, i, j) < user_need) return false;
    if (i * o.step_m <= o.must_see_m && !l.seen[i * P + j]) return false;
    return true;
  };
  // Where the line of travel itself is shut a little ahead, being off it costs nothing: the
  // way leaves the line as soon as it may, not at the last moment (a plan with no time to
  // spare fails at the next scan that shows a little more of what is passed).
  const int line_j =
      std::clamp(static_cast<int>(std::lround(q.line_m / o.across_m)) + l.centre, 0, P - 1);
  const int window = static_cast<int>(std::lround(kLineShutWithinM / o.step_m));
  std::vector<bool> line_shut_ahead(static_cast<std::size_t>(S), false);
  for (int i = S - 1, last_shut = -1000000; i >= 1; --i) {
    if (!possible(i, line_j)) last_shut = i;
    line_shut_ahead[static_cast<std::size_t>(i)] = last_shut - i <= window;
  }
  std::vector<double> cost(static_cast<std::size_t>(S) * P, kInf);
  std::vector<int> from(static_cast<std::size_t>(S) * P, -1);
  cost[l.centre] = 0;
  const double comfort = p.pass_clearance_m + kComfortM;
  const double user_comfort = user_need + kComfortM;
  for (int i = 1; i < S; ++i) {
    for (int j = 0; j < P; ++j) {
      if (!possible(i, j)) continue;
      const double y = (j - l.centre) * o.across_m;
      const std::size_t k = static_cast<std::size_t>(i) * P + j;
      const double line_weight = line_shut_ahead[static_cast<std::size_t>(i)] ? 0.0 : kLineWeight;
      double step = line_weight * std::abs(y - q.line_m) +
                    kRoomWeight * std::max(0.0, comfort - l.robot_room[k]);
      if (!single_file) step += kRoomWeight * std::max(0.0, user_comfort - l.user_room[k]);
      if (!l.seen[k]) step += kUnseenWeight;
      step *= o.step_m;
      for (int d = -reach; d <= reach; ++d) {
        const int jp = j + d;
        if (jp < 0 || jp >= P) continue;
        const double c = cost[static_cast<std::size_t>(i - 1) * P + jp];
        if (c == kInf) continue;
        if (l.Free(i - 1, jp, -d) < envelope_need) continue;  // From jp to j: -d across.
        // Moving across costs more the later it is: sooner rather than later, all else equal.
        const double total =
            c + step + kAcrossWeight * std::abs(d) * o.across_m * (1.0 + static_cast<double>(i) / S);
        if (total < cost[k]) {
          cost[k] = total;
          from[k] = jp;
        }
      }
    }
  }
  int best = -1;
  double best_cost = kInf;
  for (int j = 0; j < P; ++j) {
    const double c = cost[static_cast<std::size_t>(S - 1) * P + j];
    if (c == kInf) continue;
    const double y_end = (j - l.centre) * o.across_m;
    if ((q.end_min_m && y_end < *q.end_min_m) || (q.end_max_m && y_end > *q.end_max_m)) continue;
    const double total = c + kEndWeight * std::abs((j - l.centre) * o.across_m - q.line_m);
    if (total < best_cost) {
      best_cost = total;
      best = j;
    }
  }
  if (best < 0) return std::nullopt;
  std::vector<int> path(static_cast<std::size_t>(S));
  for (int i = S - 1; i >= 0; --i) {
    path[static_cast<std::size_t>(i)] = best;
    if (i > 0) best = from[static_cast<std::size_t>(i) * P + best];
  }
  return path;
}

}  // namespace

Status FreeSpaceOptions::Validate() const {
  if (!(step_m >= 0.02 && step_m <= 0.5))
    return Status::Error("free space option 'step_m' must be 0.02 to 0.5 m");
  if (!(across_m >= 0.01 && across_m <= 0.2))
    return Status::Error("free space option 'across_m' must be 0.01 to 0.2 m");
  if (!(reach_m >= 0.5 && reach_m <= 5))
    return Status::Error("free space option 'reach_m' must be 0.5 to 5 m");
  if (!(horizon_m >= 1 && horizon_m <= 10))
    return Status::Error("free space option 'horizon_m' must be 1 to 10 m");
  if (!(must_see_m >= 0 && must_see_m <= horizon_m))
    return Status::Error("free space option 'must_see_m' must be 0 to horizon_m");
  if (!(crawl_mps >= 0.02 && crawl_mps <= 0.3))
    return Status::Error("free space option 'crawl_mps' must be 0.02 to 0.3 m/s");
  return Status::Ok();
}

double FreeSpacePath::AcrossAt(double ahead_m, double step_m) const {
  if (across_m.empty()) return 0;
  const double f = std::clamp(ahead_m / step_m, 0.0, static_cast<double>(across_m.size() - 1));
  const std::size_t i = static_cast<std::size_t>(f);
  if (i + 1 >= across_m.size()) return across_m.back();
  const double t = f - static_cast<double>(i);
  return across_m[i] * (1 - t) + across_m[i + 1] * t;
}

double EnvelopeFreeAlong(const LocalGrid& grid, cv::Point2d from, cv::Point2d direction,
                         const RobotShape& robot, double longest_m) {
  const double half = robot.radius_m + robot.side_margin_m;
  double free = 0;
  for (double s = kEnvelopeFirstM; s <= longest_m + 1e-9; s += kEnvelopeStepM) {
    if (grid.Clearance(from + direction * s) < half) break;
    free = s;
  }
  return free;
}

double SpeedForClearance(double clearance_m, const PassingOptions& passing,
                         const FreeSpaceOptions& o, const StoppingModel& stopping,
                         double set_speed_mps) {
  if (clearance_m >= passing.pass_clearance_m) return set_speed_mps;
  const double v = stopping.SpeedWithinM(clearance_m - passing.min_clearance_m);
  return std::clamp(v, std::min(o.crawl_mps, set_speed_mps), set_speed_mps);
}

std::optional<FreeSpacePath> PlanInFreeSpace(const LocalGrid& grid, const FreeSpaceQuery& q,
                                             const RobotShape& robot, const PassingOptions& passing,
                                             const FreeSpaceOptions& o,
                                             const StoppingModel& stopping, double set_speed_mps) {
  auto envelope = [&](double v) {
    return robot.radius_m + robot.front_clearance_m + stopping.DistanceM(v);
  };
  const Lattice l = Measure(grid, q, robot, passing, o, envelope(set_speed_mps));
  // The robot keeps at least its side margin too: the safety envelope is that wide, and would
  // brake for what the way passes closer.
  const double least = std::max(passing.min_clearance_m, robot.side_margin_m);
  for (const bool single_file : {false, true}) {
    // pass_clearance_m, then a step less each time, down to the least (tried last, whatever
    // the step).
    for (double c = passing.pass_clearance_m; c > least - kClearanceStepM + 1e-9;
         c -= kClearanceStepM) {
      const double clearance = std::max(c, least);
      const double speed = SpeedForClearance(clearance, passing, o, stopping, set_speed_mps);
      const std::optional<std::vector<int>> found =
          Search(l, q, robot, passing, o, clearance, envelope(speed), single_file);
      if (!found) continue;
      FreeSpacePath path;
      path.clearance_m = clearance;
      path.single_file = single_file;
      path.speed_limit_mps = speed;
      for (const int j : *found) path.across_m.push_back((j - l.centre) * o.across_m);
      for (std::size_t i = 0;
           i < path.across_m.size() && static_cast<double>(i) * o.step_m <= kSideWithinM; ++i) {
        const double off = path.across_m[i] - q.line_m;
        if (std::abs(off) > std::abs(path.farthest_from_line_m)) path.farthest_from_line_m = off;
      }
      return path;
    }
  }
  return std::nullopt;
}

}  // namespace idog::nav
