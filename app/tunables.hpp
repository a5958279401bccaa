// The settings a caregiver or an engineer may change while iDog runs (the live view's tuning,
// paper figure 7's sliders), with the ranges the config file allows for them. This table is the
// one place those ranges live: the config reader (app/config.cpp) and the controller's live
// tuning both take them from here.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "nav_core/guide/guide_controller.hpp"

namespace idog::app {

struct Tunable {
  std::string section;  // The config table: "control" or "safety".
  std::string key;      // The key in it.
  double min = 0, max = 0;
  bool integer = false;
  std::string what;  // For a person: what it changes.
  std::function<double(const nav::ControlOptions&)> get;
  std::function<void(nav::ControlOptions&, double)> set;
  std::string name() const { return section + "." + key; }
};

const std::vector<Tunable>& Tunables();
// The tunable called "section.key", or none.
const Tunable* FindTunable(const std::string& name);
// Why `value` cannot be given to `t` ("" when it can): out of range, not a whole number, not
// finite.
std::string TunableRefusal(const Tunable& t, double value);
// The config line for the value, as a caregiver would paste it under [section]: "kp = 1.5".
std::string TunableLine(const Tunable& t, double value);

}  // namespace idog::app
