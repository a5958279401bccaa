// `idog sim`: runs a scenario file in the simulator and reports the run as text or JSON, with an
// optional top-down plot (PNG) and camera video with the vision overlay (AVI).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace idog::app {

struct SimCommandArgs {
  // One scenario, or several: one journey through their worlds in order (SimRunOptions::then).
  std::vector<std::string> scenario_paths;
  std::optional<double> loop_hours;
  std::optional<std::uint64_t> random_seed;  // A generated world instead of a file.
  // With random_seed: the things are drawn on this map scenario's floor plan and route.
  std::optional<std::string> floor_plan_path;
  std::optional<std::string> save_scenario_path;  // Write the scenario run as a file.
  // The worlds' texture_seed instead of the files' own: what the camera sees of the same
  // walls and floor (and a corridor's doors, which only the camera sees), nothing else, to
  // see how a route depends on what vision answers.
  std::optional<std::uint64_t> texture_seed;
  std::optional<std::string> trace_path;   // Write the run's trace (one row a period) as CSV.
  std::optional<std::string> config_path;  // None: SimDefaultConfig().
  bool json = false;
  std::optional<std::string> plot_path;
  std::optional<std::string> video_path;
  bool realtime = false;
};

// 0 on a run without collision (and, for a journey or a soak, without getting stuck or a
// stream going late), 1 otherwise, 2 for a bad scenario file or an output that cannot be
// written.
int RunSimCommand(const SimCommandArgs& args, std::ostream& out, std::ostream& err);

}  // namespace idog::app
