// The likelihood field model of a laser return (Thrun, Burgard and Fox, Probabilistic Robotics,
// section 6.4; AMCL's "likelihood_field"): a return at a point is likely as the point is near a
// wall of the floor plan, p = z_hit * N(d; 0, sigma_hit) + z_rand / max_range, where d is the
// distance from the point to the nearest occupied cell. The z_rand part explains what the plan
// does not hold (people, a moved chair, a door since opened). Every cell's log p is worked out
// once, so that weighing a particle costs one look-up a return. Pure.
#pragma once

#include <vector>

#include <opencv2/core/types.hpp>

#include "nav_core/common/geometry.hpp"
#include "nav_core/common/status.hpp"
#include "nav_core/localize/floor_plan.hpp"

namespace idog::nav {

struct LikelihoodFieldOptions {
  // How far from a wall a return falls: the laser's noise, the plan's cell and the plan's own
  // error together. Metres, 0.01 to 1.
  double sigma_hit_m = 0.10;
  // Shares of returns that meet the plan's walls and that are anything at all, 0 to 1 each,
  // their sum at most 1 (the remainder is unexplained and counts for nothing).
  double z_hit = 0.90;
  double z_rand = 0.10;
  // The laser's range, metres (0.5 to 100): a random return is uniform over it.
  double max_range_m = 5.6;
  // Distances beyond this count as this far (metres, at least 3 sigma_hit, at most 10).
  double max_distance_m = 1.0;
  Status Validate() const;
};

class LikelihoodField {
 public:
  LikelihoodField(const FloorPlan& plan, const LikelihoodFieldOptions& options);

  // log p of one return at `point_in_map_frame`; a point outside the map is only random.
  float LogLikelihood(cv::Point2d point_in_map_frame) const {
    const int cx = static_cast<int>(std::floor((point_in_map_frame.x - origin_.x) * inv_res_));
    const int cy = static_cast<int>(std::floor((point_in_map_frame.y - origin_.y) * inv_res_));
    if (cx < 0 || cy < 0 || cx >= cols_ || cy >= rows_) return log_outside_;
    return log_p_[static_cast<std::size_t>(cy) * static_cast<std::size_t>(cols_) +
                  static_cast<std::size_t>(cx)];
  }
  // The sum of LogLikelihood over the returns (robot frame) seen from `pose` (map frame).
  double ScanLogLikelihood(const Pose2d& pose, const std::vector<cv::Point2f>& returns) const;
  // Metres from the point to the nearest occupied cell's centre (max_distance_m at most, and
  // max_distance_m outside the map).
  double DistanceToWall(cv::Point2d point_in_map_frame) const;
  // log p of a return exactly on a wall, and of one far from any.
  float best_log_likelihood() const { return log_best_; }
  float worst_log_likelihood() const { return log_outside_; }

 private:
  int cols_ = 0, rows_ = 0;
  double inv_res_ = 20;
  cv::Point2d origin_;
  std::vector<float> distance_m_;  // Per cell, row 0 = the bottom.
  std::vector<float> log_p_;
  float log_outside_ = 0, log_best_ = 0;
  double max_distance_m_ = 1.0;
};

}  // namespace idog::nav
