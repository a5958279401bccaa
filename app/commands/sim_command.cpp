#include "app/commands/sim_command.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>

#include <nlohmann/json.hpp>

#include "app/commands/sim_runner.hpp"
#include "devices/camera/mjpeg_avi_writer.hpp"
#include "devices/media/media.hpp"
#include "devices/sim/random_world.hpp"
#include "nav_core/vision/vp_overlay.hpp"

namespace idog::app {
namespace {

// To the unit, as the nearest double to the decimal (0.239, never 0.23900000000000002): a
// whole number of units divided by the whole number of units in one.
double Round(double v, double unit) { return std::round(v / unit) / std::round(1 / unit); }

nlohmann::json ResultJson(const SimResult& r) {
  nlohmann::json j;
  j["scenario"] = r.scenario;
  j["reached_goal"] = r.reached_goal;
  j["duration_s"] = Round(r.duration_s, 0.01);
  j["distance_m"] = Round(r.distance_m, 0.001);
  j["collisions"] = r.collisions;
  j["min_clearance_m"] = r.min_clearance_m > 1e8 ? nlohmann::json(nullptr)
                                                 : nlohmann::json(Round(r.min_clearance_m, 0.001));
  if (r.min_clearance_m < 1e8) {
    j["min_clearance_where"] = {{"t_s", Round(r.min_clearance_t_s, 0.01)},
                                {"x_m", Round(r.min_clearance_at_m.x, 0.01)},
                                {"y_m", Round(r.min_clearance_at_m.y, 0.01)}};
  }
  j["min_wall_clearance_m"] = Round(r.min_wall_clearance_m, 0.001);
  j["min_user_clearance_m"] = Round(r.min_user_clearance_m, 0.001);
  j["min_user_clearance_where"] = {{"t_s", Round(r.min_user_clearance_t_s, 0.01)},
                                   {"x_m", Round(r.min_user_clearance_at_m.x, 0.01)},
                                   {"y_m", Round(r.min_user_clearance_at_m.y, 0.01)}};
  j["user_collisions"] = r.user_collisions;
  j["single_file_s"] = Round(r.single_file_s, 0.01);
  j["path_m"] = Round(r.distance_m, 0.001);
  auto maybe = [](const std::optional<double>& v, double unit) {
    return v ? nlohmann::json(Round(*v, unit)) : nlohmann::json(nullptr);
  };
  j["goal_distance_m"] = maybe(r.goal_distance_m, 0.001);
  j["shortest_path_m"] = maybe(r.shortest_path_m, 0.001);
  nlohmann::json turns = nlohmann::json::array();
  for (const auto& t : r.turns) {
    turns.push_back({{"t_s", Round(t.t_s, 0.01)},
                     {"side", t.side},
                     {"x_m", Round(t.x_m, 0.001)},
                     {"y_m", Round(t.y_m, 0.001)}});
  }
  j["turns"] = turns;
  j["heading_rms_deg"] = Round(r.heading_rms_deg, 0.001);
  j["lateral_rms_m"] = Round(r.lateral_rms_m, 0.0001);
  j["time_to_parallel_s"] = r.time_to_parallel_s
                                ? nlohmann::json(Round(*r.time_to_parallel_s, 0.01))
                                : nlohmann::json(nullptr);
  j["time_to_settle_s"] = r.time_to_settle_s ? nlohmann::json(Round(*r.time_to_settle_s, 0.01))
                                             : nlohmann::json(nullptr);
  j["stops"] = r.stops;
  j["vision_found_ratio"] = Round(r.vision_found_ratio, 0.001);
  j["frames"] = r.frames;
  j["wall_time_s"] = Round(r.wall_time_s, 0.001);
  j["speedup"] = r.wall_time_s > 0 ? Round(r.duration_s / r.wall_time_s, 0.01) : 0.0;
  nlohmann::json changes = nlohmann::json::array();
  for (const auto& t : r.transitions) {
    changes.push_back({{"t_s", Round(std::chrono::duration<double>(t.at).count(), 0.01)},
                       {"from", nav::ToString(t.from)},
                       {"to", nav::ToString(t.to)},
                       {"reason", nav::ToString(t.reason)}});
  }
  j["state_changes"] = changes;
  nlohmann::json said = nlohmann::json::array();
  for (const auto& s : r.speech) said.push_back({{"t_s", Round(s.t_s, 0.01)}, {"text", s.text}});
  j["speech"] = said;
  j["said"] = r.said;
  j["worlds_completed"] = r.worlds_completed;
  j["stuck"] = r.stuck;
  j["faults"] = r.faults;
  j["stale_stops"] = r.stale_stops;
  j["log_lines"] = r.log_lines;
  nlohmann::json log = nlohmann::json::array();
  for (const auto& l : r.log) log.push_back({{"t_s", Round(l.t_s, 0.01)}, {"line", l.text}});
  j["log"] = log;
  j["quick_repeats"] = r.quick_repeats;
  if (!r.place.empty()) {
    j["place"] = r.place;
    j["reached_place"] = r.reached_goal && r.arrival_said;
  }
  if (r.localization) {
    const SimResult::Localization& l = *r.localization;
    j["localization"] = {{"estimates", l.estimates},
                         {"rms_m", Round(l.rms_m, 0.001)},
                         {"max_m", Round(l.max_m, 0.001)},
                         {"heading_rms_deg", Round(l.heading_rms_deg, 0.01)},
                         {"converged_after_m", maybe(l.converged_after_m, 0.01)},
                         {"lost_s", Round(l.lost_s, 0.01)},
                         {"sure_and_wrong", l.sure_and_wrong}};
  }
  if (!r.memory.empty()) {
    nlohmann::json memory = nlohmann::json::array();
    for (const auto& m : r.memory) {
      memory.push_back({{"t_s", Round(m.t_s, 0.1)}, {"rss_mb", Round(m.rss_mb, 0.01)}});
    }
    j["memory"] = memory;
  }
  return j;
}

}  // namespace

int RunSimCommand(const SimCommandArgs& args, std::ostream& out, std::ostream& err) {
  std::vector<devices::sim::Scenario> worlds;
  for (const std::string& path : args.scenario_paths) {
    devices::sim::ScenarioLoad load = devices::sim::LoadScenario(path);
    if (!load.scenario) {
      err << "idog sim: the scenario " << path << " cannot be used:\n";
      for (const auto& e : load.errors) err << "  " << e << "\n";
      return 2;
    }
    worlds.push_back(std::move(*load.scenario));
  }
  if (args.floor_plan_path && !args.random_seed) {
    err << "idog sim: --floor-plan goes with --random SEED\n";
    return 2;
  }
  if (args.random_seed && args.floor_plan_path) {
    devices::sim::ScenarioLoad load = devices::sim::LoadScenario(*args.floor_plan_path);
    if (!load.scenario) {
      err << "idog sim: the floor plan " << *args.floor_plan_path << " cannot be used:\n";
      for (const auto& e : load.errors) err << "  " << e << "\n";
      return 2;
    }
    auto random = devices::sim::RandomFloorPlanScenario(*args.random_seed, *load.scenario);
    if (!random) {
      err << "idog sim: " << *args.floor_plan_path
          << " is not a floor plan with a free way from its start to its goal\n";
      return 2;
    }
    // Saved elsewhere, the map is named from where the saved file will be.
    if (args.save_scenario_path) {
      namespace fs = std::filesystem;
      fs::path map(random->world.map_file);
      if (map.is_relative()) map = fs::path(*args.floor_plan_path).parent_path() / map;
      const fs::path out_dir = fs::absolute(*args.save_scenario_path).parent_path();
      random->world.map_file = fs::relative(fs::absolute(map), out_dir).lexically_normal().string();
    }
    worlds.push_back(std::move(*random));
  } else if (args.random_seed) {
    worlds.push_back(devices::sim::RandomScenario(*args.random_seed));
  }
  if (worlds.empty()) {
    err << "idog sim: give a scenario (--scenario FILE) or a seed (--random SEED)\n";
    return 2;
  }
  if (args.texture_seed) {
    for (devices::sim::Scenario& w : worlds) {
      w.world.texture_seed = *args.texture_seed;
      w.world.Build();  // A corridor's doors follow from the seed.
    }
  }
  if (args.save_scenario_path) {
    if (worlds.size() != 1) {
      err << "idog sim: --save-scenario writes one scenario, not a journey\n";
      return 2;
    }
    std::ofstream file(*args.save_scenario_path);
    file << devices::sim::ScenarioToml(
        worlds.front(), args.random_seed
                            ? "Made by `idog sim --random " + std::to_string(*args.random_seed) +
                                  (args.floor_plan_path ? " --floor-plan " + *args.floor_plan_path
                                                        : std::string()) +
                                  "`."
                            : std::string());
    if (!file.flush()) {
      err << "idog sim: cannot write the scenario " << *args.save_scenario_path << "\n";
      return 2;
    }
  }
  const bool journey = worlds.size() > 1 || args.loop_hours;
  for (const auto& w : worlds) {
    if (journey && w.world.kind == devices::sim::WorldKind::kMap) {
      err << "idog sim: " << w.name
          << " is a floor plan; a journey (several scenarios, --loop-hours) goes through "
             "corridor and sidewalk worlds, laid end to end\n";
      return 2;
    }
  }
  if (journey && (args.plot_path || args.video_path || args.realtime || args.trace_path)) {
    err << "idog sim: --plot, --video, --trace and --realtime are for one scenario, not a "
           "journey\n";
    return 2;
  }
  if (args.loop_hours && !(*args.loop_hours > 0 && *args.loop_hours <= 1000)) {
    err << "idog sim: --loop-hours must be above 0 and at most 1000\n";
    return 2;
  }
  const devices::sim::Scenario& sc = worlds.front();
  Config config = SimDefaultConfig();
  if (args.config_path) {
    const ConfigLoad c = LoadConfig(*args.config_path);
    if (!c.config) {
      err << "idog sim: the config " << *args.config_path << " has errors:\n";
      for (const auto& e : c.errors) err << "  " << e << "\n";
      return 2;
    }
    config = *c.config;
  }
  SimRunOptions options;
  options.realtime = args.realtime;
  options.then.assign(worlds.begin() + 1, worlds.end());
  if (args.loop_hours) options.loop_s = *args.loop_hours * 3600;
  options.keep_trace = !args.loop_hours;
  if (args.loop_hours) {
    options.on_progress = [&err](const SimResult& r) {
      char line[200];
      std::snprintf(line, sizeof line,
                    "idog sim: %.2f h simulated, %d world(s), %d collision(s), %d late "
                    "stream(s), resident %.1f MB\n",
                    r.memory.back().t_s / 3600, r.worlds_completed, r.collisions, r.stale_stops,
                    r.memory.back().rss_mb);
      err << line << std::flush;
    };
  }
  std::unique_ptr<devices::camera::MjpegAviWriter> video;
  if (args.video_path) {
    std::string why;
    devices::camera::MjpegAviWriterOptions vo;
    vo.fps = sc.camera_fps;
    video = devices::camera::MjpegAviWriter::Open(
        *args.video_path, cv::Size(sc.camera.width, sc.camera.height + 40), vo, &why);
    if (!video) {
      err << "idog sim: cannot write the video " << *args.video_path
          << (why.empty() ? "" : ": " + why) << "\n";
      return 2;
    }
    options.keep_edges = true;
    options.on_frame = [&](const cv::Mat& frame, const nav::VpReport& r) {
      video->Write(nav::DrawVpOverlay(frame, r));
    };
  }
  const SimResult result = RunScenario(sc, config, options);
  if (video && !video->Close()) {
    err << "idog sim: the video " << *args.video_path << " is incomplete: " << video->error()
        << "\n";
    return 2;
  }
  if (args.trace_path) {
    std::ofstream csv(*args.trace_path);
    csv << "t_s,x_m,y_m,heading_deg,state,speed_mps,user_x_m,user_y_m,user_behind,"
           "user_clearance_m\n";
    for (const auto& t : result.trace) {
      char row[200];
      std::snprintf(row, sizeof row, "%.2f,%.3f,%.3f,%.1f,%s,%.3f,%.3f,%.3f,%d,%.3f\n", t.t_s,
                    t.pose.x_m, t.pose.y_m, t.pose.yaw_rad * 180 / 3.14159265358979323846,
                    nav::ToString(t.state), t.speed_mps, t.user_m.x, t.user_m.y,
                    t.single_file ? 1 : 0, t.user_clearance_m);
      csv << row;
    }
    if (!csv.flush()) {
      err << "idog sim: cannot write the trace " << *args.trace_path << "\n";
      return 2;
    }
  }
  if (args.plot_path) {
    std::string why;
    if (!media::WriteImage(*args.plot_path, PlotRun(sc, result), &why)) {
      err << "idog sim: cannot write the plot " << *args.plot_path
          << (why.empty() ? "" : ": " + why) << "\n";
      return 2;
    }
  }
  if (args.json) {
    out << ResultJson(result).dump() << "\n";
  } else {
    char clearance[64] = "no obstacles";
    if (result.min_clearance_m < 1e8) {
      std::snprintf(clearance, sizeof clearance, "closest obstacle %.2f m", result.min_clearance_m);
    }
    char parallel[32] = "never";
    if (result.time_to_parallel_s) {
      std::snprintf(parallel, sizeof parallel, "%.1f", *result.time_to_parallel_s);
    }
    char line[512];
    std::snprintf(
        line, sizeof line,
        "%s: %s after %.1f s, %.1f m driven, %d collision(s), %s, parallel after %s s, heading "
        "RMS %.2f deg, lateral RMS %.3f m, %d stop(s), vision found the VP in %.0f%% of %d "
        "frames; ran %.1fx real time\n",
        result.scenario.c_str(), result.reached_goal ? "reached the goal" : "ended",
        result.duration_s, result.distance_m, result.collisions, clearance, parallel,
        result.heading_rms_deg, result.lateral_rms_m, result.stops, 100 * result.vision_found_ratio,
        result.frames, result.wall_time_s > 0 ? result.duration_s / result.wall_time_s : 0.0);
    out << line;
    for (const auto& t : result.transitions) {
      out << "  " << Round(std::chrono::duration<double>(t.at).count(), 0.01)
          << " s: " << nav::ToString(t.from) << " -> " << nav::ToString(t.to) << " ("
          << nav::ToString(t.reason) << ")\n";
    }
  }
  if (journey && !args.json) {
    out << "  " << result.worlds_completed << " world(s) completed"
        << (result.stuck ? ", stuck" : "") << ", " << result.faults << " fault(s), "
        << result.stale_stops << " late stream(s), " << result.log_lines << " log line(s), "
        << result.quick_repeats.size() << " line(s) repeated within 2 s\n";
    if (!result.memory.empty()) {
      out << "  resident memory " << result.memory.front().rss_mb << " MB at the start, "
          << result.memory.back().rss_mb << " MB at the end\n";
    }
  }
  const bool failed =
      result.collisions > 0 || (journey && (result.stuck || result.stale_stops > 0));
  return failed ? 1 : 0;
}

}  // namespace idog::app
