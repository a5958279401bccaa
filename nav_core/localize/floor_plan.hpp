// A building's floor plan as the localizer sees it: where the robot can stand (free cells) and
// what the laser meets (occupied cells), on a square grid in the map frame (x east, y north,
// metres; cell (0, 0)'s lower-left corner at `origin`). A cell that is neither is unknown: the
// robot is never placed there, and a return there is explained only by the walls near it.
// Pure: built from masks the caller has read (map_server files are read by
// devices/sim/occupancy_map, which gives both masks).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

namespace idog::nav {

class FloorPlan {
 public:
  // `free_mask`, `occupied_mask`: CV_8UC1 of one size, non-zero = free / occupied, row 0 the
  // image's top row (largest y), as a map_server image is. A cell marked both is occupied.
  // resolution_m > 0. Broken preconditions abort (they are the loader's to check).
  FloorPlan(const cv::Mat& free_mask, const cv::Mat& occupied_mask, double resolution_m,
            cv::Point2d origin_m);

  int cols() const { return cols_; }
  int rows() const { return rows_; }
  double resolution_m() const { return res_; }
  cv::Point2d origin_m() const { return origin_; }

  // The cell holding p (column, row from the bottom); it may lie outside the map.
  cv::Point2i CellOf(cv::Point2d p) const;
  cv::Point2d CentreOf(cv::Point2i cell) const {
    return origin_ + cv::Point2d((cell.x + 0.5) * res_, (cell.y + 0.5) * res_);
  }
  bool InMap(cv::Point2i c) const { return c.x >= 0 && c.y >= 0 && c.x < cols_ && c.y < rows_; }
  // Outside the map is neither free nor occupied.
  bool Free(cv::Point2i c) const { return InMap(c) && state_[Index(c)] == kFree; }
  bool Occupied(cv::Point2i c) const { return InMap(c) && state_[Index(c)] == kOccupied; }
  bool FreeAt(cv::Point2d p) const { return Free(CellOf(p)); }

  // Every free cell, as an index row * cols + column (rising).
  const std::vector<std::int32_t>& free_cells() const { return free_cells_; }
  cv::Point2i CellAt(std::int32_t index) const { return {index % cols_, index / cols_}; }
  std::size_t Index(cv::Point2i c) const {
    return static_cast<std::size_t>(c.y) * static_cast<std::size_t>(cols_) +
           static_cast<std::size_t>(c.x);
  }

 private:
  static constexpr std::uint8_t kUnknown = 0, kFree = 1, kOccupied = 2;
  int cols_ = 0, rows_ = 0;
  double res_ = 0.05;
  cv::Point2d origin_;
  std::vector<std::uint8_t> state_;  // Row-major, row 0 = the bottom (smallest y).
  std::vector<std::int32_t> free_cells_;
};

}  // namespace idog::nav
