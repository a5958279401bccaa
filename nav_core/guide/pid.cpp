#include "nav_core/guide/pid.hpp"

#include <algorithm>

namespace idog::nav {

Status PidOptions::Validate() const {
  if (!(window_s > 0)) return Status::Error("control option 'window_s' must be more than 0 s");
  if (!(output_max > output_min)) {
    return Status::Error("control option 'output_max' must be greater than 'output_min'");
  }
  return Status::Ok();
}

double Pid::Update(std::chrono::nanoseconds now, double error) {
  double derivative = 0;
  if (last_time_ && now > *last_time_) {
    const double dt = std::chrono::duration<double>(now - *last_time_).count();
    // Trapezoid over the step.
    samples_.push_back({now, 0.5 * (error + last_error_) * dt});
    integral_ += samples_.back().area;
    derivative = (error - last_error_) / dt;
  }
  const auto window = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(options_.window_s));
  while (!samples_.empty() && samples_.front().at <= now - window) {
    integral_ -= samples_.front().area;
    samples_.pop_front();
  }
  if (samples_.empty()) integral_ = 0;  // No rounding drift once the window is empty.
  last_time_ = now;
  last_error_ = error;
  const double u = options_.kp * error + options_.ki * integral_ + options_.kd * derivative;
  return std::clamp(u, options_.output_min, options_.output_max);
}

void Pid::Reset() {
  samples_.clear();
  integral_ = 0;
  last_time_.reset();
  last_error_ = 0;
}

}  // namespace idog::nav
