// A floor plan for the simulator: an occupancy map in the ROS map_server format (a YAML file
// naming a PGM or PNG image; keys image, resolution, origin [x, y, yaw], negate,
// occupied_thresh, free_thresh, and optionally mode = trinary). Free cells are open floor;
// occupied and unknown cells are solid walls. The map frame is ROS REP 103's: x east, y north,
// metres; the image's lower-left corner is at `origin`, its row 0 is the top (largest y).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

namespace idog::devices::sim {

// Where a ray in the ground plane first enters a solid cell.
struct GridHit {
  double t = 0;         // Ray parameter (distance when the direction is a unit vector).
  cv::Point2i cell;     // The solid cell, (column, row from the bottom).
  bool x_face = false;  // It crossed a cell boundary of constant x (a wall facing east/west).
};

class OccupancyGrid {
 public:
  // `solid`: CV_8UC1, non-zero = solid, row 0 = the image's top row.
  OccupancyGrid(const cv::Mat& solid, double resolution_m, cv::Point2d origin_m);

  int cols() const { return cols_; }
  int rows() const { return rows_; }
  double resolution_m() const { return res_; }
  cv::Point2d origin_m() const { return origin_; }
  // The map's extent: lower-left and upper-right corners in the map frame.
  cv::Point2d max_m() const { return origin_ + cv::Point2d(cols_ * res_, rows_ * res_); }

  // The cell holding p (column, row from the bottom); may lie outside the map.
  cv::Point2i CellOf(cv::Point2d p) const;
  // Outside the map counts as solid.
  bool Solid(cv::Point2i cell) const;
  bool SolidAt(cv::Point2d p) const { return Solid(CellOf(p)); }
  // Exact distance from p to the nearest solid cell's boundary, metres (0 inside one); at most
  // about `cap_m` is searched, beyond which the answer is a lower bound no smaller than cap_m.
  double WallDistance(cv::Point2d p, double cap_m = 1.5) const;
  // A cell's centre's distance to the nearest solid cell's centre, metres (0 for a solid or
  // outside cell): a quick bound, within a cell of WallDistance.
  double CentreDistance(cv::Point2i cell) const;
  cv::Point2d CentreOf(cv::Point2i cell) const {
    return origin_ + cv::Point2d((cell.x + 0.5) * res_, (cell.y + 0.5) * res_);
  }
  // The first solid cell along origin + t * direction, 0 < t <= max_t (direction in metres per
  // unit t; it need not be a unit vector): Amanatides and Woo's grid traversal.
  std::optional<GridHit> Cast(cv::Point2d origin, cv::Point2d direction, double max_t) const;
  // A grey level for a wall cell, from the wall's direction there (smoothed over a few cells,
  // so that a wall drawn as a staircase of cells is shaded as the straight or curved wall it
  // is, and a corner shows as a change of shade).
  std::uint8_t WallShade(cv::Point2i cell) const;
  // The whole map as an 8-bit image for plots: free 235, solid 90, row 0 at the top.
  cv::Mat Picture() const;

 private:
  int cols_ = 0, rows_ = 0;
  double res_ = 0.05;
  cv::Point2d origin_;
  std::vector<std::uint8_t> solid_;   // Row-major, row 0 = the bottom (smallest y).
  std::vector<std::uint8_t> padded_;  // solid_ in a ring of solid cells, (cols_ + 2) a row.
  // The solid cells (the ring's among them) with a free cell beside them: their columns, rising,
  // row r's (r = -1 .. rows_) from edge_x_[edge_start_[r + 1]] to before edge_start_[r + 2].
  std::vector<int> edge_x_;
  std::vector<std::size_t> edge_start_;
  std::vector<std::uint8_t> shade_;  // Per cell, for solid cells next to free ones.
  cv::Mat coarse_;                   // CV_32F, distance in cells from a free cell's centre to
                                     // the nearest solid cell's centre (row 0 = the bottom).
};

struct MapLoad {
  std::shared_ptr<const OccupancyGrid> map;
  // The image read as map_server reads it, CV_8UC1 with row 0 the image's top, non-zero where a
  // cell is free (occupancy below free_thresh) and where it is occupied (above occupied_thresh);
  // neither is unknown. With resolution and origin: what the localizer's FloorPlan is made of.
  cv::Mat free_mask, occupied_mask;
  double resolution_m = 0;
  cv::Point2d origin_m;
  std::vector<std::string> errors;  // "FILE:LINE: message", one per problem.
};

// Reads a map_server YAML file and its image (path relative to the YAML file's folder).
// Refused with a clear error: YAML that does not parse, missing or mistyped keys, unknown keys,
// a resolution outside 0.005..1 m, thresholds outside 0..1 or free >= occupied, a rotated
// origin (yaw != 0), an image that is missing, unreadable or larger than 20000 cells a side,
// and a map with no free cell.
MapLoad LoadOccupancyMap(const std::string& yaml_path);

}  // namespace idog::devices::sim
