#include "nav_core/localize/floor_plan.hpp"

#include <algorithm>
#include <cmath>

namespace idog::nav {

FloorPlan::FloorPlan(const cv::Mat& free_mask, const cv::Mat& occupied_mask, double resolution_m,
                     cv::Point2d origin_m)
    : cols_(free_mask.cols), rows_(free_mask.rows), res_(resolution_m), origin_(origin_m) {
  CV_Assert(free_mask.type() == CV_8UC1 && occupied_mask.type() == CV_8UC1);
  CV_Assert(free_mask.size() == occupied_mask.size() && resolution_m > 0);
  state_.assign(static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_), kUnknown);
  for (int r = 0; r < rows_; ++r) {
    // Image row 0 is the top; our row 0 is the bottom.
    const std::uint8_t* f = free_mask.ptr<std::uint8_t>(rows_ - 1 - r);
    const std::uint8_t* o = occupied_mask.ptr<std::uint8_t>(rows_ - 1 - r);
    for (int c = 0; c < cols_; ++c) {
      const std::uint8_t s = o[c] ? kOccupied : (f[c] ? kFree : kUnknown);
      state_[Index({c, r})] = s;
      if (s == kFree) free_cells_.push_back(r * cols_ + c);
    }
  }
}

cv::Point2i FloorPlan::CellOf(cv::Point2d p) const {
  const double gx = std::floor((p.x - origin_.x) / res_), gy = std::floor((p.y - origin_.y) / res_);
  auto clampi = [](double v) { return static_cast<int>(std::clamp(v, -1e9, 1e9)); };
  return {clampi(gx), clampi(gy)};
}

}  // namespace idog::nav
