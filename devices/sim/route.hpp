// The shortest way across a floor plan for a disc: what a route in a map world is measured
// against (issue 13: at most 1.5 times the shortest free path).
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core/types.hpp>

#include "devices/sim/occupancy_map.hpp"

namespace idog::devices::sim {

struct FreePath {
  double length_m = 0;
  std::vector<cv::Point2d> points;  // Cell centres from `from` to `to`.
};

// Dijkstra over the 8-connected free cells whose centres are at least `clearance_m` from every
// solid cell (within a cell; so up to 8% longer than the any-angle shortest path). The start
// cell counts as free whatever its clearance. nullopt: no way there.
std::optional<FreePath> ShortestFreePath(const OccupancyGrid& map, cv::Point2d from, cv::Point2d to,
                                         double clearance_m);
// Its length alone.
std::optional<double> ShortestPath(const OccupancyGrid& map, cv::Point2d from, cv::Point2d to,
                                   double clearance_m);

}  // namespace idog::devices::sim
