#include "devices/sim/route.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>

namespace idog::devices::sim {

std::optional<FreePath> ShortestFreePath(const OccupancyGrid& map, cv::Point2d from, cv::Point2d to,
                                         double clearance_m) {
  const int cols = map.cols(), rows = map.rows();
  const double res = map.resolution_m();
  const cv::Point2i a = map.CellOf(from), b = map.CellOf(to);
  auto inside = [&](cv::Point2i c) { return c.x >= 0 && c.y >= 0 && c.x < cols && c.y < rows; };
  if (!inside(a) || !inside(b)) return std::nullopt;
  auto index = [&](cv::Point2i c) {
    return static_cast<std::size_t>(c.y) * static_cast<std::size_t>(cols) +
           static_cast<std::size_t>(c.x);
  };
  // A cell's boundary is within 0.71 cells of its centre's distance: that much is taken off.
  auto passable = [&](cv::Point2i c) {
    return !map.Solid(c) && map.CentreDistance(c) - 0.71 * res >= clearance_m;
  };
  if (!passable(b)) return std::nullopt;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::vector<float> dist(static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows), kInf);
  std::vector<std::int32_t> prev(dist.size(), -1);
  using Item = std::pair<float, std::int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[index(a)] = 0;
  open.push({0.0f, static_cast<std::int32_t>(index(a))});
  const int dx[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  const float step[8] = {1, 1, 1, 1, 1.41421356f, 1.41421356f, 1.41421356f, 1.41421356f};
  const std::size_t goal = index(b);
  while (!open.empty()) {
    const auto [d, i] = open.top();
    open.pop();
    const auto ui = static_cast<std::size_t>(i);
    if (d > dist[ui]) continue;
    if (ui == goal) break;
    const cv::Point2i c(static_cast<int>(ui % static_cast<std::size_t>(cols)),
                        static_cast<int>(ui / static_cast<std::size_t>(cols)));
    for (int k = 0; k < 8; ++k) {
      const cv::Point2i n(c.x + dx[k], c.y + dy[k]);
      if (!inside(n) || !passable(n)) continue;
      // No cutting a corner between two cells that are not both passable.
      if (k >= 4 && (!passable({c.x + dx[k], c.y}) || !passable({c.x, c.y + dy[k]}))) continue;
      const std::size_t ni = index(n);
      const float nd = d + step[k];
      if (nd < dist[ni]) {
        dist[ni] = nd;
        prev[ni] = i;
        open.push({nd, static_cast<std::int32_t>(ni)});
      }
    }
  }
  if (dist[goal] == kInf) return std::nullopt;
  FreePath path;
  path.length_m = dist[goal] * res;
  for (std::int32_t i = static_cast<std::int32_t>(goal); i >= 0;
       i = prev[static_cast<std::size_t>(i)]) {
    const auto ui = static_cast<std::size_t>(i);
    path.points.push_back(map.CentreOf({static_cast<int>(ui % static_cast<std::size_t>(cols)),
                                        static_cast<int>(ui / static_cast<std::size_t>(cols))}));
  }
  std::reverse(path.points.begin(), path.points.end());
  return path;
}

std::optional<double> ShortestPath(const OccupancyGrid& map, cv::Point2d from, cv::Point2d to,
                                   double clearance_m) {
  const std::optional<FreePath> p = ShortestFreePath(map, from, to, clearance_m);
  if (!p) return std::nullopt;
  return p->length_m;
}

}  // namespace idog::devices::sim
