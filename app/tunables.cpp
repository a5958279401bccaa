#include "app/tunables.hpp"

#include <cmath>
#include <cstdio>

namespace idog::app {

const std::vector<Tunable>& Tunables() {
  using O = nav::ControlOptions;
  static const std::vector<Tunable> table = {
      {"control", "kp", 0, 100, false, "steering: proportional gain (paper 3.4)",
       [](const O& o) { return o.pid.kp; }, [](O& o, double v) { o.pid.kp = v; }},
      {"control", "ki", 0, 100, false, "steering: integral gain",
       [](const O& o) { return o.pid.ki; }, [](O& o, double v) { o.pid.ki = v; }},
      {"control", "kd", 0, 100, false, "steering: derivative gain",
       [](const O& o) { return o.pid.kd; }, [](O& o, double v) { o.pid.kd = v; }},
      {"control", "centering_gain", 0, 10, false, "how strongly it keeps to the corridor's middle",
       [](const O& o) { return o.centering_gain; }, [](O& o, double v) { o.centering_gain = v; }},
      {"safety", "front_clearance_m", 0.1, 3, false, "the safety envelope's length ahead (m)",
       [](const O& o) { return o.envelope.front_clearance_m; },
       [](O& o, double v) { o.envelope.front_clearance_m = v; }},
      {"safety", "side_margin_m", 0, 1, false, "the envelope's margin beside the robot (m)",
       [](const O& o) { return o.envelope.side_margin_m; },
       [](O& o, double v) { o.envelope.side_margin_m = v; }},
      {"safety", "threshold_points", 0, 600, true, "laser points inside the envelope that stop it",
       [](const O& o) { return static_cast<double>(o.envelope.threshold_points); },
       [](O& o, double v) { o.envelope.threshold_points = static_cast<int>(v); }},
  };
  return table;
}

const Tunable* FindTunable(const std::string& name) {
  for (const Tunable& t : Tunables())
    if (t.name() == name) return &t;
  return nullptr;
}

std::string TunableRefusal(const Tunable& t, double value) {
  char range[96];
  std::snprintf(range, sizeof range, "%g to %g", t.min, t.max);
  if (!std::isfinite(value)) return t.name() + " must be a number from " + range;
  if (value < t.min || value > t.max) return t.name() + " must be from " + range;
  if (t.integer && value != std::floor(value)) return t.name() + " must be a whole number";
  return "";
}

std::string TunableLine(const Tunable& t, double value) {
  char text[64];
  if (t.integer) {
    std::snprintf(text, sizeof text, "%.0f", value);
  } else {
    std::snprintf(text, sizeof text, "%.6g", value);
  }
  return t.key + " = " + text;
}

}  // namespace idog::app
