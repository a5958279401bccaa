#include <chrono>

#include <gtest/gtest.h>

#include "accessibility/announcer.hpp"
#include "accessibility/haptics.hpp"
#include "accessibility/messages.hpp"

namespace idog::access {
namespace {

std::chrono::nanoseconds S(double s) {
  return std::chrono::nanoseconds(static_cast<long long>(s * 1e9));
}

TEST(Announcer, UrgentInterruptsALowerMessageAtOnce) {
  Announcer a;
  EXPECT_EQ(a.Push(S(0), {"Speed 0.3 metres a second. Battery 80 percent.", Priority::kChatty,
                          "status", ""}),
            Announcer::Decision::kQueued);
  ASSERT_TRUE(a.Next(S(0)));
  EXPECT_EQ(a.Push(S(0.5), {"Obstacle ahead.", Priority::kUrgent, "obstacle", ""}),
            Announcer::Decision::kInterrupt);
  a.Finished();  // The speaker stopped the chatty one.
  const auto next = a.Next(S(0.5));
  ASSERT_TRUE(next);
  EXPECT_EQ(next->text, "Obstacle ahead.");
}

TEST(Announcer, UrgentWaitsForAnotherUrgent) {
  Announcer a;
  a.Push(S(0), {"Stopped: bump.", Priority::kUrgent, "state", ""});
  a.Next(S(0));
  EXPECT_EQ(a.Push(S(0.1), {"Obstacle ahead.", Priority::kUrgent, "obstacle", ""}),
            Announcer::Decision::kQueued);
}

TEST(Announcer, NothingIsSaidTwiceWithoutCause) {
  Announcer a;
  EXPECT_EQ(a.Push(S(0), {"Obstacle ahead.", Priority::kUrgent, "obstacle", ""}),
            Announcer::Decision::kQueued);
  a.Next(S(0));
  a.Finished();
  EXPECT_EQ(a.Push(S(2), {"Obstacle ahead.", Priority::kUrgent, "obstacle", ""}),
            Announcer::Decision::kDropped);
  EXPECT_EQ(a.Push(S(3), {"The way is clear.", Priority::kNormal, "obstacle", ""}),
            Announcer::Decision::kQueued);
  EXPECT_EQ(a.Push(S(4), {"Obstacle ahead.", Priority::kUrgent, "obstacle", ""}),
            Announcer::Decision::kQueued);
  // After a long time the same news may be told again.
  Announcer b;
  b.Push(S(0), {"Battery 20 percent.", Priority::kNormal, "battery", ""});
  EXPECT_EQ(b.Push(S(40), {"Battery 20 percent.", Priority::kNormal, "battery", ""}),
            Announcer::Decision::kQueued);
}

TEST(Announcer, ANewerMessageOnATopicReplacesAWaitingOne) {
  Announcer a;
  a.Push(S(0), {"Guiding.", Priority::kNormal, "x", ""});
  a.Next(S(0));  // Speaking.
  a.Push(S(0.1), {"Faster, 0.4.", Priority::kNormal, "speed", ""});
  a.Push(S(0.2), {"Faster, 0.45.", Priority::kNormal, "speed", ""});
  EXPECT_EQ(a.waiting(), 1u);
  a.Finished();
  EXPECT_EQ(a.Next(S(1))->text, "Faster, 0.45.");
}

TEST(Announcer, ChattyMessagesAreRateLimitedAndOrderedLast) {
  Announcer a;
  a.Push(S(0), {"Speed 0.3.", Priority::kChatty, "status1", ""});
  EXPECT_EQ(a.Push(S(0.5), {"Speed 0.35.", Priority::kChatty, "status2", ""}),
            Announcer::Decision::kDropped);
  a.Push(S(0.6), {"Guiding.", Priority::kNormal, "state", ""});
  EXPECT_EQ(a.Next(S(0.6))->text, "Guiding.");  // Normal before chatty.
}

TEST(Announcer, MutedSpeaksOnlyUrgentMessages) {
  Announcer a;
  a.SetMuted(true);
  EXPECT_EQ(a.Push(S(0), {"Guiding.", Priority::kNormal, "state", ""}),
            Announcer::Decision::kDropped);
  EXPECT_EQ(a.Push(S(0), {"Obstacle ahead.", Priority::kUrgent, "obstacle", ""}),
            Announcer::Decision::kQueued);
}

TEST(Messages, EveryMessageHasEnglishTextAndPlaceholdersFill) {
  const MessageCatalogue c = MessageCatalogue::English();
  for (MessageId id : AllMessages()) EXPECT_FALSE(c.Text(id).empty()) << Name(id);
  EXPECT_EQ(c.Format(MessageId::kStoppedBecause, {{"reason", "obstacle ahead"}}),
            "Stopped: obstacle ahead.");
  EXPECT_EQ(c.Format(MessageId::kStatus, {{"state", "Guiding."},
                                          {"speed", "0.35 metres a second"},
                                          {"battery", "Battery 80 percent."}}),
            "Guiding. Speed 0.35 metres a second. Battery 80 percent.");
}

TEST(Messages, ACaregiverCanRewordAndErrorsSayWhere) {
  MessageCatalogue c = MessageCatalogue::English();
  EXPECT_TRUE(
      c.ParseOverrides("ready = \"Hallo, ich bin bereit.\"\nguiding = \"Los geht's.\"\n", "de.toml")
          .empty());
  EXPECT_EQ(c.Text(MessageId::kReady), "Hallo, ich bin bereit.");
  const auto errors =
      c.ParseOverrides("guiding = \"x\"\nredy = \"typo\"\nstopped = 3\n", "bad.toml");
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0], "bad.toml:2: 'redy' is not a message name");
  EXPECT_EQ(errors[1], "bad.toml:3: 'stopped' must be a non-empty string");
  // Each good line of a file with errors counts: one misspelt name costs that line only.
  EXPECT_EQ(c.Text(MessageId::kGuiding), "x");
  EXPECT_EQ(c.Text(MessageId::kStopped), "Stopped.");
}

TEST(Haptics, PatternsAreShortDistinctAndEndByThemselves) {
  const HapticCue all[] = {
      HapticCue::kStart,         HapticCue::kStop,     HapticCue::kObstacleLeft,
      HapticCue::kObstacleRight, HapticCue::kTurnLeft, HapticCue::kTurnRight,
      HapticCue::kFault,         HapticCue::kAck,      HapticCue::kFollowBehind};
  for (HapticCue a : all) {
    const auto p = Pattern(a);
    ASSERT_FALSE(p.empty()) << ToString(a);
    EXPECT_LE(PatternLengthMs(p), 1000) << ToString(a);
    for (const Pulse& x : p) {
      EXPECT_GT(x.length_ms, 0);
      EXPECT_GE(x.strong, 0.0);
      EXPECT_LE(x.strong, 1.0);
    }
    for (HapticCue b : all) {
      if (a == b) continue;
      const auto q = Pattern(b);
      bool same = p.size() == q.size();
      for (std::size_t i = 0; same && i < p.size(); ++i) {
        same = p[i].length_ms == q[i].length_ms && p[i].start_ms == q[i].start_ms &&
               p[i].strong == q[i].strong;
      }
      EXPECT_FALSE(same) << ToString(a) << " feels like " << ToString(b);
    }
  }
}

}  // namespace
}  // namespace idog::access
