#include "nav_core/guide/passing.hpp"
#include "nav_core/common/geometry.hpp"
#include "nav_core/guide/free_space.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace idog::nav {
namespace {

// People coming toward the robot are planned around as far as the laser sees them.
constexpr double kOncomingLookaheadM = 8.0;
// Steering does not turn at once: what it takes to start moving across, as distance.
constexpr double kSteerLagM = 0.3;
constexpr double kSteerLagS = 0.5;
// Slower than this, it is standing (held short).
constexpr double kStandingMps = 0.05;
// Standing aside for someone coming keeps clear of what lies this near ahead (or beside).
constexpr double kStandAsideNearM = 2.0;
// A bearing within this of a near return is in its shadow (the laser's step is a third of it).
constexpr double kShadowRad = DegToRad(1.0);
constexpr double kClosingHorizonS = 1.0;
// The user walks beside the robot and up to this far behind its centre.
constexpr double kUserBehindM = 0.3;
// What is in the way is said to be someone walking ("Waiting for someone to pass") only when
// it is this many returns or more: a person, or one leg, within the laser's 5.6 m is 3 at
// 0.36 degrees. A wall seen edge on gives single returns far apart whose places along it jitter
// with the range noise, and the tracker follows them as walking (standing before a narrow
// passage with no one in it, it would say "Waiting for someone to pass").
constexpr int kPersonMinReturns = 3;
// The user's body is kept this much more than min_clearance_m from what they pass (a person's
// steps wander from the handle's place); the line of travel leaves them a little more still.
constexpr double kUserSlackM = 0.03;
constexpr double kUserLineSlackM = 0.05;
// The user's room is planned for over the stretch they reach in the next few seconds (someone
// coming: as far as they are seen). Farther things are the robot's to plan around for now:
// single file is asked for only when it will be needed soon, not metres before.
constexpr double kUserWindowM = 2.5;
// A way found in the free space is steered along its first stretch, this long: the controller
// steers for a place across, atan(target / kPassSteerLookaheadM) from the corridor's direction, so
// the place is given scaled to that (a farther point, steered for, cuts inside the way's first
// turn, toward what it passes).
constexpr double kFreeSpaceTrackM = 0.2;
// Standing turned more than this from the way's first stretch, the robot turns to face it
// before it goes.
constexpr double kFaceRad = DegToRad(15.0);

struct Wall {
  double c = 0, b = 0, cos_a = 1;  // y = c + b x in the robot frame.
  double offset_m = 0;             // Perpendicular distance, signed (+ = left).
};

std::optional<Wall> WallLine(const std::optional<WallFit>& fit) {
  if (!fit) return std::nullopt;
  Wall w;
  w.cos_a = std::cos(fit->angle_rad);
  w.b = std::tan(fit->angle_rad);
  w.c = fit->offset_m / w.cos_a;
  w.offset_m = fit->offset_m;
  return w;
}

// How far p lies beyond the wall, toward the outside (negative: inside the corridor).
double Beyond(const Wall& w, cv::Point2d p, int side) {
  return side * (p.y - (w.c + w.b * p.x)) * w.cos_a;
}

struct Obstacle {
  cv::Point2d q;           // Corridor frame at the robot.
  double meet_s = 0;       // Oncoming: how long until it meets the robot.
  double closing_mps = 0;  // Oncoming: how fast it comes toward the robot along the corridor.
  bool moving = false;
  bool person = false;  // Moving, and as many returns as a person at least.
  bool oncoming = false;
  double track_y = 0;  // Oncoming: its track's position across.
  double near_x = 0;   // Along the corridor to the nearest return of its object.
};

}  // namespace

std::vector<bool> WallReturns(const std::vector<cv::Point2d>& points,
                              const CorridorEstimate& corridor, double band_m) {
  const std::optional<Wall> left = WallLine(corridor.left);
  const std::optional<Wall> right = WallLine(corridor.right);
  std::vector<bool> wall(points.size(), false);
  for (std::size_t i = 0; i < points.size(); ++i) {
    wall[i] = (left && Beyond(*left, points[i], +1) > -band_m) ||
              (right && Beyond(*right, points[i], -1) > -band_m);
  }
  return wall;
}

Status PassingOptions::Validate() const {
  if (user_side != 1 && user_side != -1)
    return Status::Error("guide option 'user_side' is left or right");
  if (keep_side != 1 && keep_side != -1)
    return Status::Error("guide option 'keep_side' is left or right");
  if (!(user_width_m >= 0 && user_width_m <= 1.5))
    return Status::Error("guide option 'user_width_m' must be 0 to 1.5 m");
  if (!(user_beside_m >= 0.2 && user_beside_m <= 1.5))
    return Status::Error("guide option 'user_beside_m' must be 0.2 to 1.5 m");
  if (!(user_behind_m >= -0.5 && user_behind_m <= 1.5))
    return Status::Error("guide option 'user_behind_m' must be -0.5 to 1.5 m");
  if (!(user_follow_m >= 0.4 && user_follow_m <= 2.0))
    return Status::Error("guide option 'user_follow_m' must be 0.4 to 2 m");
  if (!(min_clearance_m >= 0.02 && min_clearance_m <= pass_clearance_m))
    return Status::Error("safety option 'min_clearance_m' must be 0.02 m to pass_clearance_m");
  if (!(pass_clearance_m >= 0.05 && pass_clearance_m <= 1.5))
    return Status::Error("safety option 'pass_clearance_m' must be 0.05 to 1.5 m");
  if (!(narrow_clearance_m >= 0.15 && narrow_clearance_m <= 1.5))
    return Status::Error("safety option 'narrow_clearance_m' must be 0.15 to 1.5 m");
  if (!(narrow_speed_mps >= 0.05 && narrow_speed_mps <= 0.5))
    return Status::Error("safety option 'narrow_speed_mps' must be 0.05 to 0.5 m/s");
  if (!(blocked_after_s >= 0.5 && blocked_after_s <= 120))
    return Status::Error("guide option 'blocked_after_s' must be 0.5 to 120 s");
  if (!(lookahead_m >= 1 && lookahead_m <= 10))
    return Status::Error("passing option 'lookahead_m' must be 1 to 10 m");
  if (!(max_pass_deg >= 5 && max_pass_deg <= 45))
    return Status::Error("passing option 'max_pass_deg' must be 5 to 45 degrees");
  if (!(max_dodge_deg >= max_pass_deg && max_dodge_deg <= 80))
    return Status::Error("passing option 'max_dodge_deg' must be max_pass_deg to 80 degrees");
  if (!(max_offset_m >= 0 && max_offset_m <= 5))
    return Status::Error("passing option 'max_offset_m' must be 0 to 5 m");
  if (!(resolution_m >= 0.005 && resolution_m <= 0.2))
    return Status::Error("passing option 'resolution_m' must be 0.005 to 0.2 m");
  if (!(wall_standoff_m >= 0 && wall_standoff_m <= 0.5))
    return Status::Error("passing option 'wall_standoff_m' must be 0 to 0.5 m");
  return Status::Ok();
}

double UserRoomShift(double width_m, const RobotShape& robot, const PassingOptions& o) {
  const double half = width_m / 2;
  const double need =
      o.user_beside_m + o.user_width_m / 2 + o.min_clearance_m + kUserLineSlackM - half;
  const double room = half - (robot.radius_m + robot.side_margin_m);
  // Too narrow for the two side by side however the robot goes: the middle, and single file.
  if (need > room) return 0;
  return -o.user_side * std::max(0.0, need);
}

double PlanSpeedLimit(const PassPlan& plan, const RobotShape& robot, const PassingOptions& o,
                      const StoppingModel& stopping) {
  const double ahead = plan.free_ahead_m - StopShortM(robot, o);
  const double person = plan.nearest_person_m - 0.5 * o.pass_clearance_m;
  const double limit = std::min(stopping.SpeedWithinM(ahead), stopping.SpeedWithinM(person));
  const double clearance = std::min(limit, plan.clearance_speed_mps);
  return plan.narrow ? std::min(clearance, o.narrow_speed_mps) : clearance;
}

PassPlan ChooseWayPast(const PassInputs& in, const RobotShape& robot, const PassingOptions& o) {
  PassPlan plan;
  const std::vector<cv::Point2d>& points = *in.points;
  const double r = robot.radius_m;
  const double ch = std::cos(in.heading_rad), sh = std::sin(in.heading_rad);
  const std::optional<Wall> left = WallLine(in.corridor.left);
  const std::optional<Wall> right = WallLine(in.corridor.right);
  if (left) plan.left_wall_m = left->offset_m;
  if (right) plan.right_wall_m = right->offset_m;
  // The corridor's direction in the odometry frame, for the people's velocities along it.
  const double corridor_yaw = in.pose.yaw_rad + in.heading_rad;
  const cv::Point2d along(std::cos(corridor_yaw), std::sin(corridor_yaw));
  const cv::Point2d across(-along.y, along.x);

  // Objects are planned around whole: a tracked object counts from where its nearest return
  // is, so that one just coming into the stretch is not taken for its nearest sliver.
  std::vector<double> track_near_x(in.tracks ? in.tracks->size() : 0, 1e9);
  for (std::size_t i = 0; i < points.size() && in.owners && i < in.owners->size(); ++i) {
    const int owner = (*in.owners)[i];
    if (owner < 0 || static_cast<std::size_t>(owner) >= track_near_x.size()) continue;
    const double qx = ch * points[i].x + sh * points[i].y;
    double& near = track_near_x[static_cast<std::size_t>(owner)];
    near = std::min(near, qx);
  }
  std::vector<Obstacle> obstacles;
  obstacles.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const cv::Point2d& p = points[i];
    const int owner = in.owners && i < in.owners->size() ? (*in.owners)[i] : -1;
    const bool moving = owner >= 0 && in.moving && (*in.moving)[static_cast<std::size_t>(owner)];
    if (moving && p.x > -r)
      plan.nearest_person_m = std::min(plan.nearest_person_m, cv::norm(p) - r);
    if (in.walls && i < in.walls->size() && (*in.walls)[i] && !moving) continue;
    Obstacle ob;
    ob.q = {ch * p.x + sh * p.y, -sh * p.x + ch * p.y};
    ob.moving = moving;
    if (moving) {
      const Track& t = (*in.tracks)[static_cast<std::size_t>(owner)];
      ob.person = t.returns >= kPersonMinReturns;
      const double closing = -t.velocity_mps.dot(along);
      if (closing > 0.3) {
        ob.oncoming = true;
        ob.closing_mps = closing;
        // When the two meet, for getting across in front of it.
        ob.meet_s = std::max(0.0, ob.q.x - r) / (in.speed_mps + closing);
        const cv::Point2d rel = t.position_m - cv::Point2d(in.pose.x_m, in.pose.y_m);
        ob.track_y = rel.dot(across);
      }
    }
    // From beside the user (who walks a little behind the robot) to the stretch ahead.
    const double far = ob.oncoming ? kOncomingLookaheadM : o.lookahead_m;
    const double qx_near = owner >= 0 && static_cast<std::size_t>(owner) < track_near_x.size()
                               ? track_near_x[static_cast<std::size_t>(owner)]
                               : ob.q.x;
    if (ob.q.x < -(r + o.pass_clearance_m + kUserBehindM) || qx_near > far) continue;
    ob.near_x = qx_near;
    obstacles.push_back(ob);
  }
  plan.obstacle_points = static_cast<int>(obstacles.size());
  for (const Obstacle& ob : obstacles) plan.oncoming = plan.oncoming || ob.oncoming;

  // The candidates: between the walls with the side margin and the standoff (the line itself
  // always, where it lies nearer a wall), or near the line where unbounded.
  const double wall_keep = r + robot.side_margin_m + o.wall_standoff_m;
  const double lo =
      right ? std::min(right->offset_m + wall_keep, in.line_m) : in.line_m - o.max_offset_m;
  const double hi =
      left ? std::max(left->offset_m - wall_keep, in.line_m) : in.line_m + o.max_offset_m;
  const int s = o.user_side;
  const double user_reach = r + o.user_width_m;
  auto wall_squeeze = [&](double y) {
    const std::optional<Wall>& w = s > 0 ? left : right;
    if (!w) return 0.0;
    return std::max(0.0, user_reach - (w->offset_m - y) * s);
  };
  const double line_squeeze = wall_squeeze(in.line_m);
  // Held standing, it turns on the spot before it goes, and may leave at the dodge angle
  // (else it can stand short of a box for ever, too late for any place it could turn to).
  plan.steep = plan.oncoming || in.speed_mps < kStandingMps;
  const double tan_pass =
      std::tan(DegToRad(in.speed_mps < kStandingMps ? o.max_dodge_deg : o.max_pass_deg));
  // Getting out of the way of a return: the robot's edge past it, with a little to spare
  // (the clearance is the target's to keep).
  const double reach_half = r + 0.05;
  const double lane_half = r + robot.side_margin_m;
  const double lateral_mps = in.speed_mps * std::sin(DegToRad(o.max_dodge_deg));
  // Its own speed across the corridor now (+ = to the left).
  const double lateral_now_mps = in.speed_mps * std::sin(-in.heading_rad);

  // The best place considering someone coming wherever they are, and what stands still as far
  // as `still_window_m` ahead.
  // Things standing still count from still_from_m (exclusive) to still_window_m ahead; `timing`:
  // the robot must get to the place before what lies in between.
  // `shadow`, when given: the bearings (sorted) of what is near, behind which the laser sees
  // nothing; a place must then be seen, its edges and middle, from still_from_m to the
  // stretch's end.
  // `tan_reach`: the steepest the robot may go to get there; `edge_m`: how far from the robot's
  // centre a return must be when the robot comes level with it; `lag_m`: the way lost turning
  // to go there, when not already under way.
  double still_clearance = o.pass_clearance_m;  // From what stands still; people: always.
  // `with_user`: the place must leave the user's body beside the robot its room too.
  const double user_r = o.user_width_m / 2;
  const double user_keep = o.min_clearance_m + kUserSlackM;
  const std::optional<Wall>& user_wall = s > 0 ? left : right;
  auto search = [&](bool with_user, double still_from_m, double still_window_m, bool timing,
                    double tan_reach, double edge_m, double lag_m,
                    const std::vector<double>* shadow) -> std::optional<double> {
    double best_cost = std::numeric_limits<double>::infinity();
    std::optional<double> best;
    const int steps = hi >= lo ? static_cast<int>((hi - lo) / o.resolution_m) : -1;
    for (int k = 0; k <= steps && steps < 10000; ++k) {
      const double y = lo + k * o.resolution_m;
      const double user_y = y + s * o.user_beside_m;
      bool possible = !with_user || !user_wall ||
                      (user_wall->offset_m - y) * s >= o.user_beside_m + user_r + user_keep;
      if (!possible) continue;
      // The side chosen last time, when it was a real choice: someone coming is passed on the
      // side first chosen (turning back and forth is worse than either).
      const bool committed = in.previous_target_from_line_m &&
                             std::abs(*in.previous_target_from_line_m) >= 0.15 &&
                             *in.previous_target_from_line_m * (y - in.line_m) > 0;
      double squeeze = std::max(0.0, wall_squeeze(y) - line_squeeze);
      double oncoming_penalty = 0;
      for (const Obstacle& ob : obstacles) {
        if (!ob.oncoming && (ob.near_x > still_window_m || ob.near_x <= still_from_m)) continue;
        const double dy = ob.q.y - y;
        if (std::abs(dy) < r + (ob.moving ? o.pass_clearance_m : still_clearance)) {
          possible = false;
          break;
        }
        if (with_user && std::abs(ob.q.y - user_y) < user_r + user_keep &&
            ob.q.x > -(o.user_behind_m + user_r + user_keep) &&
            (ob.oncoming || ob.near_x <= kUserWindowM)) {
          possible = false;
          break;
        }
        if (dy * s > 0) squeeze = std::max(squeeze, user_reach - dy * s);
        // Getting there: crossing the lanes between here and y before this return.
        // Once on its way round (the last choice on this side), as close as any pass: the
        // choice holds from scan to scan (a scan's noise must not stop it, then start it).
        const double edge = committed ? std::min(edge_m, reach_half) : edge_m;
        const double from = std::min(0.0, y) - edge, to = std::max(0.0, y) + edge;
        if (timing && ob.q.y > from && ob.q.y < to && !(ob.oncoming && committed)) {
          const double across_m = y >= 0 ? ob.q.y + edge : edge - ob.q.y;
          // Already on its way to that side: no time lost turning.
          const bool under_way = committed || lateral_now_mps * (y >= 0 ? 1 : -1) > 0.05;
          const bool late =
              ob.oncoming
                  ? lateral_mps * std::max(0.0, ob.meet_s - (under_way ? 0.0 : kSteerLagS)) <
                        across_m
                  : ob.q.x < r + (under_way ? 0.0 : lag_m) + across_m / tan_reach;
          if (across_m > 0 && late) {
            possible = false;
            break;
          }
        }
        if (ob.oncoming && (ob.track_y - y) * o.keep_side > 0) oncoming_penalty = 0.5;
      }
      if (possible && shadow) {
        for (const double x : {still_from_m, o.lookahead_m}) {
          for (const double edge : {-r, 0.0, r}) {
            const double b = std::atan2(y + edge, x);
            const auto it = std::lower_bound(shadow->begin(), shadow->end(), b);
            const bool behind = (it != shadow->end() && *it - b < kShadowRad) ||
                                (it != shadow->begin() && b - *(it - 1) < kShadowRad);
            possible = possible && !behind;
          }
        }
      }
      if (!possible) continue;
      double cost = std::abs(y - in.line_m) + 10.0 * squeeze + oncoming_penalty;
      if (in.previous_target_from_line_m)
        cost += 1.0 * std::abs((y - in.line_m) - *in.previous_target_from_line_m);
      if (cost < best_cost) {
        best_cost = cost;
        best = y;
      }
    }
    return best;
  };
  // Everything in the stretch at once; else, when someone is coming, what is near first (the
  // rest is planned for as it comes): passing a person with a box beyond them is one thing at
  // a time (else it can stand aside into the person's lane).
  constexpr double kAll = -std::numeric_limits<double>::infinity();
  // The whole choice, for the robot with the user beside it (with_user) or alone; its flags
  // go to `p`.
  auto choose = [&](bool with_user, PassPlan& p) -> std::optional<double> {
    still_clearance = o.pass_clearance_m;
    std::optional<double> best =
        search(with_user, kAll, o.lookahead_m, true, tan_pass, reach_half, kSteerLagM, nullptr);
    if (!best && p.oncoming) {
      for (const double window : {2.0, 1.0}) {
        if (!best)
          best = search(with_user, kAll, window, true, tan_pass, reach_half, kSteerLagM, nullptr);
      }
    } else if (!best && (in.speed_mps < kStandingMps || in.one_at_a_time_going)) {
      // Held standing by things standing still: one at a time, when past what is near there is
      // a way on past what lies beyond it as well (a slalom: a corner half a metre ahead on one
      // side and a chair four metres on on the other leave no one lane free of both, and the
      // robot, facing the corner, would call the way blocked). A wall across (the corridor's end)
      // leaves no way on beyond: no gap, as before. Only once held: on the move, what is ahead is
      // passed whole, as before, and the speed limit brings it to a stand short of it first; once
      // under way past the near thing, it holds (in.one_at_a_time_going: else the way is lost at
      // the first step, and the robot goes on in its lane to stand short again, nearer the corner,
      // until it calls the way blocked). Round the near thing at the passing angle, not the dodge
      // angle a start from standing allows, and at the pass clearance from each of its returns by
      // the time it is level with it, not only just past it (it turns on the spot first: no way is
      // lost turning). The lane must be reached before the robot is beside it: leaving at 50
      // degrees, a random world had it pass a box 0.14 m off, its edge still coming across. The way
      // on must be seen: behind what is near the laser sees nothing, and a wall across in its
      // shadow is no way on.
      const double tan_gentle = std::tan(DegToRad(o.max_pass_deg));
      std::vector<double> shadow;
      for (const double window : {2.0, 1.0}) {
        shadow.clear();
        for (const Obstacle& ob : obstacles) {
          if (ob.near_x <= window && ob.q.x > 0) shadow.push_back(std::atan2(ob.q.y, ob.q.x));
        }
        std::sort(shadow.begin(), shadow.end());
        if (search(with_user, window, o.lookahead_m, false, tan_pass, reach_half, kSteerLagM,
                   &shadow)) {
          best = search(with_user, kAll, window, true, tan_gentle, r + o.pass_clearance_m, 0.0,
                        nullptr);
          p.one_at_a_time = best.has_value();
          if (best) break;
        }
      }
    }
    if (!best && !p.oncoming && (in.speed_mps < kStandingMps || in.narrow_going)) {
      // Slowly, it may turn toward it as steeply as from standing, and does, under way too (the
      // way found standing must not be lost at the first step).
      still_clearance = std::min(o.narrow_clearance_m, o.pass_clearance_m);
      const double tan_dodge = std::tan(DegToRad(o.max_dodge_deg));
      best =
          search(with_user, kAll, o.lookahead_m, true, tan_dodge, reach_half, kSteerLagM, nullptr);
      p.narrow = best.has_value();
      p.steep = p.steep || p.narrow;
    }
    return best;
  };
  // The user beside the robot, when any way leaves them room; else the robot alone, with the
  // user behind it.
  PassPlan beside = plan;
  std::optional<double> best = choose(true, beside);
  if (best) {
    plan = beside;
  } else {
    best = choose(false, plan);
    plan.single_file = best.has_value();
  }
  // The free distance ahead, along the corridor, in its lane now and in the lane it goes to
  // (the walls run alongside and are the envelope's to watch).
  // Someone coming down that lane counts nearer by how far they come in kClosingHorizonS, so
  // that the robot slows as they come near, not only once they are there.
  auto free_ahead = [&](double lane) {
    double free = 1e9;
    for (const Obstacle& ob : obstacles) {
      if (ob.q.x > 0 && std::abs(ob.q.y - lane) < lane_half)
        free = std::min(free, ob.q.x - ob.closing_mps * kClosingHorizonS);
    }
    return free;
  };
  // Its own lane is the way it faces (turned to pass, it moves off the corridor's lane, and a
  // box's corner in the corridor's lane beside it would hold it for ever); the lane it goes to
  // is along the corridor.
  plan.free_ahead_m = 1e9;
  for (const Obstacle& ob : obstacles) {
    const double px = ch * ob.q.x - sh * ob.q.y, py = sh * ob.q.x + ch * ob.q.y;
    if (px > 0 && std::abs(py) < lane_half)
      plan.free_ahead_m = std::min(plan.free_ahead_m, px - ob.closing_mps * kClosingHorizonS);
  }
  if (best) plan.free_ahead_m = std::min(plan.free_ahead_m, free_ahead(*best));
  if (!best && in.grid && in.free_space && !plan.oncoming && in.free_space_allowed &&
      (in.speed_mps < kStandingMps || in.free_space_going)) {
    plan.free_space_looked = true;
    // Held standing with no way between the walls: one in the laser's free space, beyond their
    // lines too (a side corridor's mouth, a niche), at the speed its clearance allows, back
    // between the walls by its end; held while under way along it. Only once held: on the move,
    // the way between the walls is often found again as what is ahead comes into view, and the
    // speed limit stops the robot short if not.
    const PassPlan held = plan;  // As it was: no way.
    FreeSpaceQuery q;
    q.pose = in.pose;
    q.heading_rad = in.heading_rad;
    q.line_m = in.line_m;
    // From standing it turns on the spot first, and may leave as steeply as when dodging.
    // Under way along such a way, still (else the way found standing is lost at the first step).
    const bool steep = in.speed_mps < kStandingMps || in.free_space_going;
    q.tan_steepest = std::tan(DegToRad(steep ? o.max_dodge_deg : o.max_pass_deg));
    // Back between the walls by the end of it, when they are seen (nearer the line than them,
    // where the line itself lies nearer a wall).
    const double keep = r + robot.side_margin_m;
    if (right) q.end_min_m = std::min(right->offset_m + keep, in.line_m);
    if (left) q.end_max_m = std::max(left->offset_m - keep, in.line_m);
    if (const std::optional<FreeSpacePath> path = PlanInFreeSpace(
            *in.grid, q, robot, o, *in.free_space, in.stopping, in.set_speed_mps)) {
      plan.gap = true;
      plan.free_space = true;
      plan.single_file = path->single_file;
      plan.clearance_speed_mps = path->speed_limit_mps;
      // A way that leaves more steeply than the robot faces is begun by turning on the spot to face
      // it (held at no speed, the controller turns it): driven round an arc instead, the robot
      // would cut inside the way planned, toward what it passes.
      const double leaves = std::atan2(path->AcrossAt(kFreeSpaceTrackM, in.free_space->step_m),
                                       kFreeSpaceTrackM);
      const bool face_first =
          in.speed_mps < kStandingMps && std::abs(WrapAngle(leaves + in.heading_rad)) > kFaceRad;
      if (face_first) plan.clearance_speed_mps = 0;
      // And no faster than the envelope along the way it faces now is clear for (turning toward
      // the way, or past it, it may point nearer a wall than the way does).
      const double reach = robot.radius_m + robot.front_clearance_m;
      const double free = EnvelopeFreeAlong(
          *in.grid, {in.pose.x_m, in.pose.y_m},
          {std::cos(in.pose.yaw_rad), std::sin(in.pose.yaw_rad)}, robot,
          reach + in.stopping.DistanceM(in.set_speed_mps));
      plan.clearance_speed_mps = std::min(
          plan.clearance_speed_mps, in.stopping.SpeedWithinM(free + kEnvelopeStepM - reach));
      // A way it can neither go along nor turn to face is no way: held with it, the robot
      // would stand for ever with nothing said; without it, the way is called blocked in time.
      const bool moves = face_first || plan.clearance_speed_mps >= 0.5 * in.free_space->crawl_mps;
      // Short of pass_clearance_m it is a narrow way (said so, and slowly).
      plan.narrow = path->clearance_m < o.pass_clearance_m - 1e-9;
      plan.steep = plan.steep || plan.narrow;
      plan.target_m = path->AcrossAt(kFreeSpaceTrackM, in.free_space->step_m) *
                      (kPassSteerLookaheadM / kFreeSpaceTrackM);
      plan.from_line_m = path->AcrossAt(kPassSteerLookaheadM, in.free_space->step_m) - in.line_m;
      // The way keeps the safety envelope clear along it (free_space.hpp): the controller's own
      // bound on turning toward a wall is not for it (it would hold the robot gentler than the
      // way, and it would fall behind it, toward what it passes).
      plan.left_wall_m.reset();
      plan.right_wall_m.reset();
      if (path->farthest_from_line_m < -0.01) plan.side = PassSide::kObstacleLeft;
      if (path->farthest_from_line_m > 0.01) plan.side = PassSide::kObstacleRight;
      if (moves) return plan;
      plan = held;
    }
  }
  if (!best) {
    plan.gap = false;
    plan.target_m = 0;  // Hold its lane; the speed limit stops it short.
    bool oncoming = false;
    for (const Obstacle& ob : obstacles) {
      if (ob.q.x > 0 && std::abs(ob.q.y) < r + o.pass_clearance_m && ob.person)
        plan.blocker_moving = true;
      oncoming = oncoming || ob.oncoming;
    }
    // Someone coming with no room to pass them: stand aside, as far to keep_side as the walls
    // allow, while slowing to wait for them.
    // The user keeps their room against the wall if they walk on that side.
    if (oncoming && hi >= lo) {
      const std::optional<Wall>& w = o.keep_side > 0 ? left : right;
      double aside = o.keep_side > 0 ? hi : lo;
      if (w && o.user_side == o.keep_side) {
        aside = o.keep_side > 0 ? std::min(hi, w->offset_m - user_reach)
                                : std::max(lo, w->offset_m + user_reach);
      }
      // Never across what it is beside or about to pass: stand aside only as far as the
      // things near it allow (else it can cut back across a box's corner).
      for (const Obstacle& ob : obstacles) {
        if (ob.oncoming || ob.q.x > kStandAsideNearM) continue;
        if (o.keep_side < 0 && ob.q.y < reach_half && ob.q.y > aside - r - o.pass_clearance_m) {
          aside = std::max(aside, std::min(0.0, ob.q.y + r + o.pass_clearance_m));
        }
        if (o.keep_side > 0 && ob.q.y > -reach_half && ob.q.y < aside + r + o.pass_clearance_m) {
          aside = std::min(aside, std::max(0.0, ob.q.y - r - o.pass_clearance_m));
        }
      }
      plan.target_m = aside;
    }
    plan.from_line_m = plan.target_m - in.line_m;
    return plan;
  }
  plan.target_m = *best;
  plan.from_line_m = *best - in.line_m;
  if (plan.from_line_m < -0.01) plan.side = PassSide::kObstacleLeft;
  if (plan.from_line_m > 0.01) plan.side = PassSide::kObstacleRight;
  return plan;
}

}  // namespace idog::nav
