#include "accessibility/haptics.hpp"

#include <algorithm>

namespace idog::access {

const char* ToString(HapticCue c) {
  switch (c) {
    case HapticCue::kStart:
      return "start";
    case HapticCue::kStop:
      return "stop";
    case HapticCue::kObstacleLeft:
      return "obstacle left";
    case HapticCue::kObstacleRight:
      return "obstacle right";
    case HapticCue::kTurnLeft:
      return "turning left";
    case HapticCue::kTurnRight:
      return "turning right";
    case HapticCue::kFault:
      return "fault";
    case HapticCue::kAck:
      return "acknowledged";
    case HapticCue::kFollowBehind:
      return "follow behind";
  }
  return "?";
}

std::vector<Pulse> Pattern(HapticCue c) {
  // Firm = both motors; soft = the weak motor only.
  switch (c) {
    case HapticCue::kStart:
      return {{0.0, 0.6, 0, 400}};
    case HapticCue::kStop:
      return {{0.9, 0.9, 0, 150}, {0.9, 0.9, 250, 150}};
    case HapticCue::kObstacleLeft:
      return {{0.9, 0.6, 0, 350}, {0.9, 0.6, 450, 100}};
    case HapticCue::kObstacleRight:
      return {{0.9, 0.6, 0, 100}, {0.9, 0.6, 200, 350}};
    case HapticCue::kTurnLeft:
      return {{0.0, 0.4, 0, 80}};
    case HapticCue::kTurnRight:
      return {{0.0, 0.4, 0, 80}, {0.0, 0.4, 160, 80}};
    case HapticCue::kFault:
      return {{1.0, 1.0, 0, 200}, {1.0, 1.0, 300, 200}, {1.0, 1.0, 600, 200}};
    case HapticCue::kAck:
      return {{0.0, 0.5, 0, 40}};
    case HapticCue::kFollowBehind:
      return {{0.0, 0.6, 0, 220}, {0.0, 0.6, 350, 220}, {0.0, 0.6, 700, 220}};
  }
  return {};
}

int PatternLengthMs(const std::vector<Pulse>& p) {
  int end = 0;
  for (const Pulse& x : p) end = std::max(end, x.start_ms + x.length_ms);
  return end;
}

}  // namespace idog::access
