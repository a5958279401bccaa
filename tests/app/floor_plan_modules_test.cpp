// The modules that work on the building's floor plan (issue 45): the localizer on its own thread
// in real time, on the Intel lab's real scans; and going to a place, in virtual time, with the
// estimated pose walked along the way by hand.
#include <chrono>
#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/bus/bus.hpp"
#include "app/clock.hpp"
#include "app/modules/localization_module.hpp"
#include "app/modules/route_module.hpp"
#include "devices/sim/occupancy_map.hpp"
#include "nav_core/route/route_planner.hpp"
#include "tests/support/carmen_log.hpp"

namespace idog::app {
namespace {

namespace asio = boost::asio;
using namespace std::chrono_literals;

void RunFor(asio::io_context& io, std::chrono::milliseconds d) {
  io.restart();
  io.run_for(d);
}

#if defined(IDOG_LIDAR_DIR) && defined(IDOG_MAPS_DIR)

// In real time the localizer weighs on its own thread: the io_context goes on (the control
// loop's deadlines must not wait for a start anywhere's first scan), and the estimates come
// back on the bus. The Intel lab's real scans and floor plan, the odometry as the log's poses.
TEST(LocalizationOnItsThread, FindsItselfOnTheIntelLabFromAnUnknownStartAndSaysSo) {
  const auto scans =
      testing::LoadCarmenScans(std::string(IDOG_LIDAR_DIR) + "/intel-lab/intel-corrected.log", [] {
        std::vector<int> v;
        for (int i = 0; i < 40; ++i) v.push_back(i);
        return v;
      }());
  ASSERT_EQ(scans.size(), 40u);
  asio::io_context io;
  Bus bus(io.get_executor());
  Config config;
  config.map.file = std::string(IDOG_MAPS_DIR) + "/intel.yaml";
  config.map.start = "unknown";
  ModuleContext ctx{io, bus, config};
  std::vector<msg::Localization> estimates;
  std::vector<std::string> said;
  bus.Subscribe<msg::Localization>([&](const msg::Localization& l) { estimates.push_back(l); });
  bus.Subscribe<msg::Speech>([&](const msg::Speech& s) { said.push_back(s.announcement.text); });
  LocalizationModule module(ctx);
  ASSERT_TRUE(module.Start().ok());
  int ticks = 0;
  asio::steady_timer beat(io);
  // The io_context keeps its own 10 ms beat while the scans are weighed.
  std::function<void()> tick = [&] {
    beat.expires_after(10ms);
    beat.async_wait([&](const boost::system::error_code& e) {
      if (e) return;
      ++ticks;
      tick();
    });
  };
  tick();
  for (const auto& s : scans) {
    msg::Base b;
    b.x_m = s.x_m;
    b.y_m = s.y_m;
    b.yaw_rad = s.theta_rad;
    bus.Publish(b);
    msg::Obstacles o;
    o.points = s.Points(5.6);
    bus.Publish(o);
    // A scan at a time, as the laser gives them (the module keeps only the newest waiting).
    for (int i = 0; i < 100 && estimates.size() < static_cast<std::size_t>(s.index + 1); ++i) {
      RunFor(io, 20ms);
    }
  }
  module.Stop();
  ASSERT_GE(estimates.size(), 30u);
  const msg::Localization& last = estimates.back();
  EXPECT_TRUE(last.converged);
  EXPECT_LT(std::hypot(last.x_m - scans.back().x_m, last.y_m - scans.back().y_m), 0.3);
  EXPECT_GT(ticks, 10);
  ASSERT_FALSE(said.empty());
  EXPECT_EQ(said.front(), "I know where I am on the floor plan.");
}

TEST(LocalizationOnItsThread, WithoutAFloorPlanItDoesNothing) {
  asio::io_context io;
  Bus bus(io.get_executor());
  Config config;
  ModuleContext ctx{io, bus, config};
  int estimates = 0;
  bus.Subscribe<msg::Localization>([&](const msg::Localization&) { ++estimates; });
  LocalizationModule module(ctx);
  ASSERT_TRUE(module.Start().ok());
  bus.Publish(msg::Base{});
  bus.Publish(msg::Obstacles{0, 0, {{1, 0}, {0, 1}}});
  RunFor(io, 50ms);
  EXPECT_EQ(estimates, 0);
  config.map.file = "/nonexistent/plan.yaml";
  EXPECT_FALSE(LocalizationModule(ctx).Start().ok());
}

// Going to a place: the way planned from where the localizer says iDog is, said, each turn said
// ahead and asked of the guide just before its corner as a click would ask it, the way planned
// again when iDog strays, and at the place a stop and the arrival said. On the Intel lab's
// plan, iDog's estimated pose walked along the way by hand.
TEST(RouteToAPlace, TurnsAreSaidAheadAskedAtTheirCornerAndTheArrivalIsSaid) {
  VirtualTime clock;
  asio::io_context io;
  Bus bus(io.get_executor());
  Config config;
  config.map.file = std::string(IDOG_MAPS_DIR) + "/intel.yaml";
  config.map.places = std::string(IDOG_CONFIG_DIR) + "/places/intel.toml";
  ModuleContext ctx{io, bus, config};
  std::vector<std::string> said;
  std::vector<std::pair<access::UserAction, std::size_t>> asked;  // With how much was said by then.
  bus.Subscribe<msg::Speech>([&](const msg::Speech& s) { said.push_back(s.announcement.text); });
  bus.Subscribe<msg::User>([&](const msg::User& u) {
    if (u.source == "route") asked.push_back({u.action, said.size()});
  });
  RouteModule route(ctx);
  ASSERT_TRUE(route.Start().ok());
  // Everything posted runs (the io_context stops when it runs out of work: restarted).
  auto pump = [&] {
    io.restart();
    io.poll();
  };
  auto at = [&](double x, double y, double yaw, bool converged = true) {
    bus.Publish(msg::Localization{msg::NowMicros(), converged, x, y, yaw, 0.05, 0.01, 0.9, 500});
    pump();
  };
  bus.Publish(msg::Destination{msg::NowMicros(), "Kitchen", "test"});
  pump();
  ASSERT_FALSE(said.empty());
  EXPECT_EQ(said.back(), "I do not know a place called Kitchen.");
  bus.Publish(msg::Destination{msg::NowMicros(), "east corridor, south end", "test"});
  pump();
  EXPECT_EQ(said.back(),
            "I will take you to East corridor, south end as soon as I know where I am.");
  at(-7.0, -0.3, 0, false);  // Not sure yet: nothing planned.
  EXPECT_EQ(said.size(), 2u);
  at(-7.0, -0.3, 0);
  EXPECT_EQ(said.back(), "Going to East corridor, south end, 30 metres.");
  // Walked along the same way as the planner finds it, half a metre a step.
  const auto load = devices::sim::LoadOccupancyMap(config.map.file);
  const nav::RoutePlanner planner(
      std::make_shared<nav::FloorPlan>(load.free_mask, load.occupied_mask, load.resolution_m,
                                       load.origin_m),
      {});
  const nav::Route way = planner.Plan({-7.0, -0.3}, {13.0, -12.0});
  ASSERT_TRUE(way.found);
  ASSERT_EQ(way.turns.size(), 1u);
  double run = 0, said_ahead_at = -1, asked_at = -1;
  for (std::size_t i = 1; i < way.path_m.size(); ++i) {
    run += std::hypot(way.path_m[i].x - way.path_m[i - 1].x, way.path_m[i].y - way.path_m[i - 1].y);
    if (i % 10 != 0) continue;
    const std::size_t before = said.size(), asks = asked.size();
    at(way.path_m[i].x, way.path_m[i].y,
       std::atan2(way.path_m[i].y - way.path_m[i - 1].y, way.path_m[i].x - way.path_m[i - 1].x));
    if (said.size() > before && said.back().rfind("In ", 0) == 0) said_ahead_at = run;
    if (asked.size() > asks && asked.back().first == access::UserAction::kTurnRight) asked_at = run;
  }
  const double corner = way.turns[0].along_m;
  // Said about 8 m ahead ("In 8 metres, turning right."), asked within 2.5 m of the corner.
  EXPECT_NEAR(corner - said_ahead_at, RouteModule::kSayAheadM, 0.6);
  EXPECT_GT(corner - asked_at, 0);
  EXPECT_LE(corner - asked_at, RouteModule::kAskAheadM);
  ASSERT_GE(asked.size(), 2u);
  EXPECT_EQ(asked[asked.size() - 2].first, access::UserAction::kTurnRight);
  // At the place: stopped, and said so.
  EXPECT_EQ(asked.back().first, access::UserAction::kStop);
  EXPECT_EQ(said.back(), "You have arrived at East corridor, south end.");
  // A way asked again, then strayed from (three estimates 3 m off it): planned again.
  bus.Publish(msg::Destination{msg::NowMicros(), "North corridor, west end", "test"});
  pump();
  ASSERT_GE(said.size(), 2u);
  EXPECT_EQ(said[said.size() - 2], "Going to North corridor, west end, 30 metres.");
  // It begins behind iDog, which faces the way it came: so first a turn round.
  EXPECT_EQ(said.back(), "The way is behind us: turning around.");
  EXPECT_EQ(asked.back().first, access::UserAction::kTurnAround);
  // Until it has turned round, it may go on a few metres looking for room to turn round with the
  // user (nav_core/guide/turn_round.hpp): not strayed, and no turn asked.
  const std::size_t before = said.size(), asks = asked.size();
  for (int i = 0; i < 3; ++i) at(13.0, -15.0 - 0.1 * i, -1.57);
  EXPECT_EQ(said.size(), before);
  EXPECT_EQ(asked.size(), asks);
  // Turned round (facing back, north), and 3 m off the way: planned again.
  for (int i = 0; i < 3; ++i) at(13.0, -15.0 - 0.1 * i, 1.57);
  ASSERT_GT(said.size(), before);
  EXPECT_EQ(said[before], "Taking another way to North corridor, west end.");
  route.Stop();
}

TEST(RouteToAPlace, TheHandleSaysThePlacesOneByOneGoesToTheOneSaidAndSaysWhereItIs) {
  VirtualTime clock;
  asio::io_context io;
  Bus bus(io.get_executor());
  Config config;
  config.map.file = std::string(IDOG_MAPS_DIR) + "/intel.yaml";
  config.map.places = std::string(IDOG_CONFIG_DIR) + "/places/intel.toml";
  ModuleContext ctx{io, bus, config};
  std::vector<std::string> said;
  std::vector<msg::Destination> asked_for;
  bus.Subscribe<msg::Speech>([&](const msg::Speech& s) { said.push_back(s.announcement.text); });
  bus.Subscribe<msg::Destination>([&](const msg::Destination& d) { asked_for.push_back(d); });
  RouteModule route(ctx);
  ASSERT_TRUE(route.Start().ok());
  auto pump = [&] {
    io.restart();
    io.poll();
  };
  auto hand = [&](access::UserAction a) {
    msg::User u;
    u.action = a;
    u.source = "handle";
    bus.Publish(u);
    pump();
    return said.empty() ? std::string() : said.back();
  };
  auto at = [&](double x, double y, double yaw) {
    bus.Publish(msg::Localization{msg::NowMicros(), true, x, y, yaw, 0.05, 0.01, 0.9, 500});
    pump();
  };
  EXPECT_EQ(hand(access::UserAction::kGoToPlace),
            "Hold the right button to hear the places, then click it twice to go.");
  EXPECT_EQ(hand(access::UserAction::kWhereAmI), "I do not know yet where I am on the floor plan.");
  EXPECT_EQ(hand(access::UserAction::kNextPlace),
            "North corridor, west end, 1 of 7. Click right twice to go there.");
  EXPECT_EQ(hand(access::UserAction::kNextPlace),
            "North corridor, middle, 2 of 7. Click right twice to go there.");
  at(-7.0, -0.3, 0);
  EXPECT_EQ(hand(access::UserAction::kWhereAmI), "You are at North corridor, west end.");
  at(-2.0, -0.2, 0);  // Facing east: the west end 5 m behind, the middle 7 m ahead.
  EXPECT_EQ(hand(access::UserAction::kWhereAmI),
            "North corridor, west end is 5 metres behind you.");
  at(-2.0, -0.2, std::numbers::pi / 2);  // Facing north: the west end is on the left.
  EXPECT_EQ(hand(access::UserAction::kWhereAmI),
            "North corridor, west end is 5 metres to your left.");
  hand(access::UserAction::kGoToPlace);
  ASSERT_EQ(asked_for.size(), 1u);
  EXPECT_EQ(asked_for[0].place, "North corridor, middle");
  EXPECT_EQ(asked_for[0].source, "handle");
  ASSERT_GE(said.size(), 1u);
  EXPECT_EQ(said.back().rfind("Going to North corridor, middle, ", 0), 0u) << said.back();
  // Round the list after its last place.
  for (int i = 0; i < 5; ++i) hand(access::UserAction::kNextPlace);
  EXPECT_EQ(hand(access::UserAction::kNextPlace),
            "North corridor, west end, 1 of 7. Click right twice to go there.");
  route.Stop();
}

#endif

}  // namespace
}  // namespace idog::app
