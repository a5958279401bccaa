// `idog sim`: runs a scenario file in the simulator and reports the run as text or JSON, with an
// optional top-down plot (PNG) and camera video with the vision overlay (AVI).
#pragma once

#include <iosfwd>
#include <optional>
#include <string>

namespace idog::app {

struct SimCommandArgs {
  std::string scenario_path;
  std::optional<std::string> config_path;  // None: SimDefaultConfig().
  bool json = false;
  std::optional<std::string> plot_path;
  std::optional<std::string> video_path;
  bool realtime = false;
};

// 0 on a run without collision, 1 when the robot touched something, 2 for a bad scenario file
// or an output that cannot be written.
int RunSimCommand(const SimCommandArgs& args, std::ostream& out, std::ostream& err);

}  // namespace idog::app
