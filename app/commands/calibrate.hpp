// `idog calibrate`: measures what the config's calibration keys hold, from the sensors, and
// prints the config lines (nav_core/laser/calibration.hpp has the method). The robot stands in
// a straight corridor, along it, with 1.5 m free ahead; it stands still, drives 1 m straight on,
// turns 12 degrees left and right and back. Forward moves pass the supervisor's gate (the
// safety envelope, fresh scans and base), as the guide's do.
//   --scenario FILE: in the simulated world (virtual time), the scenario's camera and laser as
//   the hardware, the config's calibration as what iDog believes (a caregiver's rehearsal,
//   and the test: a laser turned 3 degrees and a camera tilted 5 are found within 0.5).
//   Otherwise: the config's devices, in real time, with the base's guardian.
#pragma once

#include <optional>
#include <ostream>
#include <string>

namespace idog::app {

struct CalibrateArgs {
  std::string config_path;    // "" with a scenario: every default.
  std::string scenario_path;  // "" = the config's real devices.
  bool json = false;
};

// Exit status: 0 measured, 1 could not (said why), 2 the config or scenario is wrong.
int RunCalibrate(const CalibrateArgs& args, std::ostream& out, std::ostream& log);

}  // namespace idog::app
