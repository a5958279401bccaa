#include "nav_core/localize/likelihood_field.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

namespace idog::nav {

Status LikelihoodFieldOptions::Validate() const {
  if (!(sigma_hit_m >= 0.01 && sigma_hit_m <= 1.0)) {
    return Status::Error("sigma_hit_m must be 0.01 to 1 metres");
  }
  if (!(z_hit >= 0 && z_hit <= 1)) return Status::Error("z_hit must be 0 to 1");
  if (!(z_rand > 0 && z_rand <= 1)) return Status::Error("z_rand must be above 0 and at most 1");
  if (!(z_hit + z_rand <= 1 + 1e-9)) return Status::Error("z_hit + z_rand must be at most 1");
  if (!(max_range_m >= 0.5 && max_range_m <= 100)) {
    return Status::Error("max_range_m must be 0.5 to 100 metres");
  }
  if (!(max_distance_m >= 3 * sigma_hit_m && max_distance_m <= 10)) {
    return Status::Error("max_distance_m must be 3 sigma_hit_m to 10 metres");
  }
  return Status::Ok();
}

LikelihoodField::LikelihoodField(const FloorPlan& plan, const LikelihoodFieldOptions& o)
    : cols_(plan.cols()),
      rows_(plan.rows()),
      inv_res_(1.0 / plan.resolution_m()),
      origin_(plan.origin_m()),
      max_distance_m_(o.max_distance_m) {
  // Distance from every cell's centre to the nearest occupied cell's centre: the transform
  // measures to the nearest zero, so occupied cells are the zeros.
  cv::Mat not_occupied(rows_, cols_, CV_8UC1);
  for (int r = 0; r < rows_; ++r) {
    std::uint8_t* row = not_occupied.ptr<std::uint8_t>(r);
    for (int c = 0; c < cols_; ++c) row[c] = plan.Occupied({c, r}) ? 0 : 255;
  }
  cv::Mat cells;
  cv::distanceTransform(not_occupied, cells, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const double gauss_norm = 1.0 / (o.sigma_hit_m * std::sqrt(2 * std::numbers::pi));
  const double rand_density = o.z_rand / o.max_range_m;
  log_outside_ = static_cast<float>(std::log(rand_density));
  log_best_ = static_cast<float>(std::log(o.z_hit * gauss_norm + rand_density));
  distance_m_.resize(static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_));
  log_p_.resize(distance_m_.size());
  for (int r = 0; r < rows_; ++r) {
    const float* d = cells.ptr<float>(r);
    for (int c = 0; c < cols_; ++c) {
      const double dm = std::min(static_cast<double>(d[c]) / inv_res_, o.max_distance_m);
      const std::size_t i = static_cast<std::size_t>(r) * static_cast<std::size_t>(cols_) +
                            static_cast<std::size_t>(c);
      distance_m_[i] = static_cast<float>(dm);
      const double z = dm / o.sigma_hit_m;
      log_p_[i] = static_cast<float>(
          std::log(o.z_hit * gauss_norm * std::exp(-0.5 * z * z) + rand_density));
    }
  }
}

double LikelihoodField::ScanLogLikelihood(const Pose2d& pose,
                                          const std::vector<cv::Point2f>& returns) const {
  const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
  // The returns straight into cell coordinates: one multiply-add pair a return.
  const double ox = (pose.x_m - origin_.x) * inv_res_, oy = (pose.y_m - origin_.y) * inv_res_;
  const double cr = c * inv_res_, sr = s * inv_res_;
  double sum = 0;
  for (const cv::Point2f& p : returns) {
    const double gx = ox + cr * p.x - sr * p.y, gy = oy + sr * p.x + cr * p.y;
    if (!(gx >= 0 && gy >= 0 && gx < cols_ && gy < rows_)) {
      sum += log_outside_;
      continue;
    }
    sum += log_p_[static_cast<std::size_t>(gy) * static_cast<std::size_t>(cols_) +
                  static_cast<std::size_t>(gx)];
  }
  return sum;
}

double LikelihoodField::DistanceToWall(cv::Point2d p) const {
  const int cx = static_cast<int>(std::floor((p.x - origin_.x) * inv_res_));
  const int cy = static_cast<int>(std::floor((p.y - origin_.y) * inv_res_));
  if (cx < 0 || cy < 0 || cx >= cols_ || cy >= rows_) {
    return max_distance_m_;
  }
  return distance_m_[static_cast<std::size_t>(cy) * static_cast<std::size_t>(cols_) +
                     static_cast<std::size_t>(cx)];
}

}  // namespace idog::nav
