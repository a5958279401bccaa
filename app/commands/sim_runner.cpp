#include "app/commands/sim_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <thread>

#include <unistd.h>

#include <opencv2/imgproc.hpp>

#include "app/bus/bus.hpp"
#include "app/clock.hpp"
#include "app/modules/devices.hpp"
#include "app/modules/handle_module.hpp"
#include "app/modules/vision_module.hpp"
#include "app/places.hpp"
#include "devices/sim/route.hpp"
#include "devices/sim/sim_base.hpp"

namespace idog::app {
namespace {

namespace asio = boost::asio;
using devices::sim::Scenario;

// Tracks when a condition first holds continuously for `hold_s`.
struct HeldSince {
  bool holding = false;
  double since = 0;
  std::optional<double> done;
  void Update(double t, bool ok, double hold_s) {
    if (done) return;
    if (!ok) {
      holding = false;
      return;
    }
    if (!holding) {
      holding = true;
      since = t;
    }
    if (t - since >= hold_s) done = since;
  }
};

struct ButtonChange {
  double t_s;
  access::Button button;
  bool pressed;
};

// What a hand does for each scripted gesture, timed for the gesture recogniser's defaults
// (accessibility/gestures.hpp: 50 ms debounce, 250 ms click window, 1 s hold and repeat).
// A press's button changes from t0 on, kept in time order from `from` on.
void AddHandMoves(const devices::sim::ScriptedPress& p, double t0, std::vector<ButtonChange>& out,
                  std::size_t from = 0) {
  const access::Button b = *access::ParseButton(p.button);  // Validated with the scenario.
  const std::string& g = p.gesture;
  if (g == "press") {
    out.push_back({t0, b, true});
  } else if (g == "release") {
    out.push_back({t0, b, false});
  } else {
    const int n = g.back() - '0';
    if (g.rfind("click", 0) == 0) {
      for (int i = 0; i < n; ++i) {
        out.push_back({t0 + 0.2 * i, b, true});
        out.push_back({t0 + 0.2 * i + 0.08, b, false});
      }
    } else {
      out.push_back({t0, b, true});
      out.push_back({t0 + 1.0 * n + 0.05, b, false});
    }
  }
  std::stable_sort(out.begin() + static_cast<std::ptrdiff_t>(from), out.end(),
                   [](const ButtonChange& a, const ButtonChange& c) { return a.t_s < c.t_s; });
}

// The timed presses' changes; presses at a place are added when the robot gets there.
std::vector<ButtonChange> HandMoves(const std::vector<devices::sim::ScriptedPress>& presses) {
  std::vector<ButtonChange> out;
  for (const auto& p : presses) {
    if (!p.at_m) AddHandMoves(p, p.t_s, out);
  }
  return out;
}

// This process's resident memory, from /proc/self/statm (0 where it cannot be read).
double ResidentMegabytes() {
  std::ifstream statm("/proc/self/statm");
  long pages_total = 0, pages_resident = 0;
  if (!(statm >> pages_total >> pages_resident)) return 0;
  return static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) /
         (1024.0 * 1024.0);
}

}  // namespace

Config SimDefaultConfig() {
  Config c;
  c.guide.autostart = true;
  return c;
}

SimResult RunScenario(const Scenario& sc, const Config& given, const SimRunOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  SimResult res;
  res.scenario = sc.name;

  // The caregiver's config, with the devices the simulator provides. The scenario's camera is
  // the hardware here, so its size, rate and field of view stand; so do its vision method and
  // speed where it names them (a scenario is also a test of those).
  Config config = given;
  config.camera.source = "sim";
  config.lidar.port = "sim";
  config.robot.port = "sim";
  config.handle.device = "none";
  config.camera.width = sc.camera.width;
  config.camera.height = sc.camera.height;
  config.camera.fps = sc.camera_fps;
  if (sc.vision_method == "paper") config.vision = nav::VpOptions::Paper();
  if (sc.outdoor) config.vision.scene = nav::VpScene::kOutdoor;
  // The scenario's camera and laser are the hardware, and iDog is calibrated to them.
  if (!options.keep_calibration) {
    config.camera.hfov_deg = sc.camera.hfov_deg;
    config.lidar.mount_x_m = sc.lidar_mount.x_m;
    config.lidar.mount_y_m = sc.lidar_mount.y_m;
    config.lidar.mount_yaw_deg = nav::RadToDeg(sc.lidar_mount.yaw_rad);
  }
  config.control.camera_hfov_deg = config.camera.hfov_deg;
  // A scenario that gives iDog the building's floor plan: the world's own, and its places.
  if (sc.localization_start && !sc.map_path.empty()) {
    config.map.file = sc.map_path;
    config.map.places = sc.places_path;
    if (*sc.localization_start == "known") {
      config.map.start = "pose";
      config.map.start_x_m = sc.start.x_m;
      config.map.start_y_m = sc.start.y_m;
      config.map.start_heading_deg = nav::RadToDeg(sc.start.yaw_rad);
    } else {
      config.map.start = *sc.localization_start;
    }
  }
  if (sc.set_speed_mps) {
    config.control.set_speed_mps = std::min(*sc.set_speed_mps, config.control.max_speed_mps);
  }

  VirtualTime clock;  // Before the io_context, its timers and the modules' start time.
  asio::io_context io;
  Bus bus(io.get_executor());
  // The world the devices see; a journey lays the next one down in its place (below).
  Scenario current = sc;
  ModuleContext ctx{io, bus, config, &current};
  const devices::sim::World& world = current.world;
  const double robot_radius_m = devices::sim::BaseModel{}.radius_m;
  const bool journey = !options.then.empty() || options.loop_s > 0;
  std::optional<double> goal_x = sc.goal_x_m;
  if (journey && !goal_x) goal_x = sc.world.length_m - 3.0;
  const bool on_map = sc.world.kind == devices::sim::WorldKind::kMap;
  // The line of travel across a corridor: its middle, or off it where the user beside the
  // robot needs the room (nav::UserRoomShift); the lateral measures are from it.
  const double line_y =
      sc.world.kind == devices::sim::WorldKind::kCorridor
          ? nav::UserRoomShift(sc.world.width_m, nav::ShapeOf(config.control.envelope),
                               config.control.passing)
          : 0.0;
  std::optional<cv::Point2d> goal_xy = sc.goal_xy_m;
  double goal_radius_m = sc.goal_radius_m;
  // A named place as the goal: where the places file puts it, asked for at the start.
  if (sc.goal_place) {
    const PlacesLoad places = LoadPlaces(sc.places_path);
    if (const Place* p = FindPlace(places.places, *sc.goal_place)) {
      goal_xy = cv::Point2d(p->x_m, p->y_m);
      goal_radius_m = p->radius_m;
      res.place = p->name;
    } else {
      res.speech.push_back({0, "the scenario's place \"" + *sc.goal_place + "\" is not in " +
                                   sc.places_path});
      return res;
    }
  }
  // A place is arrived at by where iDog believes it is: the truth may be this much farther.
  constexpr double kArrivalSlackM = 0.3;
  if (on_map && world.map && goal_xy) {
    res.shortest_path_m = devices::sim::ShortestPath(*world.map, {sc.start.x_m, sc.start.y_m},
                                                     *goal_xy, robot_radius_m + 0.1);
  }
  std::size_t world_index = 0;  // Into {sc, then...}.
  double world_since_s = 0;     // When the current world was laid down.
  bool next_world_due = false;

  // The user, held by the handle as the config says they walk.
  const nav::PassingOptions& walk = config.control.passing;
  const devices::sim::UserModel user_model{.side = walk.user_side,
                                           .radius_m = walk.user_width_m / 2,
                                           .beside_m = walk.user_beside_m,
                                           .behind_m = walk.user_behind_m,
                                           .follow_m = walk.user_follow_m,
                                           .robot_radius_m = robot_radius_m};
  // Where there is no room beside the robot at the start, the user stands behind it (until
  // the robot's way leaves them room: then they step beside, unless asked to stay behind).
  const bool start_behind =
      sc.world.Clearance(devices::sim::UserBody::BesidePlace(user_model, sc.start),
                         user_model.radius_m, 0, false) < walk.min_clearance_m;
  devices::sim::UserBody user(user_model, sc.start, start_behind);
  bool single_file_asked = false, user_touching = false;
  double last_base_t = 0;

  bool done = false, touching = false, have_pose = false;
  devices::sim::RobotPose pose = sc.start, last = sc.start;
  std::optional<double> parallel_s;
  HeldSince settled;
  double heading_ss = 0, lateral_ss = 0;
  int heading_n = 0, lateral_n = 0, found = 0;

  // What happened, read off the bus as any module would.
  bus.Subscribe<msg::Base>([&](const msg::Base& b) {
    pose = WorldPoseOf(current, b);
    if (!have_pose) last = pose;
    have_pose = true;
    const double t = b.sim_time_s;
    res.distance_m += std::hypot(pose.x_m - last.x_m, pose.y_m - last.y_m);
    last = pose;
    const double clear = world.Clearance({pose.x_m, pose.y_m}, robot_radius_m, t, true);
    if (clear < res.min_clearance_m) {
      res.min_clearance_m = clear;
      res.min_clearance_t_s = t;
      res.min_clearance_at_m = {pose.x_m, pose.y_m};
    }
    res.min_wall_clearance_m = std::min(res.min_wall_clearance_m,
                                        world.WallClearance({pose.x_m, pose.y_m}, robot_radius_m));
    if (b.bump && !touching) ++res.collisions;
    touching = b.bump;
    user.Step(t, pose, single_file_asked);
    // The laser sees the user where they now are, as the real URG sees its user.
    if (current.world.laser_sees_user) {
      current.world.user = devices::sim::World::Body{user.position(), user.model().radius_m};
    }
    const double user_clear = world.Clearance(user.position(), user.model().radius_m, t, false);
    if (user_clear < res.min_user_clearance_m) {
      res.min_user_clearance_m = user_clear;
      res.min_user_clearance_t_s = t;
      res.min_user_clearance_at_m = user.position();
    }
    if (user_clear < 0 && !user_touching) ++res.user_collisions;
    user_touching = user_clear < 0;
    if (user.single_file()) res.single_file_s += std::max(0.0, t - last_base_t);
    last_base_t = t;
    res.duration_s = t;
    if (goal_xy) {
      res.goal_distance_m = std::hypot(pose.x_m - goal_xy->x, pose.y_m - goal_xy->y);
      if (!sc.goal_place && *res.goal_distance_m <= goal_radius_m) {
        res.reached_goal = true;
        done = true;
      }
      // A place: reached when iDog says it has arrived (its route module judges by where it
      // believes it is) and it truly is there, within its localization's error.
      if (sc.goal_place && res.arrival_said) {
        res.reached_goal = *res.goal_distance_m <= goal_radius_m + kArrivalSlackM;
        done = true;
      }
      return;
    }
    if (goal_x && pose.x_m >= *goal_x && !next_world_due) {
      if (!journey) {
        res.reached_goal = true;
        done = true;
        return;
      }
      ++res.worlds_completed;
      const bool more = options.loop_s > 0 ? t < options.loop_s : world_index < options.then.size();
      if (more) {
        next_world_due = true;
      } else {
        res.reached_goal = true;
        done = true;
      }
    }
  });
  bus.Subscribe<msg::Status>([&](const msg::Status& s) {
    const double t = ctx.Now();
    if (s.transition) {
      if (options.keep_trace) res.transitions.push_back(*s.transition);
      const nav::GuideState to = s.transition->to;
      if (to == nav::GuideState::kAvoiding || to == nav::GuideState::kPaused ||
          to == nav::GuideState::kFault) {
        ++res.stops;
      }
      if (to == nav::GuideState::kFault) ++res.faults;
      const nav::GuideReason why = s.transition->reason;
      if (why == nav::GuideReason::kCameraStale || why == nav::GuideReason::kLidarStale ||
          why == nav::GuideReason::kBaseStale) {
        ++res.stale_stops;
      }
    }
    single_file_asked = s.single_file;
    if (options.keep_trace) {
      res.trace.push_back({t, pose, s.state, s.speed_mps, user.position(), user.single_file(),
                           world.Clearance(user.position(), user.model().radius_m, t, false)});
    }
    if (on_map) return;  // Heading and lateral place are a straight corridor's measures.
    const double heading_deg = pose.yaw_rad * 180 / std::numbers::pi;
    if (!parallel_s && std::abs(heading_deg) < 2.0) parallel_s = t;
    const double lateral_m = pose.y_m - line_y;
    settled.Update(t, std::abs(heading_deg) < 2.0 && std::abs(lateral_m) < 0.10, 1.0);
    if (settled.done) {
      heading_ss += heading_deg * heading_deg;
      ++heading_n;
      lateral_ss += lateral_m * lateral_m;
      ++lateral_n;
    }
  });
  bus.Subscribe<msg::Vision>([&](const msg::Vision& v) {
    ++res.frames;
    found += v.found ? 1 : 0;
  });
  bus.Subscribe<msg::Speech>([&](const msg::Speech& s) {
    if (s.kind != msg::Speech::Kind::kSay) return;
    ++res.said;
    if (options.keep_trace) res.speech.push_back({ctx.Now(), s.announcement.text});
    if (s.announcement.text.rfind("You have arrived", 0) == 0) res.arrival_said = true;
  });
  std::map<std::string, double> last_logged;  // Line -> when, for flapping lines.
  bus.Subscribe<msg::Event>([&](const msg::Event& e) {
    ++res.log_lines;
    // The turns iDog makes (issue 13), as the controller logs them.
    if (e.module == "controller") {
      for (const nav::TurnEvent t : {nav::TurnEvent::kTurningLeft, nav::TurnEvent::kTurningRight,
                                     nav::TurnEvent::kTurningAround}) {
        if (e.text != nav::ToString(t)) continue;
        const char* side = t == nav::TurnEvent::kTurningLeft    ? "left"
                           : t == nav::TurnEvent::kTurningRight ? "right"
                                                                : "around";
        res.turns.push_back({ctx.Now(), side, pose.x_m, pose.y_m});
      }
    }
    const std::string line = e.module + ": " + e.text;
    const double t = ctx.Now();
    if (options.keep_trace) res.log.push_back({t, line});
    const auto [it, fresh] = last_logged.try_emplace(line, t);
    if (!fresh) {
      if (t - it->second < 2.0) ++res.quick_repeats[line];
      it->second = t;
    }
  });

  // The localizer's estimates against the truth.
  struct {
    double sum_sq = 0, yaw_sum_sq = 0;
    std::optional<double> last_t;
    bool trusted = false;
  } loc;
  if (sc.localization_start) res.localization.emplace();
  bus.Subscribe<msg::Localization>([&](const msg::Localization& l) {
    if (!res.localization) return;
    SimResult::Localization& f = *res.localization;
    const double t = res.duration_s;
    const double err = std::hypot(l.x_m - pose.x_m, l.y_m - pose.y_m);
    if (l.converged && err > 0.5) ++f.sure_and_wrong;
    if (l.converged && !f.converged_after_m) f.converged_after_m = res.distance_m;
    if (f.converged_after_m) {
      if (!loc.trusted && loc.last_t) f.lost_s += t - *loc.last_t;
      ++f.estimates;
      loc.sum_sq += err * err;
      const double yaw = nav::RadToDeg(nav::WrapAngle(l.yaw_rad - pose.yaw_rad));
      loc.yaw_sum_sq += yaw * yaw;
      f.max_m = std::max(f.max_m, err);
      f.rms_m = std::sqrt(loc.sum_sq / f.estimates);
      f.heading_rms_deg = std::sqrt(loc.yaw_sum_sq / f.estimates);
    }
    loc.trusted = l.converged;
    loc.last_t = t;
  });

  // The modules of `idog run`, in its order; the handle when the scenario has a hand on it.
  std::vector<std::unique_ptr<Module>> modules;
  VisionModule* vision = nullptr;
  HandleModule* handle = nullptr;
  std::vector<const char*> names = {"vision", "laser", "controller", "robot"};
  if (sc.localization_start) names.push_back("localization");
  if (sc.goal_place) names.push_back("route");
  // The user asks for the scenario's place with the handle, through the handle module: the
  // right button held once for each place until it is said, then clicked twice.
  std::vector<devices::sim::ScriptedPress> presses = sc.presses;
  if (sc.goal_place) {
    const PlacesLoad places = LoadPlaces(sc.places_path);
    std::size_t k = 0;
    while (k < places.places.size() && places.places[k].name != res.place) ++k;
    std::vector<devices::sim::ScriptedPress> asking;
    double t = 0.5;
    auto press = [](double at_s, const char* gesture) {
      devices::sim::ScriptedPress p;
      p.t_s = at_s;
      p.button = "right";
      p.gesture = gesture;
      return p;
    };
    for (std::size_t j = 0; j <= k; ++j, t += 2.0) asking.push_back(press(t, "hold1"));
    asking.push_back(press(t, "click2"));
    presses.insert(presses.begin(), asking.begin(), asking.end());
  }
  if (!presses.empty()) names.push_back("handle");
  std::vector<ButtonChange> changes = HandMoves(presses);
  std::size_t next_change = 0;
  std::vector<bool> pressed_at(presses.size(), false);  // Presses at a place, once each.
  for (const char* name : names) {
    std::unique_ptr<Module> m = MakeModule(name, ctx);
    if (auto* h = dynamic_cast<HandleModule*>(m.get())) handle = h;
    if (auto* v = dynamic_cast<VisionModule*>(m.get())) {
      vision = v;
      if (options.on_frame) v->SetReportTap(options.on_frame, options.keep_edges);
    }
    if (const Status st = m->Start(); !st.ok()) {
      for (auto it = modules.rbegin(); it != modules.rend(); ++it) (*it)->Stop();
      res.wall_time_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
      res.speech.push_back(
          {0, std::string("the ") + name + " module cannot start: " + st.message()});
      return res;
    }
    modules.push_back(std::move(m));
  }

  // The next world of a journey, laid down with its start at the robot's x (see SimRunOptions).
  auto next_world = [&]() -> const Scenario& {
    const std::size_t n = 1 + options.then.size();
    const std::size_t k = (world_index + 1) % n;
    return k == 0 ? sc : options.then[k - 1];
  };
  auto fits = [&](const Scenario& next) {
    const double dx = pose.x_m - next.start.x_m;
    if (std::abs(pose.y_m) + robot_radius_m + 0.25 > next.world.width_m / 2) return false;
    for (const auto& o : next.world.obstacles) {
      const cv::Point2d c = o.centre_m + cv::Point2d(dx, 0);
      if (std::hypot(c.x - pose.x_m, c.y - pose.y_m) - o.BoundingRadius() < 2.0) return false;
    }
    return true;
  };
  auto lay_down = [&](const Scenario& next) {
    const double dx = pose.x_m - next.start.x_m, t0 = res.duration_s;
    devices::sim::World w = next.world;  // Built: its doors are placed from its seed.
    w.length_m += dx;
    for (auto& o : w.obstacles) {  // Where they are at the world's time 0, and walk from then.
      o.centre_m.x += dx;
      o.walks_after_s += t0;
    }
    for (auto& d : w.doors) d.x_m += dx;
    if (vision) vision->WaitIdle();  // No frame is being rendered from the old world.
    current.world = std::move(w);
    current.name = next.name;
    current.duration_s = next.duration_s;
    goal_x = (next.goal_x_m ? *next.goal_x_m : next.world.length_m - 3.0) + dx;
    world_index = (world_index + 1) % (1 + options.then.size());
    world_since_s = ctx.Now();
    next_world_due = false;
  };
  auto sample_memory = [&] { res.memory.push_back({ctx.Now(), ResidentMegabytes()}); };

  // Virtual time: everything due now runs (a frame in hand is finished first), then the clock
  // moves to the next timer due (NextTimerWait), at most kMaxStep and never past
  // the next hand move: no polls where nothing is due (a 1 ms tick cost most of a run's CPU).
  constexpr auto kMaxStep = std::chrono::milliseconds(10);
  constexpr auto kFallbackStep = std::chrono::milliseconds(1);
  auto settle = [&] {
    io.poll();
    // A frame finished posts its result: run it (and what it sets off) now.
    if (vision && vision->WaitIdle()) io.poll();
  };
  auto next_step = [&]() -> AppClock::duration {
    // What is due runs first (a timer armed for now by a handler), then the earliest timer's
    // wait is the step.
    const std::optional<AppClock::duration> wait = NextTimerWait(io);
    AppClock::duration d = wait.value_or(kMaxStep);
    // Still something due that the polls did not run: move on as a ticking clock would.
    if (d <= AppClock::duration::zero()) d = kFallbackStep;
    d = std::min<AppClock::duration>(d, kMaxStep);
    if (handle && next_change < changes.size()) {
      const AppClock::duration to_move =
          Seconds(changes[next_change].t_s - ctx.Now()) + std::chrono::nanoseconds(1);
      if (to_move > AppClock::duration::zero()) d = std::min(d, to_move);
    }
    return d;
  };
  settle();
  const double end_s = options.loop_s > 0 ? options.loop_s : 1e18;
  double next_memory_s = 0;
  while (!done && ctx.Now() < end_s) {
    if (ctx.Now() - world_since_s >= current.duration_s) {
      res.stuck = journey;  // No headway for a world's whole duration.
      break;
    }
    if (journey && ctx.Now() >= next_memory_s) {
      sample_memory();
      if (options.on_progress) options.on_progress(res);
      next_memory_s += options.memory_every_s;
    }
    if (next_world_due && fits(next_world())) lay_down(next_world());
    const AppClock::duration step = next_step();
    if (vision) vision->WaitIdle();  // The world's walkers change only while no frame renders.
    current.world.Yield({pose.x_m, pose.y_m}, robot_radius_m, ctx.Now(),
                        std::chrono::duration<double>(step).count());
    clock.Advance(step);
    // Presses at places come in the order listed, as a route's directions do: each waits for
    // the one before it (a way in and back out passes the same places twice).
    for (std::size_t i = 0; handle && i < presses.size(); ++i) {
      const auto& p = presses[i];
      if (!p.at_m || pressed_at[i]) continue;
      if (std::hypot(pose.x_m - p.at_m->x, pose.y_m - p.at_m->y) <= p.within_m) {
        pressed_at[i] = true;
        AddHandMoves(p, ctx.Now(), changes, next_change);
      }
      break;
    }
    while (handle && next_change < changes.size() && changes[next_change].t_s <= ctx.Now()) {
      handle->ButtonChange(changes[next_change].button, changes[next_change].pressed);
      ++next_change;
    }
    settle();
    if (options.realtime) {
      std::this_thread::sleep_until(wall_start + ctx.Elapsed());
    }
  }
  if (journey) {
    sample_memory();
    if (options.loop_s > 0 && !res.stuck && res.collisions == 0) res.reached_goal = true;
  }
  for (auto it = modules.rbegin(); it != modules.rend(); ++it) (*it)->Stop();
  io.poll();

  res.time_to_parallel_s = parallel_s;
  res.time_to_settle_s = settled.done;
  res.heading_rms_deg = heading_n ? std::sqrt(heading_ss / heading_n) : 0.0;
  res.lateral_rms_m = lateral_n ? std::sqrt(lateral_ss / lateral_n) : 0.0;
  res.vision_found_ratio = res.frames ? static_cast<double>(found) / res.frames : 0.0;
  res.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return res;
}

namespace {

cv::Scalar StateColour(nav::GuideState s) {
  if (s == nav::GuideState::kAvoiding) return {0, 140, 255};
  if (s == nav::GuideState::kPaused || s == nav::GuideState::kFault) return {0, 0, 255};
  return {0, 160, 0};
}

// The user's path: blue beside the robot, magenta while following behind it in single file.
template <typename ToPixel>
void DrawUserPath(cv::Mat& img, const SimResult& res, ToPixel P) {
  for (std::size_t i = 1; i < res.trace.size(); ++i) {
    const auto& a = res.trace[i - 1];
    const auto& b = res.trace[i];
    const cv::Scalar c = b.single_file ? cv::Scalar(200, 0, 200) : cv::Scalar(220, 120, 0);
    cv::line(img, P(a.user_m.x, a.user_m.y), P(b.user_m.x, b.user_m.y), c, 1, cv::LINE_AA);
  }
}

// A floor-plan world: the map around the start, the goal and the path, north up, to scale.
cv::Mat PlotMapRun(const Scenario& sc, const SimResult& res) {
  const devices::sim::OccupancyGrid& map = *sc.world.map;
  cv::Point2d lo(sc.start.x_m, sc.start.y_m), hi = lo;
  auto take = [&](cv::Point2d p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  };
  if (sc.goal_xy_m) take(*sc.goal_xy_m);
  for (const auto& t : res.trace) take({t.pose.x_m, t.pose.y_m});
  const double pad = 4.0;
  lo -= cv::Point2d(pad, pad);
  hi += cv::Point2d(pad, pad);
  lo = {std::max(lo.x, map.origin_m().x), std::max(lo.y, map.origin_m().y)};
  hi = {std::min(hi.x, map.max_m().x), std::min(hi.y, map.max_m().y)};
  const double scale = std::min(1300.0 / (hi.x - lo.x), 900.0 / (hi.y - lo.y));  // Pixels a metre.
  const int width = static_cast<int>((hi.x - lo.x) * scale),
            height = static_cast<int>((hi.y - lo.y) * scale);
  const int footer = 60, canvas = std::max(width, 820);  // Room for the caption.
  auto P = [&](double x, double y) {
    return cv::Point(static_cast<int>((x - lo.x) * scale), static_cast<int>((hi.y - y) * scale));
  };
  // The map's cells in view, resampled to the plot.
  const cv::Mat picture = map.Picture();
  const double res_m = map.resolution_m();
  const int c0 = static_cast<int>((lo.x - map.origin_m().x) / res_m);
  const int c1 = static_cast<int>((hi.x - map.origin_m().x) / res_m);
  const int r0 = map.rows() - static_cast<int>((hi.y - map.origin_m().y) / res_m);
  const int r1 = map.rows() - static_cast<int>((lo.y - map.origin_m().y) / res_m);
  const cv::Rect view = cv::Rect(c0, r0, c1 - c0, r1 - r0) & cv::Rect(0, 0, map.cols(), map.rows());
  cv::Mat gray, img(height + footer, canvas, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::resize(picture(view), gray, cv::Size(width, height), 0, 0, cv::INTER_NEAREST);
  cv::cvtColor(gray, img(cv::Rect(0, 0, width, height)), cv::COLOR_GRAY2BGR);
  for (const auto& o : sc.world.obstacles) {
    if (o.Moves()) {
      const cv::Point2d a = o.centre_m, b = o.CentreAt(res.duration_s);
      cv::line(img, P(a.x, a.y), P(b.x, b.y), cv::Scalar(180, 180, 255), 1);
    }
    const cv::Point2d c = o.centre_m;
    if (o.shape == devices::sim::Obstacle::Shape::kCylinder) {
      cv::circle(img, P(c.x, c.y), std::max(2, static_cast<int>(o.radius_m * scale)),
                 cv::Scalar(0, 0, 200), cv::FILLED);
    } else {
      cv::rectangle(img, P(c.x - o.size_m.x / 2, c.y + o.size_m.y / 2),
                    P(c.x + o.size_m.x / 2, c.y - o.size_m.y / 2), cv::Scalar(0, 0, 200),
                    cv::FILLED);
    }
  }
  if (sc.goal_xy_m) {
    const cv::Point g = P(sc.goal_xy_m->x, sc.goal_xy_m->y);
    cv::circle(img, g, std::max(4, static_cast<int>(sc.goal_radius_m * scale)),
               cv::Scalar(200, 0, 0), 2, cv::LINE_AA);
    cv::putText(img, "goal", g + cv::Point(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(200, 0, 0), 1, cv::LINE_AA);
  }
  const cv::Point s = P(sc.start.x_m, sc.start.y_m);
  cv::drawMarker(img, s, cv::Scalar(0, 0, 0), cv::MARKER_TRIANGLE_UP, 14, 2);
  cv::putText(img, "start", s + cv::Point(8, 16), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  DrawUserPath(img, res, P);
  for (std::size_t i = 1; i < res.trace.size(); ++i) {
    const auto& a = res.trace[i - 1];
    const auto& b = res.trace[i];
    cv::line(img, P(a.pose.x_m, a.pose.y_m), P(b.pose.x_m, b.pose.y_m), StateColour(b.state), 2,
             cv::LINE_AA);
  }
  // The turns iDog made, each marked where it began: L, R, or U for all the way round.
  for (const auto& t : res.turns) {
    const cv::Point p = P(t.x_m, t.y_m);
    cv::circle(img, p, 9, cv::Scalar(160, 0, 160), 2, cv::LINE_AA);
    const std::string letter = t.side == "left" ? "L" : t.side == "right" ? "R" : "U";
    cv::putText(img, letter, p + cv::Point(-5, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(160, 0, 160), 1, cv::LINE_AA);
  }
  // A 5 m scale bar.
  const cv::Point bar(10, height - 12);
  cv::line(img, bar, bar + cv::Point(static_cast<int>(5 * scale), 0), cv::Scalar(0, 0, 0), 3);
  cv::putText(img, "5 m", bar + cv::Point(0, -6), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  char text[300];
  char shortest[64] = "no free path";
  if (res.shortest_path_m) {
    std::snprintf(shortest, sizeof shortest, "shortest free path %.1f m", *res.shortest_path_m);
  }
  std::snprintf(text, sizeof text,
                "%s: %s after %.1f s, %.1f m driven (%s), collisions %d; user %d, nearest %.2f m",
                res.scenario.c_str(), res.reached_goal ? "reached the goal" : "ended",
                res.duration_s, res.distance_m, shortest, res.collisions, res.user_collisions,
                res.min_user_clearance_m);
  cv::putText(img, text, cv::Point(10, height + 22), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img,
              "north up; grey walls and unknown; green guiding, orange avoiding, red stopped; "
              "thin blue the user (magenta behind); blue goal; purple L, R, U turns",
              cv::Point(10, height + 44), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1,
              cv::LINE_AA);
  return img;
}

}  // namespace

cv::Mat PlotRun(const Scenario& sc, const SimResult& res) {
  if (sc.world.kind == devices::sim::WorldKind::kMap && sc.world.map) return PlotMapRun(sc, res);
  const devices::sim::World& w = sc.world;
  const int width = 1400, margin = 50;
  const double side = w.SideWallY();
  double x_max = w.length_m;
  if (!res.trace.empty())
    x_max = std::min(w.length_m, std::max(10.0, res.trace.back().pose.x_m + 5.0));
  const double sx = (width - 2 * margin) / (x_max + 1.0);
  const double sy = std::min(sx * 8.0, 240.0 / side);  // Lateral stretch, at most 8x.
  const int height = static_cast<int>(2 * side * sy) + 2 * margin + 50;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  auto P = [&](double x, double y) {
    return cv::Point(static_cast<int>(margin + (x + 1.0) * sx),
                     static_cast<int>(margin + (side - y) * sy));
  };
  // Walls or facades, and the sidewalk's edges.
  cv::line(img, P(-1, side), P(x_max, side), cv::Scalar(0, 0, 0), 2);
  cv::line(img, P(-1, -side), P(x_max, -side), cv::Scalar(0, 0, 0), 2);
  if (w.kind == devices::sim::WorldKind::kSidewalk) {
    for (double y : {w.width_m / 2, -w.width_m / 2})
      cv::line(img, P(-1, y), P(x_max, y), cv::Scalar(150, 150, 150), 1);
  }
  for (const auto& d : w.doors) {
    if (d.x_m > x_max) continue;
    const double y = d.left ? side : -side;
    cv::line(img, P(d.x_m, y), P(d.x_m + d.width_m, y), cv::Scalar(60, 120, 200), 5);
  }
  cv::line(img, P(0, 0), P(x_max, 0), cv::Scalar(210, 210, 210), 1);  // The middle.
  // Obstacles at the start, with the track of moving ones over the run.
  for (const auto& o : w.obstacles) {
    const double t_end = res.duration_s;
    if (o.Moves()) {
      const cv::Point2d a = o.centre_m, b = o.CentreAt(t_end);
      cv::line(img, P(a.x, a.y), P(b.x, b.y), cv::Scalar(180, 180, 255), 1);
    }
    const cv::Point2d c = o.centre_m;
    if (o.shape == devices::sim::Obstacle::Shape::kCylinder) {
      cv::ellipse(img, P(c.x, c.y),
                  cv::Size(std::max(2, int(o.radius_m * sx)), std::max(2, int(o.radius_m * sy))), 0,
                  0, 360, cv::Scalar(0, 0, 200), cv::FILLED);
    } else {
      cv::rectangle(img, P(c.x - o.size_m.x / 2, c.y + o.size_m.y / 2),
                    P(c.x + o.size_m.x / 2, c.y - o.size_m.y / 2), cv::Scalar(0, 0, 200),
                    cv::FILLED);
    }
  }
  DrawUserPath(img, res, P);
  // The path, coloured by state.
  for (std::size_t i = 1; i < res.trace.size(); ++i) {
    const auto& a = res.trace[i - 1];
    const auto& b = res.trace[i];
    cv::Scalar c(0, 160, 0);
    if (b.state == nav::GuideState::kAvoiding) c = cv::Scalar(0, 140, 255);
    if (b.state == nav::GuideState::kPaused || b.state == nav::GuideState::kFault)
      c = cv::Scalar(0, 0, 255);
    cv::line(img, P(a.pose.x_m, a.pose.y_m), P(b.pose.x_m, b.pose.y_m), c, 2, cv::LINE_AA);
  }
  // Where the state changed.
  for (const auto& tr : res.transitions) {
    for (const auto& s : res.trace) {
      if (std::abs(s.t_s - std::chrono::duration<double>(tr.at).count()) < 0.051) {
        cv::drawMarker(img, P(s.pose.x_m, s.pose.y_m), cv::Scalar(120, 0, 120), cv::MARKER_DIAMOND,
                       10, 2);
        break;
      }
    }
  }
  // Scale along x every 5 m.
  for (double x = 0; x <= x_max; x += 5) {
    cv::line(img, P(x, -side) + cv::Point(0, 4), P(x, -side) + cv::Point(0, 10),
             cv::Scalar(0, 0, 0), 1);
    cv::putText(img, std::to_string(static_cast<int>(x)) + " m", P(x, -side) + cv::Point(-10, 24),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  char text[300];
  char clearance[48] = "no obstacles";
  if (res.min_clearance_m < 1e8) {
    std::snprintf(clearance, sizeof clearance, "min clearance %.2f m", res.min_clearance_m);
  }
  std::snprintf(text, sizeof text,
                "%s: %.1f s, %.1f m, collisions %d, %s, stops %d; user: %d collisions, nearest "
                "%.2f m, single file %.0f s",
                res.scenario.c_str(), res.duration_s, res.distance_m, res.collisions, clearance,
                res.stops, res.user_collisions, res.min_user_clearance_m, res.single_file_s);
  cv::putText(img, text, cv::Point(margin, height - 30), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  std::snprintf(text, sizeof text,
                "green guiding, orange avoiding, red stopped, diamonds = state changes; blue the "
                "user (magenta behind); lateral distances x%.1f",
                sy / sx);
  cv::putText(img, text, cv::Point(margin, height - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  return img;
}

}  // namespace idog::app
