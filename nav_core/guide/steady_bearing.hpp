// Whether a direction measured again and again holds still. While the guide goes
// round things, the corridor's direction it steers by is held, and what vision and the walls
// say is let in only slowly or not at all: turned to pass, they are least sure. At a bend passed
// that way (a corridor that turns through an open hall full of furniture) the held direction
// then stays the old corridor's and leads into the hall. What
// tells a bend from a doubtful sight is that a corridor's direction stays put in the odometry
// frame as the robot turns and moves, and noise and things glimpsed do not: a measured
// direction that holds within a few degrees for a second and a half is the corridor's.
// Pure: time is an argument.
#pragma once

#include <deque>
#include <optional>

namespace idog::nav {

struct SteadyBearingOptions {
  double window_s = 1.5;      // How long the direction must hold.
  double max_spread_deg = 8;  // Within this, from the least to the most.
  int min_samples = 10;       // Measured this many times at least over the window.
};

class SteadyBearing {
 public:
  explicit SteadyBearing(const SteadyBearingOptions& options = {}) : options_(options) {}

  // A direction measured at t_s (radians, any turn: 2 pi apart are the same).
  void Add(double t_s, double yaw_rad);
  // Forget every sample (a turn begins: the old corridor's directions are not the new one's).
  void Clear() { samples_.clear(); }
  // The mean direction, in (-pi, pi], when the samples of the last window_s before now_s cover
  // at least 90% of it, number min_samples or more, and lie within max_spread_deg of each
  // other; otherwise none.
  std::optional<double> Steady(double now_s) const;

 private:
  struct Sample {
    double t_s, yaw_rad;
  };
  SteadyBearingOptions options_;
  std::deque<Sample> samples_;
};

}  // namespace idog::nav
