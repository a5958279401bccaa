#include "app/config.hpp"

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include <boost/asio/ip/address.hpp>

#include "accessibility/button_map.hpp"
#include "accessibility/command_map.hpp"
#include "accessibility/earcons.hpp"
#include "accessibility/messages.hpp"
#include "app/language.hpp"
#include "app/lcm/udpm.hpp"
#include "app/places.hpp"
#include "app/tunables.hpp"
#include "app/view/view_protocol.hpp"
#include "devices/common/small_file.hpp"
#include "devices/common/toml_reader.hpp"
#include "devices/sim/occupancy_map.hpp"
#include "devices/sim/scenario.hpp"

namespace idog::app {
namespace {

using devices::TableReader;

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

std::string Num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// "FILE:LINE:COLUMN: " of the first of `keys` (dotted paths) that the file sets, or "FILE: " when
// it sets none: a rule between two keys names the line of the one the caregiver wrote.
std::string At(const toml::table& top, const std::string& source,
               std::initializer_list<const char*> keys) {
  for (const char* key : keys) {
    if (const toml::node* n = top.at_path(key).node()) {
      return source + ":" + std::to_string(n->source().begin.line) + ":" +
             std::to_string(n->source().begin.column) + ": ";
    }
  }
  return source + ": ";
}

// One reader per section, each filling the options that section sets; a rule within a section
// is checked in its reader, a rule between sections in ParseConfig after all are read.

// A device named by its path: the path from the root (a device is never in the config's
// folder: "dev/idog-lidar" is a slash left out), or one of the words that are not paths.
void DevicePath(TableReader& r, const char* key, const std::string& value,
                std::initializer_list<const char*> words, const std::string& allowed) {
  for (const char* w : words) {
    if (value == w) return;
  }
  if (value.empty() || value.front() == '/') return;
  const std::string guess = value.rfind("dev/", 0) == 0 ? "/" + value : "/dev/" + value;
  r.Error(key, "is \"" + value + "\", not a path from the root; allowed: " + allowed +
                   " (did you mean \"" + guess + "\"?)");
}

// A sound output that looks like a file but is not written "wav:PATH" would be taken for an
// ALSA device's name, and fail when it is needed.
void SoundOutput(TableReader& r, const char* key, const std::string& value) {
  if (value.empty() || value.rfind("wav:", 0) == 0) return;
  const bool file_like = value.find('/') != std::string::npos ||
                         (value.size() > 4 && value.compare(value.size() - 4, 4, ".wav") == 0);
  if (file_like) {
    r.Error(key, "is \"" + value + "\", which looks like a file: a WAV file is written \"wav:" +
                     value + "\"; an ALSA device is a name such as \"default\" or \"plughw:1,0\"");
  }
}

void ReadCamera(TableReader& r, Config& config) {
  CameraConfig& c = config.camera;
  r.NonEmptyString("source", c.source,
                   "\"sim\", a camera (/dev/videoN), a video file or an image pattern");
  r.Integer("width", c.width, 32, 4096);
  r.Integer("height", c.height, 32, 4096);
  r.Number("fps", c.fps, 1, 120);
  r.Number("hfov_deg", c.hfov_deg, nav::kCameraHfovRangeDeg.min, nav::kCameraHfovRangeDeg.max);
}

void ReadLidar(TableReader& r, Config& config) {
  LidarConfig& c = config.lidar;
  r.NonEmptyString("port", c.port, "\"sim\" or the laser's serial port (/dev/ttyACM0)");
  DevicePath(r, "port", c.port, {"sim"}, "\"sim\" or the laser's serial port (/dev/idog-lidar)");
  int baud = static_cast<int>(c.baud);
  r.Integer("baud", baud, 9600, 1000000);
  c.baud = static_cast<unsigned>(baud);
  r.String("filter", c.filter, {"median", "average", "none"});
  r.Integer("filter_window", c.filter_window, 1, 31);
  r.Number("mount_x_m", c.mount_x_m, -1, 1);
  r.Number("mount_y_m", c.mount_y_m, -1, 1);
  r.Number("mount_yaw_deg", c.mount_yaw_deg, -180, 180);
  if (c.filter_window % 2 == 0) {
    r.Error("filter_window",
            "is " + std::to_string(c.filter_window) + "; allowed: an odd number of beams");
  }
}

void ReadRobot(TableReader& r, Config& config) {
  RobotConfig& c = config.robot;
  r.NonEmptyString("port", c.port, "\"sim\" or the Create's serial port (/dev/ttyUSB0)");
  DevicePath(r, "port", c.port, {"sim"}, "\"sim\" or the Create's serial port (/dev/idog-base)");
  r.String("model", c.model, {"create"});
  r.Number("max_speed_mps", c.max_speed_mps, 0.05, 0.5);
  r.Bool("full_mode", c.full_mode);
  r.String("stop_mode", c.stop_mode, {"passive", "safe"});
  r.Number("odometry_scale", c.odometry_scale, 0.8, 1.2);
  r.Number("wheel_base_m", c.wheel_base_m, 0.2, 0.35);
  r.StringList("simulated_on_purpose", c.simulated_on_purpose, 2);
  for (const std::string& d : c.simulated_on_purpose) {
    if (d != "camera" && d != "lidar") {
      r.Error("simulated_on_purpose", "names \"" + d + "\"; allowed: \"camera\", \"lidar\"");
    }
  }
}

// "\"start\", \"stop\", ... or \"turn_around\"": every action a gesture may name.
std::string ActionList() {
  std::string list;
  const std::size_t n = std::size(access::kUserActions);
  for (std::size_t i = 0; i < n; ++i) {
    list += (i == 0 ? "" : i + 1 == n ? " or " : ", ") + std::string("\"") +
            access::ToString(access::kUserActions[i]) + "\"";
  }
  return list;
}

void ReadHandleKeys(TableReader& k, const toml::table& keys, HandleConfig& c) {
  for (const char* b : {"main", "up", "down", "left", "right", "deadman"}) {
    std::string name;
    k.String(b, name, {});
    if (name.empty()) continue;
    access::ButtonMap probe;
    std::string why;
    if (!probe.Add(name, access::Button::kMain, &why)) {
      k.Error(*keys.get(b), b, why.substr(why.find(' ') + 1));
    } else {
      c.keys[b] = name;
    }
  }
}

void ReadHandleGestures(TableReader& gr, const toml::table& g, HandleConfig& c) {
  for (const auto& [key, node] : g) {
    const std::string gesture(key.str());
    std::string why;
    if (!access::ParseBinding(gesture, &why)) {
      // ParseBinding's "'X' is not a gesture: ..." without its own quote of the key.
      gr.Error(node, gesture, why.substr(why.find("is not a gesture")));
      continue;
    }
    const auto* s = node.as_string();
    if (!s || !access::ParseUserAction(s->get())) {
      gr.Error(node, gesture, "must name an action: " + ActionList());
      continue;
    }
    c.gestures[gesture] = s->get();
  }
}

void ReadHandle(TableReader& r, Config& config) {
  HandleConfig& c = config.handle;
  r.NonEmptyString("device", c.device,
                   "\"none\", \"keyboard\" or the handle's input device (/dev/input/...)");
  DevicePath(r, "device", c.device, {"none", "keyboard"},
             "\"none\", \"keyboard\" or the handle's input device (/dev/input/idog-handle)");
  r.Bool("deadman", c.deadman);
  r.Bool("grab", c.grab);
  if (const toml::table* keys = r.Table("keys")) {
    TableReader k(*keys, "handle.keys", r.source(), r.errors());
    ReadHandleKeys(k, *keys, c);
    k.RejectUnknown();
  }
  if (const toml::table* g = r.Table("gestures")) {
    TableReader gr(*g, "handle.gestures", r.source(), r.errors());
    ReadHandleGestures(gr, *g, c);
  }
}

void ReadAudio(TableReader& r, Config& config) {
  AudioConfig& c = config.audio;
  r.NonEmptyString("sink", c.sink, "\"default\", an ALSA device name or \"wav:PATH\"");
  r.String("fallback", c.fallback, {});
  r.NonEmptyString("language", c.language, "a language iDog speaks, such as \"en\"");
  if (const std::string why = LanguageProblem(c.language); !why.empty()) {
    r.Error("language", "is \"" + c.language + "\": " + why);
  } else {
    c.voice.voice = c.language;  // The language's own voice, unless one is named.
  }
  r.String("voice", c.voice.voice, {});
  r.Integer("rate_wpm", c.voice.rate_wpm, 80, 450);
  r.Integer("pitch", c.voice.pitch, 0, 100);
  r.Integer("volume", c.voice.volume, 0, 200);
  r.String("messages", c.messages, {});
  r.NonEmptyString("earcons", c.earcons, "the folder of earcon WAV files");
  r.String("without_sound", c.without_sound, {"refuse", "guide"});
  SoundOutput(r, "sink", c.sink);
  SoundOutput(r, "fallback", c.fallback);
  if (const std::string why = access::VoiceProblem(c.voice.voice); !why.empty()) {
    r.Error("voice", "is \"" + c.voice.voice + "\": " + why);
  }
}

void ReadVision(TableReader& r, Config& config) {
  nav::VpOptions& c = config.vision;
  std::string method = "robust";
  r.String("method", method, {"robust", "paper"});
  c = method == "paper" ? nav::VpOptions::Paper() : nav::VpOptions::Robust();
  bool outdoor = false;
  r.Bool("outdoor", outdoor);
  if (outdoor) c.scene = nav::VpScene::kOutdoor;
  r.Pair("principal_point_px", c.principal_point_px, -10000, 10000);
  r.Number("canny_high_per_mean", c.canny_high_per_mean, 0.01, 100);
  r.Number("reject_vertical_deg", c.reject_vertical_deg, 0, 45);
  r.Number("reject_horizontal_deg", c.reject_horizontal_deg, 0, 45);
  r.Number("band_top_fraction", c.band_top_fraction, 0, 0.99);
  r.Number("band_bottom_fraction", c.band_bottom_fraction, 0.01, 1);
  r.Integer("temporal_window", c.temporal_window, 1, 100);
  // Segments found on the frame shrunk to this width, measured again at full resolution
  // (0 = found at full resolution).
  r.Integer("segment_detection_width_px", c.segment_detection_width_px, 0, 100000);
  if (const Status s = c.Validate(); !s.ok()) {
    // The line of the key the rule is about.
    if (s.message().find("segment_detection_width_px") != std::string::npos) {
      r.Error({"segment_detection_width_px"}, s.message());
    } else {
      r.Error({"band_top_fraction", "band_bottom_fraction", "method"}, s.message());
    }
  }
}

void ReadControl(TableReader& r, Config& config) {
  nav::ControlOptions& c = config.control;
  r.Number("period_s", c.period_s, nav::kPeriodRangeS.min, nav::kPeriodRangeS.max);
  r.Number("set_speed_mps", c.set_speed_mps, 0.05, 0.5);
  r.Number("accel_mps2", c.accel_mps2, 0.05, 2);
  ReadTunables(r, "control", c);
  r.Number("window_s", c.pid.window_s, 0.1, 60);
  // The field of view is the camera's calibration now, beside its tilt.
  std::optional<double> moved;
  r.OptionalNumber("camera_hfov_deg", moved, -1e9, 1e9);
  if (moved) {
    r.Error("camera_hfov_deg",
            "has moved to the camera's section: write it as [camera] hfov_deg = " + Num(*moved));
  }
}

void ReadSafety(TableReader& r, Config& config) {
  SafetyConfig& c = config.safety;
  ReadTunables(r, "safety", config.control);
  r.Number("decel_mps2", config.control.envelope.decel_mps2, 0.1, 5);
  r.Number("camera_stale_s", c.camera_stale_s, 0.1, 5);
  r.Number("lidar_stale_s", c.lidar_stale_s, 0.1, 5);
  r.Number("base_watchdog_s", c.base_watchdog_s, 0.1, 5);
  r.Number("base_stale_s", c.base_stale_s, 0.05, 5);
  r.Number("handle_stale_s", c.handle_stale_s, 0.3, 10);
  r.Number("pass_clearance_m", config.control.passing.pass_clearance_m, 0.05, 1.5);
  r.Number("min_clearance_m", config.control.passing.min_clearance_m, 0.02, 1.5);
  r.Number("narrow_clearance_m", config.control.passing.narrow_clearance_m, 0.15, 1.5);
  r.Number("narrow_speed_mps", config.control.passing.narrow_speed_mps, 0.05, 0.5);
}

void ReadGuide(TableReader& r, Config& config) {
  nav::PassingOptions& p = config.control.passing;
  r.Bool("autostart", config.guide.autostart);
  std::string user_side = p.user_side > 0 ? "left" : "right";
  r.String("user_side", user_side, {"left", "right"});
  p.user_side = user_side == "left" ? 1 : -1;
  std::string keep_side = p.keep_side > 0 ? "left" : "right";
  r.String("keep_side", keep_side, {"left", "right"});
  p.keep_side = keep_side == "left" ? 1 : -1;
  r.Number("user_width_m", p.user_width_m, 0, 1.5);
  // The handle's geometry: where the user walks beside the robot.
  r.Number("user_beside_m", p.user_beside_m, 0.2, 1.5);
  r.Number("user_behind_m", p.user_behind_m, -0.5, 1.5);
  r.Number("user_follow_m", p.user_follow_m, 0.4, 2.0);
  r.Number("blocked_after_s", p.blocked_after_s, 0.5, 120);
  // Junctions (issue 13): how wide and how deep an opening asked for must be, and whether
  // openings are said as iDog passes them.
  r.Number("min_turn_width_m", config.control.junctions.min_turn_width_m, 0.6, 5);
  r.Number("min_turn_depth_m", config.control.junctions.min_turn_depth_m, 0.3, 5);
  r.Bool("announce_openings", config.control.junctions.announce_openings);
}

void ReadMap(TableReader& r, Config& config) {
  MapConfig& m = config.map;
  r.String("file", m.file, {});
  r.String("places", m.places, {});
  r.String("start", m.start, {});
  r.Number("start_x_m", m.start_x_m, -1e5, 1e5);
  r.Number("start_y_m", m.start_y_m, -1e5, 1e5);
  r.Number("start_heading_deg", m.start_heading_deg, -360, 360);
  if (m.start != "unknown" && m.start != "pose" &&
      !(m.start.rfind("place:", 0) == 0 && m.start.size() > 6)) {
    r.Error("start", "is \"" + m.start +
                         "\"; allowed: \"unknown\", \"pose\" (start_x_m, start_y_m, "
                         "start_heading_deg) or \"place:NAME\" (a place of the places file)");
  }
  if (m.file.empty() && (!m.places.empty() || m.start != "unknown")) {
    r.Error({"places", "start"},
            "'map.places' and 'map.start' need the floor plan: set 'map.file' (a map_server "
            "YAML file)");
  }
}

void ReadSim(TableReader& r, Config& config) {
  r.NonEmptyString("scenario", config.sim.scenario, "a scenario file");
}

void ReadLcm(TableReader& r, Config& config) {
  LcmConfig& c = config.lcm;
  r.NonEmptyString("url", c.url, "\"udpm://GROUP:PORT?ttl=N\"");
  r.String("key_file", c.key_file, {});
  r.Number("max_age_s", c.max_age_s, 0.05, 10);
  std::string why;
  if (!lcmbus::ParseUdpmUrl(c.url, &why)) {
    r.Error("url", "is \"" + c.url + "\": " + why + "; allowed: \"udpm://GROUP:PORT?ttl=N\"");
  }
}

void ReadView(TableReader& r, Config& config) {
  ViewConfig& c = config.view;
  r.String("listen", c.listen, {});
  r.String("token_file", c.token_file, {});
  r.Integer("max_viewers", c.max_viewers, 1, 64);
  r.Number("frames_per_s", c.frames_per_s, 0.5, 15);
  r.StringList("hosts", c.hosts, 16);
  std::string host;
  int port = 0;
  if (!c.listen.empty() && !c.Parse(host, port)) {
    r.Error("listen",
            "is \"" + c.listen +
                "\"; allowed: \"ADDRESS:PORT\" with a numeric address (\"127.0.0.1:8080\", "
                "\"[::]:8080\"; port 0 picks a free one), or \"\" for no live view");
  }
}

void ReadRecord(TableReader& r, Config& config) {
  RecordConfig& c = config.record;
  r.String("dir", c.dir, {});
  r.Number("max_mb", c.max_mb, 1, 1e7);
  r.Integer("keep", c.keep, 1, 10000);
}

// The errors in the order of the file's lines ("FILE:LINE:COLUMN: ..."; those with no line,
// rules about the whole file, last), so that the caregiver can go down the file once.
void SortByLine(std::vector<std::string>& errors, const std::string& source) {
  const auto line_of = [&](const std::string& e) {
    std::pair<long, long> at{LONG_MAX, 0};
    if (e.rfind(source + ":", 0) != 0) return at;
    char* end = nullptr;
    const char* p = e.c_str() + source.size() + 1;
    const long line = std::strtol(p, &end, 10);
    if (end == p) return at;
    at.first = line;
    if (*end == ':') at.second = std::strtol(end + 1, nullptr, 10);
    return at;
  };
  std::stable_sort(errors.begin(), errors.end(), [&](const std::string& a, const std::string& b) {
    return line_of(a) < line_of(b);
  });
}

struct Section {
  const char* name;
  void (*read)(TableReader&, Config&);
};

// Every section of the config file, in the order of config/idog.toml.
constexpr Section kSections[] = {
    {"camera", ReadCamera},   {"lidar", ReadLidar},   {"robot", ReadRobot},
    {"handle", ReadHandle},   {"audio", ReadAudio},   {"vision", ReadVision},
    {"control", ReadControl}, {"safety", ReadSafety}, {"guide", ReadGuide},
    {"map", ReadMap},         {"sim", ReadSim},       {"lcm", ReadLcm},
    {"view", ReadView},       {"record", ReadRecord},
};

}  // namespace

bool ViewConfig::Parse(std::string& host, int& port) const {
  const auto a = view::ParseListen(listen);
  if (!a) return false;
  host = a->host;
  port = a->port;
  return true;
}

// The files a config names, written relative, are in the config's own folder (where the
// caregiver put the config and what goes with it), wherever iDog is started from.
// The floor plan and its places: the plan reads, every place stands on its free floor with room
// for the robot, and the start is one of them or on the floor too.
void CheckBuilding(const toml::table& top, const std::string& source, const MapConfig& m,
                   std::vector<std::string>& errors) {
  if (m.file.empty()) return;
  const devices::sim::MapLoad plan = devices::sim::LoadOccupancyMap(m.file);
  for (const std::string& e : plan.errors) {
    errors.push_back(At(top, source, {"map.file"}) + "'map.file': " + e);
  }
  std::vector<Place> places;
  if (!m.places.empty()) {
    PlacesLoad load = LoadPlaces(m.places);
    for (const std::string& e : load.errors) {
      errors.push_back(At(top, source, {"map.places"}) + "'map.places': " + e);
    }
    places = std::move(load.places);
  }
  // The robot's disc (0.17 m) and a little: a place nearer a wall than this cannot be reached.
  constexpr double kRoomM = 0.2;
  const auto on_floor = [&](double x, double y) {
    return plan.map && plan.map->WallDistance({x, y}) >= kRoomM;
  };
  for (const Place& p : places) {
    if (plan.map && !on_floor(p.x_m, p.y_m)) {
      errors.push_back(At(top, source, {"map.places"}) + "'map.places': " + m.places + ":" +
                       std::to_string(p.line) + ": the place \"" + p.name + "\" at (" +
                       Num(p.x_m) + ", " + Num(p.y_m) +
                       ") is not on the floor plan's free floor with room for the robot (" +
                       Num(kRoomM) + " m from every wall)");
    }
  }
  if (m.start.rfind("place:", 0) == 0) {
    const std::string name = m.start.substr(6);
    if (!m.places.empty() && !places.empty() && !FindPlace(places, name)) {
      std::string names;
      for (const Place& p : places) names += (names.empty() ? "" : ", ") + p.name;
      errors.push_back(At(top, source, {"map.start"}) + "'map.start': there is no place \"" +
                       name + "\" (the places: " + names + ")");
    } else if (m.places.empty()) {
      errors.push_back(At(top, source, {"map.start"}) +
                       "'map.start' names a place but 'map.places' names no places file");
    }
  } else if (m.start == "pose" && plan.map && !on_floor(m.start_x_m, m.start_y_m)) {
    errors.push_back(At(top, source, {"map.start_x_m", "map.start"}) + "'map.start_x_m', "
                     "'map.start_y_m': (" + Num(m.start_x_m) + ", " + Num(m.start_y_m) +
                     ") is not on the floor plan's free floor");
  }
}

void ResolvePaths(Config& c, const std::filesystem::path& folder) {
  if (folder.empty()) return;
  const bool camera_file = c.camera.source != "sim" &&
                           c.camera.source.find_first_not_of("0123456789") != std::string::npos;
  if (camera_file) c.camera.source = ResolveFrom(folder, c.camera.source);
  c.audio.sink = ResolveSoundOutput(folder, c.audio.sink);
  c.audio.fallback = ResolveSoundOutput(folder, c.audio.fallback);
  for (std::string* p : {&c.audio.messages, &c.audio.earcons, &c.sim.scenario, &c.lcm.key_file,
                         &c.view.token_file, &c.map.file, &c.map.places, &c.record.dir}) {
    *p = ResolveFrom(folder, *p);
  }
}

ConfigLoad ParseConfig(const std::string& text, const std::string& source,
                       const std::filesystem::path& folder) {
  ConfigLoad load;
  auto& errors = load.errors;
  const std::optional<toml::table> parsed = devices::ParseToml(text, source, errors);
  if (!parsed) return load;
  Config c;
  TableReader top(*parsed, "", source, errors);
  for (const Section& section : kSections) {
    if (const toml::table* t = top.Table(section.name)) {
      TableReader r(*t, section.name, source, errors);
      section.read(r, c);
      r.RejectUnknown();
    }
  }
  top.RejectUnknown();
  ResolvePaths(c, folder);
  // Rules between sections.
  // Files the config names: each a regular file of its kind's size; the simulated world's
  // scenario there when the robot is simulated (it is what runs), the keys when they exist
  // (made later with `idog keygen`; a missing one is said where it is used); and the live
  // view's token is never the bus's key, which would then travel to every browser that
  // authenticates.
  const struct {
    const std::string& path;
    const char* key;
    const char* what;
    std::uintmax_t max_bytes;
    bool may_be_missing;
  } files[] = {
      {c.sim.scenario, "sim.scenario", "scenario file", devices::sim::kMaxScenarioBytes,
       c.robot.port != "sim"},
      {c.lcm.key_file, "lcm.key_file", "key file", 4096, true},
      {c.view.token_file, "view.token_file", "token file", 4096, true},
  };
  for (const auto& f : files) {
    if (f.path.empty()) continue;
    if (const std::string p =
            devices::SmallFileProblem(f.path, f.max_bytes, f.what, f.may_be_missing);
        !p.empty()) {
      errors.push_back(At(*parsed, source, {f.key}) + "'" + f.key + "': " + p);
    }
  }
  // The language's sentences and the caregiver's own: there, and every line of them a message
  // iDog has with the placeholders it has (a misspelt name is a sentence never said). What
  // the language's file leaves out is said in English: noted, not refused.
  {
    const bool spoken = LanguageProblem(c.audio.language).empty();  // Else said above.
    const CatalogueLoad catalogue =
        LoadCatalogue(spoken ? c.audio.language : "en", c.audio.messages);
    for (const std::string& e : catalogue.errors) {
      const bool own = !c.audio.messages.empty() && e.rfind(c.audio.messages, 0) == 0;
      const char* key = own ? "audio.messages" : "audio.language";
      errors.push_back(At(*parsed, source, {key}) + "'" + key + "': " + e);
    }
    if (!catalogue.missing.empty()) {
      std::string names;
      for (const std::string& n : catalogue.missing) names += (names.empty() ? "" : ", ") + n;
      load.notes.push_back("the \"" + c.audio.language + "\" sentences leave out " +
                           std::to_string(catalogue.missing.size()) +
                           (catalogue.missing.size() == 1 ? " message" : " messages") +
                           ", said in English: " + names);
    }
  }
  // The earcons: every one there, a short mono sound at the speech's rate (without them the
  // user hears words with no sound before them, and a stop sounds like any other sentence).
  {
    access::EarconBank earcons;
    std::error_code ec;
    if (!std::filesystem::is_directory(c.audio.earcons, ec)) {
      errors.push_back(At(*parsed, source, {"audio.earcons"}) + "'audio.earcons' is \"" +
                       c.audio.earcons + "\": there is no such folder (iDog's own earcons are in " +
                       (DataDir() / "sounds").string() + ")");
    } else if (const Status s = earcons.Load(c.audio.earcons); !s.ok()) {
      errors.push_back(At(*parsed, source, {"audio.earcons"}) + "'audio.earcons': " + s.message());
    }
  }
  CheckBuilding(*parsed, source, c.map, errors);
  if (!c.view.token_file.empty() && !c.lcm.key_file.empty()) {
    std::error_code ec;
    if (c.view.token_file == c.lcm.key_file ||
        std::filesystem::equivalent(c.view.token_file, c.lcm.key_file, ec)) {
      errors.push_back(At(*parsed, source, {"view.token_file"}) +
                       "'view.token_file' is the LCM bus's key file; the page's token must be "
                       "a key of its own (make one with `idog keygen FILE`)");
    }
  }
  // Real or simulated is one choice for the whole robot: a real base steered by a simulated
  // camera or laser would drive through a world that is not there.
  if (c.robot.port != "sim") {
    const auto on_purpose = [&](const char* d) {
      return std::find(c.robot.simulated_on_purpose.begin(), c.robot.simulated_on_purpose.end(),
                       d) != c.robot.simulated_on_purpose.end();
    };
    const struct {
      bool simulated;
      const char* device;
      const char* key;
      const char* words;
    } sensors[] = {{c.camera.source == "sim", "camera", "camera.source", "the camera"},
                   {c.lidar.port == "sim", "lidar", "lidar.port", "the laser"}};
    for (const auto& s : sensors) {
      if (!s.simulated || on_purpose(s.device)) continue;
      errors.push_back(
          At(*parsed, source, {s.key, "robot.port"}) + "'robot.port' drives a real base (" +
          c.robot.port + ") but " + s.words + " is simulated ('" + s.key +
          "' is \"sim\" or left out): a real robot must see the real world. Name " + s.words +
          "'s device; for a bench test with the wheels off the floor, say "
          "so: [robot] simulated_on_purpose = [\"" +
          s.device + "\"]");
    }
  }
  // The camera's calibration is the guide's too (the corridor's direction from the vanishing
  // point).
  c.control.camera_hfov_deg = c.camera.hfov_deg;
  // The robot's limit caps the guiding speed.
  c.control.max_speed_mps = c.robot.max_speed_mps;
  if (c.control.set_speed_mps > c.control.max_speed_mps) {
    errors.push_back(At(*parsed, source, {"control.set_speed_mps", "robot.max_speed_mps"}) +
                     "'control.set_speed_mps' (" + Num(c.control.set_speed_mps) +
                     ") is above 'robot.max_speed_mps' (" + Num(c.robot.max_speed_mps) + ")");
  }
  if (const Status s = c.control.Validate(); !s.ok() && errors.empty())
    errors.push_back(At(*parsed, source, {"control", "safety", "guide"}) + s.message());
  if (c.handle.deadman && !c.handle.keys.count("deadman") && c.handle.device != "keyboard") {
    errors.push_back(At(*parsed, source, {"handle.deadman"}) +
                     "'handle.deadman' is on but 'handle.keys.deadman' names no key");
  }
  if (!errors.empty()) {
    SortByLine(errors, source);
    return load;
  }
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
  // A file that sets nothing (empty, or only notes) is a copy that went wrong, not a choice of
  // every default: every default is the simulated robot.
  std::vector<std::string> syntax;
  const auto table = devices::ParseToml(ss.str(), path, syntax);
  if (table && table->empty()) {
    load.errors.push_back(path +
                          ": the config file sets nothing (it is empty, or holds only notes); "
                          "copy " + (DataDir() / "config/real-robot.example.toml").string() +
                          " for a robot, or " + (DataDir() / "config/idog.toml").string() +
                          " for the simulated world");
    return load;
  }
  return ParseConfig(ss.str(), path, std::filesystem::absolute(path, ec).parent_path());
}

}  // namespace idog::app
