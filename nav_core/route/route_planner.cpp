#include "nav_core/route/route_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "nav_core/common/geometry.hpp"

namespace idog::nav {
namespace {

// A way's ends are joined to walkable floor at most this far away (a place written at a wall,
// a robot standing close to one).
constexpr double kJoinM = 1.0;
// Corners nearer each other than this are one turn (a corridor's corner drawn in two steps).
constexpr double kOneTurnM = 1.5;

double Distance(cv::Point2d a, cv::Point2d b) { return std::hypot(a.x - b.x, a.y - b.y); }

// Douglas-Peucker: the points of path[first..last] to keep so that none is farther than
// tolerance from the polyline through them.
void Simplify(const std::vector<cv::Point2d>& path, std::size_t first, std::size_t last,
              double tolerance, std::vector<bool>& keep) {
  if (last <= first + 1) return;
  const cv::Point2d a = path[first], b = path[last];
  const cv::Point2d ab = b - a;
  const double len = std::hypot(ab.x, ab.y);
  double worst = -1;
  std::size_t at = first;
  for (std::size_t i = first + 1; i < last; ++i) {
    const cv::Point2d ap = path[i] - a;
    const double d =
        len < 1e-9 ? std::hypot(ap.x, ap.y) : std::abs(ab.x * ap.y - ab.y * ap.x) / len;
    if (d > worst) {
      worst = d;
      at = i;
    }
  }
  if (worst <= tolerance) return;
  keep[at] = true;
  Simplify(path, first, at, tolerance, keep);
  Simplify(path, at, last, tolerance, keep);
}

double Heading(cv::Point2d from, cv::Point2d to) {
  return std::atan2(to.y - from.y, to.x - from.x);
}

}  // namespace

Status RouteOptions::Validate() const {
  if (!(clearance_m >= 0.1 && clearance_m <= 1)) {
    return Status::Error("clearance_m must be 0.1 to 1 metres");
  }
  if (!(prefer_m >= clearance_m && prefer_m <= 3)) {
    return Status::Error("prefer_m must be clearance_m to 3 metres");
  }
  if (!(centre_weight >= 0 && centre_weight <= 20))
    return Status::Error("centre_weight must be 0 to 20");
  if (!(simplify_m >= 0.05 && simplify_m <= 2))
    return Status::Error("simplify_m must be 0.05 to 2 metres");
  if (!(turn_deg >= 20 && turn_deg <= 170))
    return Status::Error("turn_deg must be 20 to 170 degrees");
  return Status::Ok();
}

void StraightenAndTurns(const std::vector<cv::Point2d>& path, double tolerance_m, double turn_rad,
                        std::vector<cv::Point2d>& corners, std::vector<RouteTurn>& turns) {
  corners.clear();
  turns.clear();
  if (path.empty()) return;
  std::vector<bool> keep(path.size(), false);
  keep.front() = keep.back() = true;
  Simplify(path, 0, path.size() - 1, tolerance_m, keep);
  std::vector<double> along_at;  // Along the path, for each corner.
  double along = 0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (i > 0) along += Distance(path[i - 1], path[i]);
    if (keep[i]) {
      corners.push_back(path[i]);
      along_at.push_back(along);
    }
  }
  // The heading change at each corner; corners close together are one turn (their changes
  // summed, at their middle), so that a corner cut in two steps is one turn, and a jog (a turn
  // and back again within a few metres) is none.
  std::size_t i = 1;
  while (i + 1 < corners.size()) {
    std::size_t j = i;
    while (j + 2 < corners.size() && Distance(corners[j], corners[j + 1]) < kOneTurnM) ++j;
    const double in = Heading(corners[i - 1], corners[i]);
    const double out = Heading(corners[j], corners[j + 1]);
    const double change = WrapAngle(out - in);
    if (std::abs(change) >= turn_rad) {
      RouteTurn t;
      t.at_m = (corners[i] + corners[j]) * 0.5;
      t.along_m = (along_at[i] + along_at[j]) / 2;
      t.angle_rad = change;
      turns.push_back(t);
    }
    i = j + 1;
  }
}

RoutePlanner::RoutePlanner(std::shared_ptr<const FloorPlan> plan, const RouteOptions& options)
    : plan_(std::move(plan)), options_(options) {
  const int cols = plan_->cols(), rows = plan_->rows();
  cv::Mat free_mask(rows, cols, CV_8UC1);
  for (int r = 0; r < rows; ++r) {
    std::uint8_t* row = free_mask.ptr<std::uint8_t>(r);
    for (int c = 0; c < cols; ++c) row[c] = plan_->Free({c, r}) ? 255 : 0;
  }
  cv::Mat cells;
  cv::distanceTransform(free_mask, cells, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const double res = plan_->resolution_m();
  room_m_.resize(static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows));
  cost_.resize(room_m_.size());
  const double span = std::max(1e-6, options_.prefer_m - options_.clearance_m);
  for (int r = 0; r < rows; ++r) {
    const float* d = cells.ptr<float>(r);
    for (int c = 0; c < cols; ++c) {
      const std::size_t i = plan_->Index({c, r});
      // From this cell's centre to the nearest cell that is not free floor, to its near face.
      const double room = std::max(0.0, d[c] * res - res / 2);
      room_m_[i] = static_cast<float>(room);
      cost_[i] = room < options_.clearance_m
                     ? 0.0f
                     : static_cast<float>(1.0 + options_.centre_weight *
                                                    std::max(0.0, options_.prefer_m - room) / span);
    }
  }
}

double RoutePlanner::RoomAt(cv::Point2d p) const {
  const cv::Point2i c = plan_->CellOf(p);
  return plan_->InMap(c) ? room_m_[plan_->Index(c)] : 0.0;
}

std::ptrdiff_t RoutePlanner::NearestWalkable(cv::Point2i cell) const {
  const int reach = static_cast<int>(std::ceil(kJoinM / plan_->resolution_m()));
  std::ptrdiff_t best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int dy = -reach; dy <= reach; ++dy) {
    for (int dx = -reach; dx <= reach; ++dx) {
      const cv::Point2i c{cell.x + dx, cell.y + dy};
      const double d2 = dx * dx + dy * dy;
      if (d2 > reach * reach || d2 >= best_d2 || !plan_->InMap(c)) continue;
      if (cost_[plan_->Index(c)] <= 0) continue;
      best_d2 = d2;
      best = static_cast<std::ptrdiff_t>(plan_->Index(c));
    }
  }
  return best;
}

Route RoutePlanner::Plan(cv::Point2d from_m, cv::Point2d to_m) const {
  Route route;
  const std::ptrdiff_t start = NearestWalkable(plan_->CellOf(from_m));
  const std::ptrdiff_t goal = NearestWalkable(plan_->CellOf(to_m));
  if (start < 0) {
    route.why = "where iDog is, there is no free floor with room to walk on the floor plan";
    return route;
  }
  if (goal < 0) {
    route.why = "the place is not on free floor with room to walk";
    return route;
  }
  const int cols = plan_->cols();
  const double res = plan_->resolution_m();
  std::vector<float> g(cost_.size(), std::numeric_limits<float>::infinity());
  std::vector<std::int32_t> came(cost_.size(), -1);
  std::vector<std::uint8_t> closed(cost_.size(), 0);
  const int gx = static_cast<int>(goal % cols), gy = static_cast<int>(goal / cols);
  // Octile distance at the least cost a cell can have: admissible, so the way found is the
  // cheapest.
  auto heuristic = [&](std::ptrdiff_t i) {
    const double dx = std::abs(static_cast<int>(i % cols) - gx);
    const double dy = std::abs(static_cast<int>(i / cols) - gy);
    return res * (std::max(dx, dy) + (std::numbers::sqrt2 - 1) * std::min(dx, dy));
  };
  using Entry = std::pair<double, std::ptrdiff_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  g[static_cast<std::size_t>(start)] = 0;
  open.push({heuristic(start), start});
  static constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  bool reached = false;
  while (!open.empty()) {
    const std::ptrdiff_t i = open.top().second;
    open.pop();
    if (closed[static_cast<std::size_t>(i)]) continue;
    closed[static_cast<std::size_t>(i)] = 1;
    if (i == goal) {
      reached = true;
      break;
    }
    const int x = static_cast<int>(i % cols), y = static_cast<int>(i / cols);
    for (int k = 0; k < 8; ++k) {
      const cv::Point2i c{x + kDx[k], y + kDy[k]};
      if (!plan_->InMap(c)) continue;
      const auto j = static_cast<std::ptrdiff_t>(plan_->Index(c));
      const float cj = cost_[static_cast<std::size_t>(j)];
      if (cj <= 0 || closed[static_cast<std::size_t>(j)]) continue;
      const double step = (k < 4 ? res : res * std::numbers::sqrt2) * 0.5 *
                          (cost_[static_cast<std::size_t>(i)] + cj);
      const double cand = g[static_cast<std::size_t>(i)] + step;
      if (cand < g[static_cast<std::size_t>(j)]) {
        g[static_cast<std::size_t>(j)] = static_cast<float>(cand);
        came[static_cast<std::size_t>(j)] = static_cast<std::int32_t>(i);
        open.push({cand + heuristic(j), j});
      }
    }
  }
  if (!reached) {
    route.why =
        "no way there on the floor plan with room to walk (a door shut, or a passage "
        "narrower than the robot needs)";
    return route;
  }
  for (std::ptrdiff_t i = goal; i >= 0; i = came[static_cast<std::size_t>(i)]) {
    route.path_m.push_back(plan_->CentreOf(plan_->CellAt(static_cast<std::int32_t>(i))));
    if (i == start) break;
  }
  std::reverse(route.path_m.begin(), route.path_m.end());
  for (std::size_t i = 1; i < route.path_m.size(); ++i) {
    route.length_m += Distance(route.path_m[i - 1], route.path_m[i]);
  }
  StraightenAndTurns(route.path_m, options_.simplify_m, DegToRad(options_.turn_deg),
                     route.corners_m, route.turns);
  route.found = true;
  return route;
}

}  // namespace idog::nav
