// A PID controller whose integral covers only the last `window_s` seconds (the paper's
// integration window T, section 3.4), so an old error cannot keep steering the robot long after
// it is gone. Time comes in as an argument; the first update has no derivative.
#pragma once

#include <chrono>
#include <deque>
#include <optional>

#include "nav_core/common/status.hpp"

namespace idog::nav {

struct PidOptions {
  double kp = 1.6;        // Per unit of error.
  double ki = 0.2;        // Per unit of error-second.
  double kd = 0.15;       // Per unit of error per second.
  double window_s = 2.0;  // Integration window T, seconds, > 0.
  double output_min = -1.0;
  double output_max = 1.0;

  Status Validate() const;
};

class Pid {
 public:
  explicit Pid(const PidOptions& options) : options_(options) {}

  // The output for `error` at time `now`, clamped to the output limits.
  double Update(std::chrono::nanoseconds now, double error);
  void Reset();
  // New gains from now on (live tuning); the integral window and the limits stay.
  void set_gains(double kp, double ki, double kd) {
    options_.kp = kp;
    options_.ki = ki;
    options_.kd = kd;
  }
  // The integral over the window, error-seconds.
  double integral() const { return integral_; }

 private:
  struct Sample {
    std::chrono::nanoseconds at;
    double area;  // error x dt over the step ending at `at`.
  };
  PidOptions options_;
  std::deque<Sample> samples_;
  double integral_ = 0;
  std::optional<std::chrono::nanoseconds> last_time_;
  double last_error_ = 0;
};

}  // namespace idog::nav
