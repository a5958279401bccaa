#include "accessibility/guide_voice.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace idog::access {

using nav::GuideReason;
using nav::GuideState;

std::string ReasonWords(GuideReason r) {
  switch (r) {
    case GuideReason::kUserStart:
      return "you asked me to start";
    case GuideReason::kAutostart:
      return "I was set to start by myself";
    case GuideReason::kUserStop:
      return "you asked me to stop";
    case GuideReason::kObstacleAhead:
      return "there is an obstacle ahead";
    case GuideReason::kPathClear:
      return "the way is clear";
    case GuideReason::kBlocked:
      return "the way is blocked";
    case GuideReason::kPathLost:
      return "I cannot see the corridor";
    case GuideReason::kPathFound:
      return "I can see the corridor again";
    case GuideReason::kBumper:
      return "I bumped into something";
    case GuideReason::kCliff:
      return "there is a step or a drop ahead";
    case GuideReason::kWheelDrop:
      return "I have been lifted";
    case GuideReason::kCameraStale:
      return "the camera stopped working";
    case GuideReason::kLidarStale:
      return "the laser scanner stopped working";
    case GuideReason::kBaseStale:
      return "the wheels stopped answering";
    case GuideReason::kRecovered:
      return "a problem was fixed, and I am waiting for you";
    case GuideReason::kCorridorEnds:
      return "the corridor ends here, and I am waiting to be told left or right";
  }
  return "of a problem";
}

Feedback ForTransition(const nav::GuideTransition& t, const MessageCatalogue& m,
                       std::optional<double> obstacle_y_m) {
  Feedback f;
  auto say = [&](MessageId id, Priority p, const std::string& earcon,
                 std::map<std::string, std::string> v = {}) {
    f.speech = Announcement{m.Format(id, v), p, "state", earcon, {}};
  };
  const std::map<std::string, std::string> reason = {{"reason", ReasonWords(t.reason)}};
  switch (t.reason) {
    case GuideReason::kUserStart:
    case GuideReason::kAutostart:
      say(MessageId::kGuiding, Priority::kNormal, "start");
      f.haptic = HapticCue::kStart;
      break;
    case GuideReason::kUserStop:
      say(MessageId::kPaused, Priority::kUrgent, "stop");
      f.haptic = HapticCue::kStop;
      break;
    case GuideReason::kObstacleAhead: {
      MessageId id = MessageId::kObstacleAhead;
      f.haptic = HapticCue::kStop;
      if (obstacle_y_m && *obstacle_y_m > 0.08) {
        id = MessageId::kObstacleLeft;
        f.haptic = HapticCue::kObstacleLeft;
      } else if (obstacle_y_m && *obstacle_y_m < -0.08) {
        id = MessageId::kObstacleRight;
        f.haptic = HapticCue::kObstacleRight;
      }
      say(id, Priority::kUrgent, "obstacle");
      break;
    }
    case GuideReason::kPathClear:
      say(MessageId::kPathClear, Priority::kNormal, "start");
      f.haptic = HapticCue::kStart;
      break;
    case GuideReason::kBlocked:
      say(MessageId::kBlocked, Priority::kUrgent, "stop");
      f.haptic = HapticCue::kStop;
      break;
    case GuideReason::kPathLost:
      say(MessageId::kPathLost, Priority::kUrgent, "stop");
      f.haptic = HapticCue::kStop;
      break;
    case GuideReason::kPathFound:
      say(MessageId::kPathFound, Priority::kNormal, "start");
      f.haptic = HapticCue::kStart;
      break;
    case GuideReason::kBumper:
      say(MessageId::kBump, Priority::kUrgent, "fault");
      f.haptic = HapticCue::kFault;
      break;
    case GuideReason::kCliff:
      say(MessageId::kCliff, Priority::kUrgent, "fault");
      f.haptic = HapticCue::kFault;
      break;
    case GuideReason::kWheelDrop:
      say(MessageId::kWheelDrop, Priority::kUrgent, "fault");
      f.haptic = HapticCue::kFault;
      break;
    case GuideReason::kCameraStale:
    case GuideReason::kLidarStale:
    case GuideReason::kBaseStale:
      // Which device, and that it is fixed, is said by the device voice
      // (accessibility/device_voice.hpp), once for each device whatever the state; here only
      // that the robot stopped, when it was moving.
      if (t.from == GuideState::kGuiding || t.from == GuideState::kAvoiding) {
        say(MessageId::kStopped, Priority::kUrgent, "fault");
      }
      f.haptic = HapticCue::kFault;
      break;
    case GuideReason::kRecovered:
      say(MessageId::kStoppedBecause, Priority::kNormal, "", reason);
      break;
    case GuideReason::kCorridorEnds:
      say(MessageId::kCorridorEnds, Priority::kNormal, "stop");
      f.haptic = HapticCue::kStop;
      break;
  }
  return f;
}

Feedback ForWayEvent(nav::WayEvent event, const MessageCatalogue& m) {
  Feedback f;
  auto say = [&](MessageId id, const char* earcon) {
    f.speech = Announcement{m.Text(id), Priority::kNormal, "way", earcon, {}};
  };
  switch (event) {
    case nav::WayEvent::kGoingAroundLeft:
      say(MessageId::kGoingAroundLeft, "obstacle");
      f.haptic = HapticCue::kTurnRight;  // Something on the left: the handle leads right.
      break;
    case nav::WayEvent::kGoingAroundRight:
      say(MessageId::kGoingAroundRight, "obstacle");
      f.haptic = HapticCue::kTurnLeft;
      break;
    case nav::WayEvent::kWaitingForPerson:
      say(MessageId::kWaitingToPass, "stop");
      f.haptic = HapticCue::kStop;
      break;
    case nav::WayEvent::kWaitingNoRoom:
      say(MessageId::kNoRoomToPass, "stop");
      f.haptic = HapticCue::kStop;
      break;
    case nav::WayEvent::kNarrowWay:
      say(MessageId::kNarrowWay, "obstacle");  // Words only: the handle is for turns here.
      break;
    case nav::WayEvent::kSingleFile:
      say(MessageId::kSingleFile, "obstacle");
      f.haptic = HapticCue::kFollowBehind;
      break;
    case nav::WayEvent::kBesideAgain:
      say(MessageId::kBesideAgain, "");
      f.haptic = HapticCue::kStart;
      break;
  }
  return f;
}

Feedback ForTurnEvent(nav::TurnEvent event, const MessageCatalogue& m) {
  Feedback f;
  auto say = [&](MessageId id, Priority p, const char* earcon) {
    f.speech = Announcement{m.Text(id), p, "turn", earcon, {}};
  };
  switch (event) {
    case nav::TurnEvent::kOpeningLeft:
      say(MessageId::kOpeningLeft, Priority::kChatty, "");
      break;
    case nav::TurnEvent::kOpeningRight:
      say(MessageId::kOpeningRight, Priority::kChatty, "");
      break;
    case nav::TurnEvent::kNextLeft:
      say(MessageId::kNextLeft, Priority::kNormal, "");
      f.haptic = HapticCue::kAck;
      break;
    case nav::TurnEvent::kNextRight:
      say(MessageId::kNextRight, Priority::kNormal, "");
      f.haptic = HapticCue::kAck;
      break;
    case nav::TurnEvent::kCancelled:
      say(MessageId::kTurnCancelled, Priority::kNormal, "");
      f.haptic = HapticCue::kAck;
      break;
    case nav::TurnEvent::kTurningLeft:
      say(MessageId::kTurningLeft, Priority::kNormal, "");
      f.haptic = HapticCue::kTurnLeft;  // The handle leads the way it goes.
      break;
    case nav::TurnEvent::kTurningRight:
      say(MessageId::kTurningRight, Priority::kNormal, "");
      f.haptic = HapticCue::kTurnRight;
      break;
    case nav::TurnEvent::kTurningAround:
      say(MessageId::kTurningAround, Priority::kNormal, "");
      f.haptic = HapticCue::kTurnLeft;
      break;
    case nav::TurnEvent::kTurned:
      break;
  }
  return f;
}

Announcement WhyAnswer(GuideState state, std::optional<GuideReason> reason,
                       const MessageCatalogue& m, std::optional<nav::WayEvent> waiting) {
  if (state == GuideState::kGuiding && waiting) {
    const char* words = *waiting == nav::WayEvent::kWaitingForPerson
                            ? "someone is in the way, and I am waiting for them to pass"
                            : "something is in the way, and there is no room to go round it";
    return {m.Format(MessageId::kWhy, {{"reason", words}}), Priority::kNormal, "why", "", {}};
  }
  if (state == GuideState::kGuiding || state == GuideState::kAvoiding || !reason) {
    if (state == GuideState::kIdle || !reason) {
      return {m.Text(MessageId::kReady), Priority::kNormal, "why", "", {}};
    }
    return {m.Text(MessageId::kWhyNothing), Priority::kNormal, "why", "", {}};
  }
  return {m.Format(MessageId::kWhy, {{"reason", ReasonWords(*reason)}}),
          Priority::kNormal,
          "why",
          "",
          {}};
}

SpeedSetting::SpeedSetting(double initial, double min, double max, double step)
    : value_(std::clamp(initial, min, max)), min_(min), max_(max), step_(step) {}

std::string SpeedSetting::Words(double mps) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.2f metres a second", mps);
  return buf;
}

Announcement SpeedSetting::Step(int direction, const MessageCatalogue& m) {
  const double next = std::round((value_ + direction * step_) / step_) * step_;
  if (next > max_ + 1e-9 || next < min_ - 1e-9) {
    return {m.Format(MessageId::kSpeedLimit, {{"speed", Words(value_)}}),
            Priority::kChatty,
            "speed",
            "button",
            {}};
  }
  value_ = next;
  return {
      m.Format(direction > 0 ? MessageId::kFaster : MessageId::kSlower, {{"speed", Words(value_)}}),
      Priority::kNormal,
      "speed",
      direction > 0 ? "speed_up" : "speed_down",
      {}};
}

Announcement SpeedSetting::Faster(const MessageCatalogue& m) { return Step(+1, m); }
Announcement SpeedSetting::Slower(const MessageCatalogue& m) { return Step(-1, m); }

}  // namespace idog::access
