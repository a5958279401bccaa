#include <gtest/gtest.h>

#include "accessibility/command_map.hpp"
#include "accessibility/guide_voice.hpp"

namespace idog::access {
namespace {

using nav::GuideReason;
using nav::GuideState;

nav::GuideTransition T(GuideState from, GuideState to, GuideReason r) { return {{}, from, to, r}; }

TEST(GuideVoice, EveryStopIsAnnouncedUrgentlyWithItsReasonAndAVibration) {
  const MessageCatalogue m = MessageCatalogue::English();
  for (GuideReason r :
       {GuideReason::kUserStop, GuideReason::kObstacleAhead, GuideReason::kBlocked,
        GuideReason::kPathLost, GuideReason::kBumper, GuideReason::kCliff, GuideReason::kWheelDrop,
        GuideReason::kCameraStale, GuideReason::kLidarStale, GuideReason::kBaseStale}) {
    const Feedback f = ForTransition(T(GuideState::kGuiding, GuideState::kPaused, r), m);
    ASSERT_TRUE(f.speech) << nav::ToString(r);
    EXPECT_EQ(f.speech->priority, Priority::kUrgent) << nav::ToString(r);
    EXPECT_FALSE(f.speech->earcon.empty());
    EXPECT_TRUE(f.haptic) << nav::ToString(r);
    EXPECT_EQ(f.speech->text.find('{'), std::string::npos) << f.speech->text;
  }
  // Which device is the device voice's to say (device_voice_test.cpp); the transition says that
  // the robot stopped, and only when it was moving.
  EXPECT_EQ(ForTransition(T(GuideState::kGuiding, GuideState::kFault, GuideReason::kLidarStale), m)
                .speech->text,
            "Stopped.");
  for (GuideState from : {GuideState::kIdle, GuideState::kPaused, GuideState::kFault}) {
    const Feedback f = ForTransition(T(from, GuideState::kFault, GuideReason::kBaseStale), m);
    EXPECT_FALSE(f.speech) << f.speech->text;
    EXPECT_EQ(f.haptic, HapticCue::kFault);
  }
  // Recovery is announced too.
  const Feedback back =
      ForTransition(T(GuideState::kAvoiding, GuideState::kGuiding, GuideReason::kPathClear), m);
  EXPECT_EQ(back.speech->text, "The way is clear.");
  EXPECT_EQ(back.haptic, HapticCue::kStart);
}

TEST(GuideVoice, ObstaclesLeftAndRightAreToldApart) {
  const MessageCatalogue m = MessageCatalogue::English();
  const auto t = T(GuideState::kGuiding, GuideState::kAvoiding, GuideReason::kObstacleAhead);
  EXPECT_EQ(ForTransition(t, m, 0.2).speech->text, "Obstacle on the left.");
  EXPECT_EQ(ForTransition(t, m, 0.2).haptic, HapticCue::kObstacleLeft);
  EXPECT_EQ(ForTransition(t, m, -0.2).haptic, HapticCue::kObstacleRight);
  EXPECT_EQ(ForTransition(t, m, 0.0).speech->text, "Obstacle ahead.");
}

TEST(GuideVoice, WhyDidYouStopAlwaysHasAnAnswer) {
  const MessageCatalogue m = MessageCatalogue::English();
  EXPECT_EQ(WhyAnswer(GuideState::kPaused, GuideReason::kBlocked, m).text,
            "I stopped because the way is blocked.");
  EXPECT_EQ(WhyAnswer(GuideState::kFault, GuideReason::kBumper, m).text,
            "I stopped because I bumped into something.");
  EXPECT_EQ(WhyAnswer(GuideState::kGuiding, GuideReason::kUserStart, m).text,
            "I have not stopped.");
  EXPECT_FALSE(WhyAnswer(GuideState::kIdle, std::nullopt, m).text.empty());
}

TEST(GuideVoice, TheWayPastIsSaidWithTheSideAndFeltAsTheTurnTheHandleWillMake) {
  const MessageCatalogue m = MessageCatalogue::English();
  const Feedback left = ForWayEvent(nav::WayEvent::kGoingAroundLeft, m);
  EXPECT_EQ(left.speech->text, "Going around something on the left.");
  EXPECT_EQ(left.haptic, HapticCue::kTurnRight);  // Something on the left: it leads right.
  const Feedback right = ForWayEvent(nav::WayEvent::kGoingAroundRight, m);
  EXPECT_EQ(right.speech->text, "Going around something on the right.");
  EXPECT_EQ(right.haptic, HapticCue::kTurnLeft);
  EXPECT_EQ(ForWayEvent(nav::WayEvent::kWaitingForPerson, m).speech->text,
            "Waiting for someone to pass.");
  EXPECT_EQ(ForWayEvent(nav::WayEvent::kWaitingNoRoom, m).haptic, HapticCue::kStop);
  // "Why did you stop?" while held short, guiding: the real reason, not "I have not stopped".
  EXPECT_EQ(
      WhyAnswer(GuideState::kGuiding, GuideReason::kUserStart, m, nav::WayEvent::kWaitingForPerson)
          .text,
      "I stopped because someone is in the way, and I am waiting for them to pass.");
  EXPECT_EQ(
      WhyAnswer(GuideState::kGuiding, GuideReason::kUserStart, m, nav::WayEvent::kWaitingNoRoom)
          .text,
      "I stopped because something is in the way, and there is no room to go round it.");
  // A caregiver can reword them like any message.
  MessageCatalogue custom = MessageCatalogue::English();
  EXPECT_TRUE(
      custom.ParseOverrides("going_around_left = \"Left obstacle, stepping right.\"\n", "m.toml")
          .empty());
  EXPECT_EQ(ForWayEvent(nav::WayEvent::kGoingAroundLeft, custom).speech->text,
            "Left obstacle, stepping right.");
}

TEST(SpeedSetting, StepsOfFiveCentimetresSpokenAndLimited) {
  const MessageCatalogue m = MessageCatalogue::English();
  SpeedSetting s(0.35, 0.1, 0.5);
  EXPECT_EQ(s.Faster(m).text, "Faster, 0.4 metres a second.");
  EXPECT_NEAR(s.value_mps(), 0.40, 1e-9);
  s.Faster(m);
  s.Faster(m);
  EXPECT_NEAR(s.value_mps(), 0.50, 1e-9);
  EXPECT_EQ(s.Faster(m).text, "That is the limit, 0.5 metres a second.");
  EXPECT_NEAR(s.value_mps(), 0.50, 1e-9);
  EXPECT_EQ(s.Slower(m).text, "Slower, 0.45 metres a second.");
  EXPECT_EQ(s.Slower(m).earcon, "speed_down");
}

TEST(Deadman, GuidesOnlyWhileHeld) {
  HandleCommands h(CommandMap::Default(), /*deadman=*/true);
  const std::chrono::nanoseconds t{0};
  EXPECT_EQ(h.OnGesture({Button::kDeadman, GestureKind::kPress, 1, t}, false), UserAction::kStart);
  EXPECT_EQ(h.OnGesture({Button::kDeadman, GestureKind::kRelease, 1, t}, true), UserAction::kStop);
  // The main button's click does not start in dead-man mode; its press still stops.
  EXPECT_FALSE(h.OnGesture({Button::kMain, GestureKind::kClick, 1, t}, false));
  EXPECT_EQ(h.OnGesture({Button::kMain, GestureKind::kPress, 1, t}, true), UserAction::kStop);
}

}  // namespace
}  // namespace idog::access
