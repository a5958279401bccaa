// How the robot stops, one model for everything that plans a stop: the safety envelope's length
// (paper section 3.3), the way past's speed limits and the supervisor. It goes on for
// reaction_s at the speed it had (the control period and the sensors' latency), then brakes at
// decel_mps2. A planner that assumed a shorter stop than the envelope would drive into the
// envelope's brake.
#pragma once

#include <algorithm>
#include <cmath>

namespace idog::nav {

struct StoppingModel {
  double reaction_s = 0.3;
  double decel_mps2 = 0.5;

  // From speed v to standstill, metres.
  double DistanceM(double speed_mps) const {
    const double v = std::max(0.0, speed_mps);
    return v * reaction_s + v * v / (2.0 * decel_mps2);
  }
  // The fastest speed from which it stops within distance_m: v t + v^2 / (2 a) = d; 0 when
  // there is no room.
  double SpeedWithinM(double distance_m) const {
    if (!(distance_m > 0)) return 0;
    const double a = decel_mps2, t = reaction_s;
    return a * (-t + std::sqrt(t * t + 2 * distance_m / a));
  }
};

}  // namespace idog::nav
