#include "app/sim_command.hpp"

#include <chrono>
#include <cstdio>
#include <ostream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "app/sim_runner.hpp"
#include "nav_core/vp_overlay.hpp"

namespace idog::app {
namespace {

double Round(double v, double unit) { return std::round(v / unit) * unit; }

nlohmann::json ResultJson(const SimResult& r) {
  nlohmann::json j;
  j["scenario"] = r.scenario;
  j["reached_goal"] = r.reached_goal;
  j["duration_s"] = Round(r.duration_s, 0.01);
  j["distance_m"] = Round(r.distance_m, 0.001);
  j["collisions"] = r.collisions;
  j["min_clearance_m"] = r.min_clearance_m > 1e8 ? nlohmann::json(nullptr)
                                                 : nlohmann::json(Round(r.min_clearance_m, 0.001));
  j["min_wall_clearance_m"] = Round(r.min_wall_clearance_m, 0.001);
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
  return j;
}

}  // namespace

int RunSimCommand(const SimCommandArgs& args, std::ostream& out, std::ostream& err) {
  const devices::sim::ScenarioLoad load = devices::sim::LoadScenario(args.scenario_path);
  if (!load.scenario) {
    err << "idog sim: the scenario cannot be used:\n";
    for (const auto& e : load.errors) err << "  " << e << "\n";
    return 2;
  }
  const devices::sim::Scenario& sc = *load.scenario;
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
  cv::VideoWriter video;
  if (args.video_path) {
    video.open(*args.video_path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), sc.camera_fps,
               cv::Size(sc.camera.width, sc.camera.height + 40));
    if (!video.isOpened()) {
      err << "idog sim: cannot write the video " << *args.video_path << "\n";
      return 2;
    }
    options.keep_edges = true;
    options.on_frame = [&](const cv::Mat& frame, const nav::VpReport& r) {
      video.write(nav::DrawVpOverlay(frame, r));
    };
  }
  const SimResult result = RunScenario(sc, config, options);
  if (args.plot_path) {
    bool ok = false;
    try {
      ok = cv::imwrite(*args.plot_path, PlotRun(sc, result));
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok) {
      err << "idog sim: cannot write the plot " << *args.plot_path << "\n";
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
  return result.collisions > 0 ? 1 : 0;
}

}  // namespace idog::app
