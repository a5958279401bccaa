// `idog selftest [--config FILE] [--json]`: a headless check of everything the config names, for
// the caregiver: the config; the camera (frames at the configured rate, not black); the laser
// (handshake, scan rate, sane ranges); the base (handshake, a sensor packet, the battery); the
// handle; audio (opens, speaks a test phrase); the vision pipeline on a reference image; a short
// closed-loop run in the simulator. Prints a readable report (or one JSON object), speaks the
// summary, and exits 0 only when every check passes (1 otherwise, 2 for an invalid config).
#pragma once

#include <iosfwd>
#include <string>

namespace idog::app {

// `daemon`: also the LCM bus of `idog daemon` (its key and its group), which `idog run` does
// not use.
int RunSelftest(const std::string& config_path, bool json, std::ostream& out, std::ostream& err,
                bool daemon = false);

struct Config;
// The live view's check (when [view] listen is set): it can listen there, serves its page to a
// request made here, and the token file, if any, is private and well formed. `detail` says
// what was found.
bool SelftestView(const Config& config, std::string& detail);

}  // namespace idog::app
