#include <chrono>

#include <gtest/gtest.h>

#include "accessibility/command_map.hpp"
#include "accessibility/gestures.hpp"

namespace idog::access {
namespace {

std::chrono::nanoseconds Ms(int v) { return std::chrono::milliseconds(v); }

// Runs a timeline of (time ms, pressed) for one button, ticking every 10 ms, until `end` ms.
std::vector<Gesture> Timeline(std::vector<std::pair<int, bool>> events, int end,
                              Button b = Button::kMain) {
  GestureRecognizer r;
  std::vector<Gesture> out;
  std::size_t next = 0;
  for (int t = 0; t <= end; t += 10) {
    while (next < events.size() && events[next].first <= t) {
      for (const Gesture& g : r.Event(b, events[next].second, Ms(events[next].first)))
        out.push_back(g);
      ++next;
    }
    for (const Gesture& g : r.Tick(Ms(t))) out.push_back(g);
  }
  return out;
}

std::vector<GestureKind> Kinds(const std::vector<Gesture>& gs) {
  std::vector<GestureKind> k;
  for (const auto& g : gs) k.push_back(g.kind);
  return k;
}

TEST(Gestures, PressIsReportedAtOnceAndAClickAfterTheWindow) {
  GestureRecognizer r;
  const auto down = r.Event(Button::kMain, true, Ms(1000));
  ASSERT_EQ(down.size(), 1u);
  EXPECT_EQ(down[0].kind, GestureKind::kPress);  // No waiting: safety acts on it.
  EXPECT_EQ(down[0].at, Ms(1000));
  EXPECT_EQ(r.Event(Button::kMain, false, Ms(1100))[0].kind, GestureKind::kRelease);
  EXPECT_TRUE(r.Tick(Ms(1340)).empty());  // Window still open.
  const auto click = r.Tick(Ms(1350));
  ASSERT_EQ(click.size(), 1u);
  EXPECT_EQ(click[0].kind, GestureKind::kClick);
  EXPECT_EQ(click[0].count, 1);
}

TEST(Gestures, DoubleAndTripleClicksWithinTheWindow) {
  auto g = Timeline({{0, true}, {80, false}, {200, true}, {280, false}}, 800);
  ASSERT_EQ(g.size(), 5u);
  EXPECT_EQ(g.back().kind, GestureKind::kClick);
  EXPECT_EQ(g.back().count, 2);
  g = Timeline({{0, true}, {80, false}, {200, true}, {280, false}, {400, true}, {480, false}}, 900);
  EXPECT_EQ(g.back().count, 3);
  // A second press after the window is a new single click.
  g = Timeline({{0, true}, {80, false}, {400, true}, {480, false}}, 900);
  int singles = 0;
  for (const auto& x : g) singles += x.kind == GestureKind::kClick && x.count == 1;
  EXPECT_EQ(singles, 2);
}

TEST(Gestures, DebounceSwallowsContactBounce) {
  // A press that bounces: down, up 10 ms later, down again 20 ms later.
  const auto g = Timeline({{0, true}, {10, false}, {20, true}, {150, false}}, 600);
  EXPECT_EQ(Kinds(g), (std::vector<GestureKind>{GestureKind::kPress, GestureKind::kRelease,
                                                GestureKind::kClick}));
  EXPECT_EQ(g[1].at, Ms(150));
}

TEST(Gestures, HoldsRepeatEverySecondAndAreNotClicks) {
  const auto g = Timeline({{0, true}, {3500, false}}, 4000);
  ASSERT_EQ(Kinds(g),
            (std::vector<GestureKind>{GestureKind::kPress, GestureKind::kHold, GestureKind::kHold,
                                      GestureKind::kHold, GestureKind::kRelease}));
  EXPECT_EQ(g[1].count, 1);
  EXPECT_EQ(g[1].at, Ms(1000));
  EXPECT_EQ(g[3].count, 3);
  EXPECT_EQ(g[3].at, Ms(3000));
}

TEST(Gestures, ButtonsAreIndependent) {
  GestureRecognizer r;
  r.Event(Button::kUp, true, Ms(0));
  r.Event(Button::kDown, true, Ms(10));
  EXPECT_TRUE(r.pressed(Button::kUp));
  r.Event(Button::kUp, false, Ms(100));
  EXPECT_FALSE(r.pressed(Button::kUp));
  EXPECT_TRUE(r.pressed(Button::kDown));
}

TEST(CommandMap, DefaultIsTheDocumentedOne) {
  const CommandMap m = CommandMap::Default();
  EXPECT_EQ(m.Lookup({Button::kMain, GestureKind::kPress, 1}), UserAction::kStop);
  EXPECT_EQ(m.Lookup({Button::kMain, GestureKind::kClick, 1}), UserAction::kStart);
  EXPECT_EQ(m.Lookup({Button::kMain, GestureKind::kClick, 2}), UserAction::kWhy);
  EXPECT_EQ(m.Lookup({Button::kMain, GestureKind::kHold, 3}), UserAction::kRelease);
  EXPECT_EQ(m.Lookup({Button::kUp, GestureKind::kClick, 1}), UserAction::kFaster);
  EXPECT_EQ(m.Lookup({Button::kDown, GestureKind::kClick, 1}), UserAction::kSlower);
  EXPECT_EQ(m.Lookup({Button::kUp, GestureKind::kHold, 1}), UserAction::kStatus);
  EXPECT_EQ(m.Lookup({Button::kDown, GestureKind::kHold, 1}), UserAction::kMute);
  EXPECT_EQ(m.Lookup({Button::kUp, GestureKind::kClick, 2}), UserAction::kLouder);
  EXPECT_EQ(m.Lookup({Button::kDown, GestureKind::kClick, 2}), UserAction::kQuieter);
  EXPECT_EQ(ParseUserAction("louder"), UserAction::kLouder);
  EXPECT_EQ(ParseUserAction("quieter"), UserAction::kQuieter);
  EXPECT_FALSE(m.Lookup({Button::kUp, GestureKind::kClick, 3}));
}

TEST(CommandMap, BindingsParseFromConfigText) {
  std::string error;
  const auto b = ParseBinding("up.click2", &error);
  ASSERT_TRUE(b) << error;
  EXPECT_EQ(b->button, Button::kUp);
  EXPECT_EQ(b->kind, GestureKind::kClick);
  EXPECT_EQ(b->count, 2);
  EXPECT_EQ(ToString(*b), "up.click2");
  EXPECT_FALSE(ParseBinding("sideways.press", &error));
  EXPECT_NE(error.find("main, up, down, left, right"), std::string::npos);
  const auto l = ParseBinding("left.hold1", &error);
  ASSERT_TRUE(l) << error;
  EXPECT_EQ(l->button, Button::kLeft);
  EXPECT_EQ(ParseUserAction("turn_around"), UserAction::kTurnAround);
  EXPECT_FALSE(ParseBinding("main.wiggle", &error));
  EXPECT_FALSE(ParseBinding("main.press2", &error));
  EXPECT_EQ(ParseUserAction("faster"), UserAction::kFaster);
  EXPECT_FALSE(ParseUserAction("fly"));
}

TEST(HandleCommands, PressStopsAtOnceAndItsClickDoesNotRestart) {
  HandleCommands h;
  // Moving: the press stops; the click that follows must not start again.
  EXPECT_EQ(h.OnGesture({Button::kMain, GestureKind::kPress, 1, Ms(0)}, true), UserAction::kStop);
  EXPECT_FALSE(h.OnGesture({Button::kMain, GestureKind::kRelease, 1, Ms(100)}, false));
  EXPECT_FALSE(h.OnGesture({Button::kMain, GestureKind::kClick, 1, Ms(350)}, false));
  // Stopped: a click starts.
  EXPECT_FALSE(h.OnGesture({Button::kMain, GestureKind::kPress, 1, Ms(1000)}, false));
  EXPECT_EQ(h.OnGesture({Button::kMain, GestureKind::kClick, 1, Ms(1350)}, false),
            UserAction::kStart);
  // Stopped: a double click asks why, without starting.
  EXPECT_EQ(h.OnGesture({Button::kMain, GestureKind::kClick, 2, Ms(3000)}, false),
            UserAction::kWhy);
  // A held main button releases the motors.
  EXPECT_EQ(h.OnGesture({Button::kMain, GestureKind::kHold, 3, Ms(6000)}, false),
            UserAction::kRelease);
}

}  // namespace
}  // namespace idog::access
