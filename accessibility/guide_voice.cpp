#include "accessibility/guide_voice.hpp"

#include <algorithm>
#include <cmath>

namespace idog::access {

using nav::GuideReason;
using nav::GuideState;

namespace {

MessageId ReasonMessage(GuideReason r) {
  switch (r) {
    case GuideReason::kUserStart:
      return MessageId::kReasonUserStart;
    case GuideReason::kAutostart:
      return MessageId::kReasonAutostart;
    case GuideReason::kUserStop:
      return MessageId::kReasonUserStop;
    case GuideReason::kObstacleAhead:
      return MessageId::kReasonObstacleAhead;
    case GuideReason::kPathClear:
      return MessageId::kReasonPathClear;
    case GuideReason::kBlocked:
      return MessageId::kReasonBlocked;
    case GuideReason::kPathLost:
      return MessageId::kReasonPathLost;
    case GuideReason::kPathFound:
      return MessageId::kReasonPathFound;
    case GuideReason::kBumper:
      return MessageId::kReasonBumper;
    case GuideReason::kCliff:
      return MessageId::kReasonCliff;
    case GuideReason::kWheelDrop:
      return MessageId::kReasonWheelDrop;
    case GuideReason::kCameraStale:
      return MessageId::kReasonCameraStale;
    case GuideReason::kLidarStale:
      return MessageId::kReasonLidarStale;
    case GuideReason::kBaseStale:
      return MessageId::kReasonBaseStale;
    case GuideReason::kRecovered:
      return MessageId::kReasonRecovered;
    case GuideReason::kNoRoomToTurn:
      return MessageId::kReasonNoRoomToTurn;
    case GuideReason::kCorridorEnds:
      break;
  }
  return MessageId::kReasonCorridorEnds;
}

}  // namespace

std::string ReasonWords(GuideReason r, const MessageCatalogue& messages) {
  return messages.Text(ReasonMessage(r));
}

std::string ReasonWords(GuideReason r) {
  static const MessageCatalogue english = MessageCatalogue::English();
  return ReasonWords(r, english);
}

Feedback ForTransition(const nav::GuideTransition& t, const MessageCatalogue& m,
                       std::optional<double> obstacle_y_m) {
  Feedback f;
  auto say = [&](MessageId id, Priority p, const std::string& earcon,
                 std::map<std::string, std::string> v = {}) {
    f.speech = Announcement{m.Format(id, v), p, "state", earcon, {}};
  };
  const std::map<std::string, std::string> reason = {{"reason", ReasonWords(t.reason, m)}};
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
    case GuideReason::kNoRoomToTurn:
      say(MessageId::kNoRoomToTurn, Priority::kUrgent, "stop");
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
    case nav::TurnEvent::kTurnRoundFurtherOn:
      say(MessageId::kTurnRoundFurtherOn, Priority::kNormal, "");
      break;
    case nav::TurnEvent::kTurned:
      break;
  }
  return f;
}

Announcement WhyAnswer(GuideState state, std::optional<GuideReason> reason,
                       const MessageCatalogue& m, std::optional<nav::WayEvent> waiting) {
  if (state == GuideState::kGuiding && waiting) {
    const MessageId words = *waiting == nav::WayEvent::kWaitingForPerson
                                ? MessageId::kReasonWaitingForPerson
                                : MessageId::kReasonWaitingNoRoom;
    return {
        m.Format(MessageId::kWhy, {{"reason", m.Text(words)}}), Priority::kNormal, "why", "", {}};
  }
  if (state == GuideState::kGuiding || state == GuideState::kAvoiding || !reason) {
    if (state == GuideState::kIdle || !reason) {
      return {m.Text(MessageId::kReady), Priority::kNormal, "why", "", {}};
    }
    return {m.Text(MessageId::kWhyNothing), Priority::kNormal, "why", "", {}};
  }
  return {m.Format(MessageId::kWhy, {{"reason", ReasonWords(*reason, m)}}),
          Priority::kNormal,
          "why",
          "",
          {}};
}

SpeedSetting::SpeedSetting(double initial, double min, double max, double step)
    : value_(std::clamp(initial, min, max)), min_(min), max_(max), step_(step) {}

std::string SpeedSetting::Words(double mps, const MessageCatalogue& m) {
  return m.Format(MessageId::kSpeedWords, {{"value", m.Number(mps, 2)}});
}

Announcement SpeedSetting::Step(int direction, const MessageCatalogue& m) {
  const double next = std::round((value_ + direction * step_) / step_) * step_;
  if (next > max_ + 1e-9 || next < min_ - 1e-9) {
    return {m.Format(MessageId::kSpeedLimit, {{"speed", Words(value_, m)}}),
            Priority::kChatty,
            "speed",
            "button",
            {}};
  }
  value_ = next;
  return {m.Format(direction > 0 ? MessageId::kFaster : MessageId::kSlower,
                   {{"speed", Words(value_, m)}}),
          Priority::kNormal,
          "speed",
          direction > 0 ? "speed_up" : "speed_down",
          {}};
}

Announcement SpeedSetting::Faster(const MessageCatalogue& m) { return Step(+1, m); }
Announcement SpeedSetting::Slower(const MessageCatalogue& m) { return Step(-1, m); }

}  // namespace idog::access
