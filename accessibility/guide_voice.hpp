// What the user hears and feels for what the guide does (DESIGN.md, safety rules: a stop is
// announced once, with its reason, by speech and vibration; recovery is announced too), the
// answer to "why did you stop?", and the spoken speed steps.
#pragma once

#include <optional>
#include <string>

#include "accessibility/announcer.hpp"
#include "accessibility/haptics.hpp"
#include "accessibility/messages.hpp"
#include "nav_core/guide/guide_controller.hpp"
#include "nav_core/guide/guide_state.hpp"

namespace idog::access {

struct Feedback {
  std::optional<Announcement> speech;  // With its earcon.
  std::optional<HapticCue> haptic;
};

// Words for a reason, to fill {reason}: "there is an obstacle ahead", "you asked me to stop", in
// the catalogue's language; without one, the English (for the log and the JSON reports).
std::string ReasonWords(nav::GuideReason reason, const MessageCatalogue& messages);
std::string ReasonWords(nav::GuideReason reason);

// The feedback for a state change. `obstacle_y_m` (robot frame, + = left) tells left from right.
Feedback ForTransition(const nav::GuideTransition& t, const MessageCatalogue& messages,
                       std::optional<double> obstacle_y_m = std::nullopt);

// The feedback for the way past (issue 12): going around something on one side (and the
// handle's turn cue for the way the robot moves), or waiting.
Feedback ForWayEvent(nav::WayEvent event, const MessageCatalogue& messages);
// Junctions and turns (issue 13): what is said and felt for each (nothing for kTurned).
Feedback ForTurnEvent(nav::TurnEvent event, const MessageCatalogue& messages);

// "Why did you stop?": always an answer, from the state and the reason it was entered for, or,
// while guiding but held (no room to pass), what it is waiting for.
Announcement WhyAnswer(nav::GuideState state, std::optional<nav::GuideReason> reason,
                       const MessageCatalogue& messages,
                       std::optional<nav::WayEvent> waiting = std::nullopt);

// The guiding speed the user sets with the up and down buttons, in 0.05 m/s steps.
class SpeedSetting {
 public:
  SpeedSetting(double initial_mps, double min_mps, double max_mps, double step_mps = 0.05);
  Announcement Faster(const MessageCatalogue& messages);
  Announcement Slower(const MessageCatalogue& messages);
  double value_mps() const { return value_; }
  // "0.35 metres a second", in the catalogue's language.
  static std::string Words(double mps, const MessageCatalogue& messages);

 private:
  Announcement Step(int direction, const MessageCatalogue& messages);
  double value_, min_, max_, step_;
};

}  // namespace idog::access
