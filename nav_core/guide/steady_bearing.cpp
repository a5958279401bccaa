#include "nav_core/guide/steady_bearing.hpp"
#include "nav_core/common/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace idog::nav {
namespace {}  // namespace

void SteadyBearing::Add(double t_s, double yaw_rad) {
  if (!std::isfinite(t_s) || !std::isfinite(yaw_rad)) return;
  // Time goes forward; a sample from before the last is a clock gone back: start again.
  if (!samples_.empty() && t_s < samples_.back().t_s) samples_.clear();
  samples_.push_back({t_s, yaw_rad});
  while (samples_.front().t_s < t_s - options_.window_s) samples_.pop_front();
}

std::optional<double> SteadyBearing::Steady(double now_s) const {
  const double from = now_s - options_.window_s;
  // The samples in the window, each as a turn from the newest (so that +-pi is no seam).
  double lo = 0, hi = 0, sum = 0, first = now_s;
  int n = 0;
  if (samples_.empty()) return std::nullopt;
  const double ref = samples_.back().yaw_rad;
  for (const Sample& s : samples_) {
    if (s.t_s < from || s.t_s > now_s) continue;
    const double d = WrapAngle(s.yaw_rad - ref);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    sum += d;
    first = std::min(first, s.t_s);
    ++n;
  }
  if (n < std::max(1, options_.min_samples)) return std::nullopt;
  if (now_s - first < 0.9 * options_.window_s) return std::nullopt;
  if (hi - lo > DegToRad(options_.max_spread_deg)) return std::nullopt;
  return WrapAngle(ref + sum / n);
}

}  // namespace idog::nav
