// `idog vp`: runs the vanishing-point estimator on image files and reports each one, as text
// for a person or as one JSON object per line for programs, optionally writing overlays.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "nav_core/vision/vanishing_point_options.hpp"

namespace idog::app {

struct VpCommandArgs {
  std::vector<std::string> images;         // Paths as the user gave them.
  bool json = false;                       // One JSON object per image per line on `out`.
  std::optional<std::string> overlay_dir;  // Write <stem>.vp.png overlays here.
  bool sequence = false;                   // Images are frames of one video (temporal median).
  nav::VpOptions options = nav::VpOptions::Default();
};

// Exit statuses: 0 all images read (found or not), 3 some image could not be read, 2 bad
// arguments or an overlay folder that cannot be written. Never throws.
constexpr int kExitOk = 0;
constexpr int kExitUsage = 2;
constexpr int kExitUnreadable = 3;

int RunVpCommand(const VpCommandArgs& args, std::ostream& out, std::ostream& err);

}  // namespace idog::app
