// A shipped scenario by name (config/scenarios/NAME.toml), for the benchmarks; a file that does
// not load ends the benchmark with its errors.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

#include "devices/sim/scenario.hpp"

namespace idog::bench {

inline devices::sim::Scenario ShippedScenario(const std::string& name) {
  const std::string path = std::string(IDOG_SOURCE_DIR) + "/config/scenarios/" + name + ".toml";
  devices::sim::ScenarioLoad l = devices::sim::LoadScenario(path);
  if (!l.scenario) {
    for (const std::string& e : l.errors) std::fprintf(stderr, "%s\n", e.c_str());
    std::abort();
  }
  return *l.scenario;
}

}  // namespace idog::bench
