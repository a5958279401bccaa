// The handle adapter: input_event records read from a pipe (as from /dev/input/eventN),
// mapped to buttons and turned into gestures and commands; rumble effect encoding; the
// keyboard fallback.
#include <fcntl.h>
#include <unistd.h>

#include <cmath>

#include <gtest/gtest.h>

#include "accessibility/button_map.hpp"
#include "accessibility/command_map.hpp"
#include "accessibility/keyboard.hpp"
#include "devices/handle/input_events.hpp"

namespace idog::access {
namespace {

input_event Ev(std::uint16_t type, std::uint16_t code, int value, int ms) {
  input_event e{};
  e.input_event_sec = ms / 1000;
  e.input_event_usec = (ms % 1000) * 1000;
  e.type = type;
  e.code = code;
  e.value = value;
  return e;
}

TEST(HandleAdapter, ReadsInputEventsFromAPipeIntoGesturesAndCommands) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  // A click of the main button (KEY_ENTER) with its SYN reports, and a bounce.
  const input_event events[] = {Ev(EV_MSC, MSC_SCAN, 0x28, 1000), Ev(EV_KEY, KEY_ENTER, 1, 1000),
                                Ev(EV_SYN, SYN_REPORT, 0, 1000),  Ev(EV_KEY, KEY_ENTER, 0, 1010),
                                Ev(EV_KEY, KEY_ENTER, 1, 1020),   Ev(EV_KEY, KEY_ENTER, 0, 1120),
                                Ev(EV_SYN, SYN_REPORT, 0, 1120),  Ev(EV_KEY, KEY_A, 1, 1200)};
  ASSERT_EQ(write(fds[1], events, sizeof events), static_cast<ssize_t>(sizeof events));
  close(fds[1]);
  // Read in odd-sized pieces, as a device may deliver them.
  devices::handle::InputEventDecoder decoder;
  std::vector<devices::handle::KeyChange> keys;
  char buf[37];
  ssize_t n;
  while ((n = read(fds[0], buf, sizeof buf)) > 0) {
    for (const auto& k : decoder.Feed(buf, static_cast<std::size_t>(n))) keys.push_back(k);
  }
  close(fds[0]);
  ASSERT_EQ(keys.size(), 5u);
  EXPECT_EQ(keys[0].code, KEY_ENTER);
  EXPECT_TRUE(keys[0].pressed);
  EXPECT_EQ(keys[0].at, std::chrono::milliseconds(1000));

  const ButtonMap buttons = ButtonMap::Default();
  GestureRecognizer gestures;
  HandleCommands commands;
  std::vector<Gesture> seen;
  for (const auto& k : keys) {
    const auto b = buttons.Lookup(k.code);
    if (!b) continue;  // KEY_A is not a handle button.
    for (const auto& g : gestures.Event(*b, k.pressed, k.at)) seen.push_back(g);
  }
  for (const auto& g : gestures.Tick(std::chrono::milliseconds(1500))) seen.push_back(g);
  ASSERT_EQ(seen.size(), 3u);  // Press, release, click: the bounce is gone.
  EXPECT_EQ(seen[2].kind, GestureKind::kClick);
  EXPECT_EQ(commands.OnGesture(seen[0], false), std::nullopt);  // Press while stopped: nothing.
  EXPECT_EQ(commands.OnGesture(seen[2], false), UserAction::kStart);
}

// Found by fuzz_input (UBSan: signed overflow): a time stamp of 2^61 seconds overflowed the
// nanoseconds. Bytes that are no time stamp give an unknown time, never undefined behaviour.
TEST(InputEvents, TimeStampsOutOfRangeAreUnknownNotOverflowed) {
  devices::handle::InputEventDecoder decoder;
  std::vector<input_event> events(5);
  for (auto& e : events) {
    e.type = EV_KEY;
    e.code = KEY_ENTER;
    e.value = 1;
  }
  events[0].input_event_sec = 12;
  events[0].input_event_usec = 500000;
  events[1].input_event_sec =
      static_cast<decltype(events[1].input_event_sec)>(2191815287668473920LL);
  events[2].input_event_sec = -5;
  events[3].input_event_sec = 3;
  events[3].input_event_usec = -1;
  events[4].input_event_sec = static_cast<decltype(events[4].input_event_sec)>(1LL << 40);
  const auto keys = decoder.Feed(events.data(), events.size() * sizeof(input_event));
  ASSERT_EQ(keys.size(), 5u);
  EXPECT_EQ(keys[0].at, std::chrono::milliseconds(12500));
  for (std::size_t i = 1; i < 5; ++i) {
    EXPECT_EQ(keys[i].at, std::chrono::nanoseconds(0)) << i;
    EXPECT_TRUE(keys[i].pressed);  // The key itself still counts.
  }
}

TEST(ButtonMap, NamesFromTheConfig) {
  ButtonMap m;
  std::string error;
  EXPECT_TRUE(m.Add("BTN_TRIGGER", Button::kDeadman, &error));
  EXPECT_EQ(m.Lookup(BTN_TRIGGER), Button::kDeadman);
  EXPECT_FALSE(m.Add("KEY_NOPE", Button::kMain, &error));
  EXPECT_NE(error.find("KEY_NOPE"), std::string::npos);
  EXPECT_EQ(ButtonMap::Default().Lookup(BTN_SOUTH), Button::kMain);
}

TEST(Rumble, EffectsCarryTheirOwnLengthAndDelay) {
  const auto pattern = ToRumble(Pattern(HapticCue::kStop));
  ASSERT_EQ(pattern.size(), 2u);
  const ff_effect e = devices::handle::EncodeRumble(pattern[1]);
  EXPECT_EQ(e.type, FF_RUMBLE);
  EXPECT_EQ(e.id, -1);  // A new effect.
  EXPECT_EQ(e.replay.length, 150);
  EXPECT_EQ(e.replay.delay, 250);
  EXPECT_EQ(e.u.rumble.strong_magnitude, static_cast<std::uint16_t>(std::lround(0.9 * 0xFFFF)));
  const ff_effect full = devices::handle::EncodeRumble({1.5, -1, 0, 100000}, 3);
  EXPECT_EQ(full.id, 3);
  EXPECT_EQ(full.u.rumble.strong_magnitude, 0xFFFF);
  EXPECT_EQ(full.u.rumble.weak_magnitude, 0);
  EXPECT_EQ(full.replay.length, 0x7FFF);  // Clamped: never "forever".
}

TEST(Keyboard, ArrowsOverrideAndKeysAreButtons) {
  KeyboardDecoder k;
  using K = KeyboardCommand;
  auto out = k.Feed("\x1b[A\x1b[D ");
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0], (K{K::Kind::kOverride, K::Direction::kForward}));
  EXPECT_EQ(out[1], (K{K::Kind::kOverride, K::Direction::kLeft}));
  EXPECT_EQ(out[2].kind, K::Kind::kButton);
  EXPECT_EQ(out[2].button, Button::kMain);
  EXPECT_TRUE(k.Feed("\x1b[").empty());  // Split sequence: waits.
  out = k.Feed("Cw+x");
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0].direction, K::Direction::kRight);
  EXPECT_EQ(out[1].action, UserAction::kWhy);
  EXPECT_EQ(out[2].button, Button::kUp);
  EXPECT_EQ(out[3].action, UserAction::kStop);
}

TEST(Keyboard, AKeyAfterALoneEscapeActsAtOnce) {
  KeyboardDecoder k;
  using K = KeyboardCommand;
  EXPECT_TRUE(k.Feed("\x1b").empty());  // Could be the start of an arrow: waits.
  auto out = k.Feed("x");               // Stop at once, now, not after a third key.
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], (K{K::Kind::kAction, {}, Button::kMain, UserAction::kStop}));
  out = k.Feed("\x1b ");  // Alt+space, or Esc then space: the main button.
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].kind, K::Kind::kButton);
  out = k.Feed("\x1b\x1b[B");  // Esc, then an arrow.
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].direction, K::Direction::kBack);
}

TEST(Keyboard, OtherSequencesAreSkippedWholeAndGarbageIsBounded) {
  KeyboardDecoder k;
  using K = KeyboardCommand;
  // F5 (ESC [ 1 5 ~) and Page Up (ESC [ 5 ~) are not keys iDog uses; nothing of them leaks.
  auto out = k.Feed("\x1b[15~\x1b[5~w");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].action, UserAction::kWhy);
  EXPECT_TRUE(k.Feed("\x1b[1;5").empty());  // Ctrl+arrow, split: waits ...
  out = k.Feed("Ax");                       // ... and is not an unmodified arrow.
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].action, UserAction::kStop);
  // An endless parameter run is dropped, not buffered for ever; the key after it counts.
  out = k.Feed("\x1b[" + std::string(10000, '1') + "x");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], (K{K::Kind::kAction, {}, Button::kMain, UserAction::kStop}));
}

}  // namespace
}  // namespace idog::access
