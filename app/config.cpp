#include "app/config.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include <boost/asio/ip/address.hpp>

#include "accessibility/button_map.hpp"
#include "accessibility/command_map.hpp"
#include "app/tunables.hpp"
#include "devices/common/toml_reader.hpp"

namespace idog::app {
namespace {

using devices::TableReader;

void ReadCamera(TableReader& r, CameraConfig& c) {
  r.NonEmptyString("source", c.source,
                   "\"sim\", a camera (/dev/videoN), a video file or an image pattern");
  r.Integer("width", c.width, 32, 4096);
  r.Integer("height", c.height, 32, 4096);
  r.Number("fps", c.fps, 1, 120);
}

// The keys of `section` that can also be tuned live, with their one range (app/tunables.hpp).
void ReadTunables(TableReader& r, const std::string& section, nav::ControlOptions& c) {
  for (const Tunable& t : Tunables()) {
    if (t.section != section) continue;
    if (t.integer) {
      int v = static_cast<int>(t.get(c));
      r.Integer(t.key, v, static_cast<int>(t.min), static_cast<int>(t.max));
      t.set(c, v);
    } else {
      double v = t.get(c);
      r.Number(t.key, v, t.min, t.max);
      t.set(c, v);
    }
  }
}

// "HOST:PORT" for the live view; true when it is one.
bool ParseListen(const std::string& text, std::string& host, int& port) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) return false;
  host = text.substr(0, colon);
  const std::string p = text.substr(colon + 1);
  if (p.empty() || p.size() > 5 || p.find_first_not_of("0123456789") != std::string::npos)
    return false;
  port = std::stoi(p);
  if (port > 65535) return false;
  boost::system::error_code ec;
  boost::asio::ip::make_address(host, ec);
  return !ec;
}

}  // namespace

bool ViewConfig::Parse(std::string& host, int& port) const {
  return ParseListen(listen, host, port);
}

ConfigLoad ParseConfig(const std::string& text, const std::string& source) {
  ConfigLoad load;
  auto& errors = load.errors;
  const std::optional<toml::table> parsed = devices::ParseToml(text, source, errors);
  if (!parsed) return load;
  Config c;
  TableReader top(*parsed, "", source, errors);

  if (const toml::table* t = top.Table("camera")) {
    TableReader r(*t, "camera", source, errors);
    ReadCamera(r, c.camera);
    r.RejectUnknown();
  }
  if (const toml::table* t = top.Table("lidar")) {
    TableReader r(*t, "lidar", source, errors);
    r.NonEmptyString("port", c.lidar.port, "\"sim\" or the laser's serial port (/dev/ttyACM0)");
    int baud = static_cast<int>(c.lidar.baud);
    r.Integer("baud", baud, 9600, 1000000);
    c.lidar.baud = static_cast<unsigned>(baud);
    r.String("filter", c.lidar.filter, {"median", "average", "none"});
    r.Integer("filter_window", c.lidar.filter_window, 1, 31);
    if (c.lidar.filter_window % 2 == 0) {
      errors.push_back(source + ": 'lidar.filter_window' is " +
                       std::to_string(c.lidar.filter_window) + "; allowed: an odd number of beams");
    }
    r.RejectUnknown();
  }
  if (const toml::table* t = top.Table("robot")) {
    TableReader r(*t, "robot", source, errors);
    r.NonEmptyString("port", c.robot.port, "\"sim\" or the Create's serial port (/dev/ttyUSB0)");
    r.String("model", c.robot.model, {"create"});
    r.Number("max_speed_mps", c.robot.max_speed_mps, 0.05, 0.5);
    r.Bool("full_mode", c.robot.full_mode);
    r.RejectUnknown();
  }
  if (const toml::table* t = top.Table("handle")) {
    TableReader r(*t, "handle", source, errors);
    r.NonEmptyString("device", c.handle.device,
                     "\"none\", \"keyboard\" or the handle's input device (/dev/input/...)");
    r.Bool("deadman", c.handle.deadman);
    if (const toml::table* keys = r.Table("keys")) {
      TableReader k(*keys, "handle.keys", source, errors);
      for (const char* b : {"main", "up", "down", "left", "right", "deadman"}) {
        std::string name;
        k.String(b, name, {});
        if (name.empty()) continue;
        access::ButtonMap probe;
        std::string why;
        if (!probe.Add(name, access::Button::kMain, &why)) {
          k.Error(*keys->get(b), b, why.substr(why.find(' ') + 1));
        } else {
          c.handle.keys[b] = name;
        }
      }
      k.RejectUnknown();
    }
    if (const toml::table* g = r.Table("gestures")) {
      for (const auto& [key, node] : *g) {
        const std::string gesture(key.str());
        TableReader gr(*g, "handle.gestures", source, errors);
        std::string why;
        if (!access::ParseBinding(gesture, &why)) {
          gr.Error(node, gesture, why.substr(why.find(':') + 2));
          continue;
        }
        const auto* s = node.as_string();
        if (!s || !access::ParseUserAction(s->get())) {
          gr.Error(node, gesture,
                   "must name an action: \"start\", \"stop\", \"faster\", \"slower\", \"mute\", "
                   "\"why\", "
                   "\"status\" or \"release\"");
          continue;
        }
        c.handle.gestures[gesture] = s->get();
      }
    }
    r.RejectUnknown();
  }
  if (const toml::table* t = top.Table("audio")) {
    TableReader r(*t, "audio", source, errors);
    r.NonEmptyString("sink", c.audio.sink, "\"default\", an ALSA device name or \"wav:PATH\"");
    r.String("fallback", c.audio.fallback, {});
    r.String("voice", c.audio.voice.voice, {});
    r.Integer("rate_wpm", c.audio.voice.rate_wpm, 80, 450);
    r.Integer("pitch", c.audio.voice.pitch, 0, 100);
    r.Integer("volume", c.audio.voice.volume, 0, 200);
    r.String("messages", c.audio.messages, {});
    r.NonEmptyString("earcons", c.audio.earcons, "the folder of earcon WAV files");
    r.RejectUnknown();
  }
  if (const toml::table* t = top.Table("vision")) {
    TableReader r(*t, "vision", source, errors);
    std::string method = "robust";
    r.String("method", method, {"robust", "paper"});
    c.vision = method == "paper" ? nav::VpOptions::Paper() : nav::VpOptions::Robust();
    bool outdoor = false;
    r.Bool("outdoor", outdoor);
    if (outdoor) c.vision.scene = nav::VpScene::kOutdoor;
    r.Pair("principal_point_px", c.vision.principal_point_px, -10000, 10000);
    r.Number("canny_high_per_mean", c.vision.canny_high_per_mean, 0.01, 100);
    r.Number("reject_vertical_deg", c.vision.reject_vertical_deg, 0, 45);
    r.Number("reject_horizontal_deg", c.vision.reject_horizontal_deg, 0, 45);
    r.Number("band_top_fraction", c.vision.band_top_fraction, 0, 0.99);
    r.Number("band_bottom_fraction", c.vision.band_bottom_fraction, 0.01, 1);
    r.Integer("temporal_window", c.vision.temporal_window, 1, 100);
    r.RejectUnknown();
    if (const Status s = c.vision.Validate(); !s.ok())
      errors.push_back(source + ": " + s.message());
  }
  if (const toml::table* t = top.Table("control")) {
    TableReader r(*t, "control", source, errors);
    r.Number("period_s", c.control.period_s, nav::kPeriodRangeS.min, nav::kPeriodRangeS.max);
    r.Number("set_speed_mps", c.control.set_speed_mps, 0.05, 0.5);
    r.Number("accel_mps2", c.control.accel_mps2, 0.05, 2);
    ReadTunables(r, "control", c.control);
    r.Number("window_s", c.control.pid.window_s, 0.1, 60);
    r.Number("camera_hfov_deg", c.control.camera_hfov_deg, nav::kCameraHfovRangeDeg.min,
             nav::kCameraHfovRangeDeg.max);
    r.RejectUnknown();
  }
  if (const toml::table* t = top.Table("safety")) {
    TableReader r(*t, "safety", source, errors);
    ReadTunables(r, "safety", c.control);
    r.Number("decel_mps2", c.control.envelope.decel_mps2, 0.1, 5);
    r.Number("camera_stale_s", c.safety.camera_stale_s, 0.1, 5);
    r.Number("lidar_stale_s", c.safety.lidar_stale_s, 0.1, 5);
    r.Number("base_watchdog_s", c.safety.base_watchdog_s, 0.1, 5);
    r.Number("base_stale_s", c.safety.base_stale_s, 0.05, 5);
    r.Number("handle_stale_s", c.safety.handle_stale_s, 0.3, 10);
    r.Number("pass_clearance_m", c.control.passing.pass_clearance_m, 0.05, 1.5);
    r.RejectUnknown();
  }
  if (const toml::table* t = top.Table("guide")) {
    TableReader r(*t, "guide", source, errors);
    r.Bool("autostart", c.guide.autostart);
    std::string user_side = c.control.passing.user_side > 0 ? "left" : "right";
    r.String("user_side", user_side, {"left", "right"});
    c.control.passing.user_side = user_side == "left" ? 1 : -1;
    std::string keep_side = c.control.passing.keep_side > 0 ? "left" : "right";
    r.String("keep_side", keep_side, {"left", "right"});
    c.control.passing.keep_side = keep_side == "left" ? 1 : -1;
    r.Number("user_width_m", c.control.passing.user_width_m, 0, 1.5);
    r.Number("blocked_after_s", c.control.passing.blocked_after_s, 0.5, 120);
    // Junctions (issue 13): how wide an opening asked for must be, and whether openings are
    // said as iDog passes them.
    r.Number("min_turn_width_m", c.control.junctions.min_turn_width_m, 0.6, 5);
    r.Bool("announce_openings", c.control.junctions.announce_openings);
    r.RejectUnknown();
  }
  if (const toml::table* t = top.Table("sim")) {
    TableReader r(*t, "sim", source, errors);
    r.NonEmptyString("scenario", c.sim.scenario, "a scenario file");
    r.RejectUnknown();
  }
  if (const toml::table* t = top.Table("lcm")) {
    TableReader r(*t, "lcm", source, errors);
    r.NonEmptyString("url", c.lcm.url, "\"udpm://GROUP:PORT?ttl=N\"");
    r.String("key_file", c.lcm.key_file, {});
    r.Number("max_age_s", c.lcm.max_age_s, 0.05, 10);
    r.RejectUnknown();
    if (c.lcm.url.rfind("udpm://", 0) != 0 && c.lcm.url.rfind("memq://", 0) != 0) {
      errors.push_back(source + ": 'lcm.url' is \"" + c.lcm.url +
                       "\"; allowed: \"udpm://GROUP:PORT?ttl=N\" (or \"memq://\" for one "
                       "process)");
    }
  }
  if (const toml::table* t = top.Table("view")) {
    TableReader r(*t, "view", source, errors);
    r.String("listen", c.view.listen, {});
    r.String("token_file", c.view.token_file, {});
    r.Integer("max_viewers", c.view.max_viewers, 1, 64);
    r.Number("frames_per_s", c.view.frames_per_s, 0.5, 15);
    r.RejectUnknown();
    std::string host;
    int port = 0;
    if (!c.view.listen.empty() && !c.view.Parse(host, port)) {
      errors.push_back(source + ": 'view.listen' is \"" + c.view.listen +
                       "\"; allowed: \"ADDRESS:PORT\" with a numeric address (\"127.0.0.1:8080\"; "
                       "port 0 picks a free one), or \"\" for no live view");
    }
  }
  top.RejectUnknown();
  // The robot's limit caps the guiding speed.
  c.control.max_speed_mps = c.robot.max_speed_mps;
  if (c.control.set_speed_mps > c.control.max_speed_mps) {
    errors.push_back(source + ": 'control.set_speed_mps' is above 'robot.max_speed_mps'");
  }
  if (const Status s = c.control.Validate(); !s.ok() && errors.empty())
    errors.push_back(source + ": " + s.message());
  if (c.handle.deadman && !c.handle.keys.count("deadman") && c.handle.device != "keyboard") {
    errors.push_back(source + ": 'handle.deadman' is on but 'handle.keys.deadman' names no key");
  }
  if (!errors.empty()) return load;
  load.config = c;
  return load;
}

ConfigLoad LoadConfig(const std::string& path) {
  ConfigLoad load;
  // A directory opens as a stream and reads as empty, which would pass as "all defaults" and
  // run the simulated world: only a regular file (or a link to one) is a config.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    load.errors.push_back(path + ": cannot open the config file: it does not exist");
    return load;
  }
  if (!std::filesystem::is_regular_file(status)) {
    load.errors.push_back(
        path + ": cannot open the config file: " +
        (std::filesystem::is_directory(status) ? "it is a directory" : "it is not a regular file"));
    return load;
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  if (!in || in.bad()) {
    load.errors.push_back(path + ": cannot read the config file");
    return load;
  }
  return ParseConfig(ss.str(), path);
}

}  // namespace idog::app
