// Junctions and turns (issue 13) as closed-loop tests: the shipped modules in virtual time on
// floor plans drawn for each test (the shipped scenarios' own tests are in
// sim_scenarios_test.cpp).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include <gtest/gtest.h>

#include "app/commands/sim_runner.hpp"
#include "devices/sim/scenario.hpp"

namespace idog::app {
namespace {

#ifdef IDOG_SANITIZED
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

// Junctions and turns (issue 13), in virtual time through the shipped modules, on drawn floor
// plans: a crossing of a corridor (2.4 m wide, along x from -1 to 30) and a side corridor
// (1.8 m, x from 10 to 11.8, y from -15 to 15); and a T, the corridor ending at x = 20 in one
// across it (x from 20 to 21.8).
class Junctions : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("idog_junctions_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    Draw("plus", [](double x, double y) {
      return (x > -1 && x < 30 && std::abs(y) < 1.2) || (x > 10 && x < 11.8 && std::abs(y) < 15);
    });
    Draw("tee", [](double x, double y) {
      return (x > -1 && x < 20 && std::abs(y) < 1.2) || (x > 20 && x < 21.8 && std::abs(y) < 15);
    });
    // The same recess with a slot 0.1 m wide at its west end into a room behind it: a beam
    // down the slot comes back from nothing.
    Draw("slot", [](double x, double y) {
      return (x > -1 && x < 30 && std::abs(y) < 1.2) || (x > 10 && x < 11.8 && std::abs(y) < 15) ||
             (x > 5.5 && x < 6.9 && y > -1.8 && y < 0) || (x > 5.5 && x < 5.6 && y > -6 && y < 0) ||
             (x > 2 && x < 9.5 && y > -14 && y < -6);
    });
    // The corridor ending at x = 20 with the way on only to the right (south).
    Draw("ell", [](double x, double y) {
      return (x > -1 && x < 20 && std::abs(y) < 1.2) || (x > 20 && x < 21.8 && y > -15 && y < 1.2);
    });
    // The crossing with a recess in the right wall 4 m before it: 1.4 m wide, 0.6 m deep.
    Draw("niche", [](double x, double y) {
      return (x > -1 && x < 30 && std::abs(y) < 1.2) || (x > 10 && x < 11.8 && std::abs(y) < 15) ||
             (x > 5.5 && x < 6.9 && y > -1.8 && y < 0);
    });
    // The corridor ending at x = 20 with the way on to the left, 2 m wide (x from 18 to 20):
    // the end wall is 1 m beyond the way's middle, and fills the camera's view before the turn
    // there is due.
    Draw("wide_ell", [](double x, double y) {
      return (x > -1 && x < 20 && std::abs(y) < 1.2) || (x > 18 && x < 20 && y > -1.2 && y < 15);
    });
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  template <typename Free>
  void Draw(const std::string& name, Free free) {
    const double res = 0.05;
    cv::Mat img(680, 720, CV_8UC1);  // x from -3, y from -17, 36 x 34 m.
    for (int r = 0; r < img.rows; ++r) {
      for (int c = 0; c < img.cols; ++c) {
        const double x = -3 + (c + 0.5) * res, y = -17 + (img.rows - 1 - r + 0.5) * res;
        img.at<std::uint8_t>(r, c) = free(x, y) ? 254 : 0;
      }
    }
    cv::imwrite((dir_ / (name + ".png")).string(), img);
    std::ofstream((dir_ / (name + ".yaml")).string())
        << "image: " << name << ".png\nresolution: 0.05\norigin: [-3.0, -17.0, 0.0]\n";
  }
  devices::sim::Scenario Load(const std::string& map, const std::string& rest) {
    const auto l = devices::sim::ParseScenario(
        "name = \"j\"\nduration_s = 120\n[world]\nkind = \"map\"\nmap = \"" + map + ".yaml\"\n" +
            rest,
        (dir_ / "j.toml").string());
    EXPECT_TRUE(l.scenario) << (l.errors.empty() ? "" : l.errors[0]);
    return l.scenario.value_or(devices::sim::Scenario{});
  }
  // From x = 1 on `map`'s corridor, a right asked for at 2 s, to the side corridor south.
  SimResult RightToTheSideCorridor(const std::string& map) {
    return RunScenario(Load(map,
                            "[start]\nx_m = 1\n[goal]\nx_m = 10.9\ny_m = -10\n"
                            "[[presses]]\nt_s = 2\nbutton = \"right\"\n"));
  }
  // It took the one right asked for, near the side corridor's middle (x = 10.9, turned 0.2 m
  // before it), and reached the goal there without touching anything.
  static void ExpectTheRightIntoTheSideCorridor(const SimResult& r, double within_m) {
    EXPECT_TRUE(r.reached_goal);
    EXPECT_EQ(r.collisions, 0);
    ASSERT_EQ(r.turns.size(), 1u);
    EXPECT_EQ(r.turns[0].side, "right");
    EXPECT_NEAR(r.turns[0].x_m, 10.7, within_m);
  }
  static std::vector<std::string> Said(const SimResult& r) {
    std::vector<std::string> out;
    for (const auto& s : r.speech) out.push_back(s.text);
    return out;
  }
  // The run's log, one line each, for a failure's message.
  static std::string Log(const SimResult& r) {
    std::string out;
    for (const auto& l : r.log) out += std::to_string(l.t_s) + " " + l.text + "\n";
    for (const auto& t : r.transitions) {
      out += std::to_string(std::chrono::duration<double>(t.at).count()) + " " +
             nav::ToString(t.to) + " (" + nav::ToString(t.reason) + ")\n";
    }
    return out;
  }
  std::filesystem::path dir_;
};

TEST_F(Junctions, AClickOnRightTakesTheNextRightNotTheLeftBeforeIt) {
  if (kSanitized) GTEST_SKIP() << "a minute or two simulated; run in the release build";
  const SimResult r = RightToTheSideCorridor("plus");
  ExpectTheRightIntoTheSideCorridor(r, 0.1);
  ASSERT_EQ(r.turns.size(), 1u);
  EXPECT_NEAR(r.turns[0].y_m, 0.0, 0.1);  // From the corridor's middle.
  const auto said = Said(r);
  EXPECT_NE(std::find(said.begin(), said.end(), "Next right."), said.end());
  EXPECT_NE(std::find(said.begin(), said.end(), "Turning right."), said.end());
  EXPECT_GE(r.min_wall_clearance_m, 0.2);
}

TEST_F(Junctions, ARecessIsNoWayOn) {
  if (kSanitized) GTEST_SKIP() << "a minute or two simulated; run in the release build";
  // A right asked for before a recess as wide as a corridor but 0.6 m deep: the turn is into
  // the side corridor beyond it (min_turn_depth_m), as in Freiburg 079's corridor, where a
  // recess 0.5 m deep took the turn into the wall.
  const SimResult r = RightToTheSideCorridor("niche");
  ExpectTheRightIntoTheSideCorridor(r, 0.15);
  EXPECT_GE(r.min_wall_clearance_m, 0.2);
}

TEST_F(Junctions, ARecessIsNoWayOnEvenWithABeamThroughAGapAtItsEnd) {
  if (kSanitized) GTEST_SKIP() << "a minute or two simulated; run in the release build";
  // The recess as above, but one beam at its end goes on through a slot into a room: the
  // opening looks 5 m deep when iDog is level with it (Freiburg 079's recess, texture seed 107,
  // turned into the wall so). Seen up close it is deep only there, not across a robot's width.
  ExpectTheRightIntoTheSideCorridor(RightToTheSideCorridor("slot"), 0.15);
}

TEST_F(Junctions, ClickingAgainCancelsAndItGoesStraightOnToTheEnd) {
  if (kSanitized) GTEST_SKIP() << "a minute or two simulated; run in the release build";
  const SimResult r = RunScenario(
      Load("plus",
           "[start]\nx_m = 1\n[goal]\nx_m = 10.9\ny_m = 12\n"  // Up the left: not the way.
           "[[presses]]\nt_s = 2\nbutton = \"left\"\n[[presses]]\nt_s = 4\nbutton = \"left\"\n"));
  EXPECT_TRUE(r.turns.empty());
  ASSERT_FALSE(r.transitions.empty());
  EXPECT_EQ(r.transitions.back().to, nav::GuideState::kPaused);
  // A wall across with no way on: to the laser, things across wall to wall, and to the
  // camera no corridor: it stops, blocked or with the corridor lost, whichever comes first.
  const nav::GuideReason why = r.transitions.back().reason;
  EXPECT_TRUE(why == nav::GuideReason::kBlocked || why == nav::GuideReason::kPathLost)
      << nav::ToString(why);
  const auto said = Said(r);
  EXPECT_NE(std::find(said.begin(), said.end(), "Straight on."), said.end());
  EXPECT_NE(std::find(said.begin(), said.end(), "Opening on the left."), said.end());
  EXPECT_EQ(r.collisions, 0);
  // Stopped short of the end wall (x = 30), not against it.
  ASSERT_FALSE(r.trace.empty());
  EXPECT_LT(r.trace.back().pose.x_m, 30 - 1.0);
  EXPECT_GT(r.trace.back().pose.x_m, 30 - 2.0);
  // And nothing moved it after the stop: no forward motion while paused.
  for (const auto& t : r.trace) {
    if (t.t_s > std::chrono::duration<double>(r.transitions.back().at).count() + 0.5) {
      EXPECT_EQ(t.speed_mps, 0.0);
    }
  }
}

TEST_F(Junctions, AtADeadEndHoldingLeftTurnsItRoundAndBack) {
  if (kSanitized) GTEST_SKIP() << "a minute or two simulated; run in the release build";
  const SimResult r = RunScenario(Load("plus",
                                       "[start]\nx_m = 20\n[goal]\nx_m = 14\ny_m = 0\n"
                                       "[[presses]]\nt_s = 30\nbutton = \"left\"\n"
                                       "gesture = \"hold1\"\n"));
  EXPECT_TRUE(r.reached_goal) << Log(r);
  ASSERT_EQ(r.turns.size(), 1u);
  EXPECT_EQ(r.turns[0].side, "around");
  const auto said = Said(r);
  EXPECT_NE(std::find(said.begin(), said.end(), "Turning around."), said.end());
  EXPECT_EQ(r.collisions, 0);
}

TEST_F(Junctions, TurningRoundBesideThingsIsNotAvoidingThem) {
  if (kSanitized) GTEST_SKIP() << "a minute or two simulated; run in the release build";
  // Asked to turn round at x = 3.1 with a bin on each side 0.65 m ahead and 0.42 m off, out of
  // the way ahead but within the envelope as it turns (avoiding them spun it back, again and
  // again, and it never got round). There is no room for the user to be swung round there
  // (issue 42: on the spot they passed 0.1 m from a bin); it goes on past them, turns round
  // where it ends facing nothing it must spin away from, and guides back west, never avoiding,
  // the user clear of the bins and the walls.
  devices::sim::Scenario s = Load("plus",
                                  "[start]\nx_m = 3\n[goal]\nx_m = 0.3\ny_m = 0\nradius_m = 0.5\n"
                                  "[[obstacles]]\nx_m = 3.75\ny_m = 0.42\nsize_m = [0.1, 0.1]\n"
                                  "[[obstacles]]\nx_m = 3.75\ny_m = -0.42\nsize_m = [0.1, 0.1]\n"
                                  "[[presses]]\nt_s = 1\nbutton = \"left\"\n"
                                  "gesture = \"hold1\"\n");
  s.duration_s = 60;
  const SimResult r = RunScenario(s);
  EXPECT_TRUE(r.reached_goal);
  ASSERT_EQ(r.turns.size(), 1u);
  EXPECT_EQ(r.turns[0].side, "around");
  for (const auto& tr : r.transitions) {
    EXPECT_NE(tr.to, nav::GuideState::kAvoiding)
        << "at " << std::chrono::duration<double>(tr.at).count() << " s\n"
        << Log(r);
  }
  EXPECT_EQ(r.collisions, 0);
  EXPECT_EQ(r.user_collisions, 0);
  EXPECT_GE(r.min_user_clearance_m, 0.1) << "at " << r.min_user_clearance_t_s << " s";
}

TEST_F(Junctions, PressesAtPlacesComeInTheOrderListed) {
  if (kSanitized) GTEST_SKIP() << "a minute or two simulated; run in the release build";
  // East to x = 20, turned round there, and on the way back west a click on right at x = 14:
  // north up the side corridor. The click's place is passed on the way out too; pressed
  // there, the turn round would have dropped it and iDog gone on west to the end.
  devices::sim::Scenario s = Load("plus",
                                  "[start]\nx_m = 1\n[goal]\nx_m = 10.9\ny_m = 9\n"
                                  "[[presses]]\nat_x_m = 20\nat_y_m = 0\nwithin_m = 0.5\n"
                                  "button = \"left\"\ngesture = \"hold1\"\n"
                                  "[[presses]]\nat_x_m = 14\nat_y_m = 0\nwithin_m = 0.5\n"
                                  "button = \"right\"\n");
  s.duration_s = 200;
  const SimResult r = RunScenario(s);
  EXPECT_TRUE(r.reached_goal);
  ASSERT_EQ(r.turns.size(), 2u);
  EXPECT_EQ(r.turns[0].side, "around");
  EXPECT_NEAR(r.turns[0].x_m, 20, 0.6);
  EXPECT_EQ(r.turns[1].side, "right");
  EXPECT_NEAR(r.turns[1].x_m, 11.1, 0.2);  // 0.2 m before the middle, going west.
  EXPECT_EQ(r.collisions, 0);
}

TEST_F(Junctions, WhereTheCorridorEndsItAsksAndALeftClickIsTheAnswer) {
  // Nothing asked: at the T it stops and asks (at 56 s); a click on left at 60 s is the
  // answer and the start, and takes it north.
  const SimResult r = RunScenario(Load("tee",
                                       "[start]\nx_m = 1\n[goal]\nx_m = 20.9\ny_m = 10\n"
                                       "[[presses]]\nt_s = 60\nbutton = \"left\"\n"));
  EXPECT_TRUE(r.reached_goal);
  const auto said = Said(r);
  const auto asked = std::find(said.begin(), said.end(), "The corridor ends. Left or right?");
  EXPECT_NE(asked, said.end());
  EXPECT_NE(std::find(asked, said.end(), "Turning left."), said.end());
  ASSERT_GE(r.transitions.size(), 3u);
  EXPECT_EQ(r.transitions[1].reason, nav::GuideReason::kCorridorEnds);
  EXPECT_EQ(r.transitions[2].to, nav::GuideState::kGuiding);
  ASSERT_EQ(r.turns.size(), 1u);
  EXPECT_EQ(r.turns[0].side, "left");
  EXPECT_EQ(r.collisions, 0);
}

TEST_F(Junctions, AskedForASideWithNoWayThereItStopsAtTheEndAndAsks) {
  if (kSanitized) GTEST_SKIP() << "a minute or two simulated; run in the release build";
  // A left asked for where the corridor ends with the way on only to the right: at the end it
  // stops and asks, as with nothing asked (it went on into the end wall's view and stopped with
  // "I cannot see the corridor"); a click on right is the answer, and takes it south.
  const SimResult r = RunScenario(Load("ell",
                                       "[start]\nx_m = 1\n[goal]\nx_m = 20.9\ny_m = -10\n"
                                       "[[presses]]\nt_s = 2\nbutton = \"left\"\n"
                                       "[[presses]]\nt_s = 62\nbutton = \"right\"\n"));
  const auto said = Said(r);
  const auto next = std::find(said.begin(), said.end(), "Next left.");
  ASSERT_NE(next, said.end());
  const auto asked = std::find(next, said.end(), "The corridor ends. Left or right?");
  EXPECT_NE(asked, said.end());
  EXPECT_EQ(std::find(said.begin(), said.end(), "I cannot see the corridor. Stopped."), said.end());
  EXPECT_NE(std::find(asked, said.end(), "Turning right."), said.end());
  ASSERT_GE(r.transitions.size(), 3u);
  EXPECT_EQ(r.transitions[1].reason, nav::GuideReason::kCorridorEnds);
  ASSERT_EQ(r.turns.size(), 1u);
  EXPECT_EQ(r.turns[0].side, "right");
  EXPECT_GT(r.turns[0].x_m, 18.0);
  EXPECT_TRUE(r.reached_goal);
  EXPECT_EQ(r.collisions, 0);
}

TEST_F(Junctions, ALeftAskedAtAnEndIsTakenThoughTheEndWallFillsTheView) {
  if (kSanitized) GTEST_SKIP() << "a minute or two simulated; run in the release build";
  // Asked for at 2 s, the way on to the left is found and held; near the end the end wall
  // fills the camera's view before the turn is due (its middle 1 m short of the end wall),
  // and odometry holds the corridor's direction the last metre: it turns there, not stops
  // with "The corridor ends" for a turn already asked for (the CSAIL floor plan's sideways
  // step, with the walls remembered where they were seen).
  const SimResult r = RunScenario(Load("wide_ell",
                                       "[start]\nx_m = 1\n[goal]\nx_m = 19\ny_m = 10\n"
                                       "[[presses]]\nt_s = 2\nbutton = \"left\"\n"));
  EXPECT_TRUE(r.reached_goal);
  ASSERT_EQ(r.transitions.size(), 1u)
      << "stopped on the way: " << nav::ToString(r.transitions.back().reason);
  ASSERT_EQ(r.turns.size(), 1u);
  EXPECT_EQ(r.turns[0].side, "left");
  EXPECT_GT(r.turns[0].x_m, 17.9);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GE(r.min_wall_clearance_m, 0.2);
}

}  // namespace
}  // namespace idog::app
