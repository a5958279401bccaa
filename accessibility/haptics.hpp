// The handle's vibration vocabulary (DESIGN.md): a few patterns a user tells apart by feel.
// Each is a short sequence of pulses on the two rumble motors (strong = low-frequency, weak =
// high-frequency), every pulse with its own length, so that nothing keeps vibrating if a
// message is lost. Left and right are told by rhythm, not by motor, since a handle may have one.
//
//   start ............ one long soft pulse          stop ........... two firm pulses
//   obstacle left .... long, short (firm)           obstacle right . short, long (firm)
//   turning left ..... one short soft pulse         turning right .. two short soft pulses
//   fault ............ three firm pulses            acknowledged ... one tick
#pragma once

#include <vector>

namespace idog::access {

enum class HapticCue {
  kStart,
  kStop,
  kObstacleLeft,
  kObstacleRight,
  kTurnLeft,
  kTurnRight,
  kFault,
  kAck,
  kFollowBehind,  // Single file: three slow soft pulses.
};
const char* ToString(HapticCue cue);

struct Pulse {
  double strong = 0;  // 0..1, the strong (low-frequency) motor.
  double weak = 0;    // 0..1, the weak (high-frequency) motor.
  int start_ms = 0;   // From the start of the pattern.
  int length_ms = 0;
};

std::vector<Pulse> Pattern(HapticCue cue);
// Total length of a pattern, ms.
int PatternLengthMs(const std::vector<Pulse>& pattern);

}  // namespace idog::access
