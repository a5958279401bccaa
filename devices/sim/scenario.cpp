#include "devices/sim/scenario.hpp"

#include "devices/common/small_file.hpp"

#include <numbers>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

#include "devices/common/toml_reader.hpp"
#include "nav_core/guide/guide_controller.hpp"
#include "nav_core/laser/people_tracker.hpp"

namespace idog::devices::sim {
namespace {

using devices::TableReader;

const toml::table* SubTable(const toml::table& root, const std::string& key,
                            const std::string& source, std::vector<std::string>& errors) {
  const toml::node* n = root.get(key);
  if (!n) return nullptr;
  if (!n->is_table()) {
    errors.push_back(source + ":" + std::to_string(n->source().begin.line) + ": '" + key +
                     "' must be a table, [" + key + "]");
    return nullptr;
  }
  return n->as_table();
}

std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;  // No control characters in a name.
    out += c;
  }
  return out + "\"";
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  std::string s = buf;
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (s.back() == '.') s += '0';
  return s == "-0.0" ? "0.0" : s;
}

}  // namespace

std::string ScenarioToml(const Scenario& s, const std::string& comment) {
  std::ostringstream o;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) o << "# " << line << "\n";
  o << "name = " << Quoted(s.name) << "\nduration_s = " << Num(s.duration_s) << "\n";
  const World& w = s.world;
  if (w.kind == WorldKind::kMap) {
    o << "\n[world]\nkind = \"map\"\nmap = " << Quoted(w.map_file)
      << "\nwall_height_m = " << Num(w.wall_height_m) << "\nlighting = " << Num(w.lighting)
      << "\ntexture_seed = " << w.texture_seed << "\n";
  } else {
    o << "\n[world]\nkind = \"" << (w.kind == WorldKind::kSidewalk ? "sidewalk" : "corridor")
      << "\"\nwidth_m = " << Num(w.width_m) << "\nlength_m = " << Num(w.length_m)
      << "\nwall_height_m = " << Num(w.wall_height_m) << "\nsetback_m = " << Num(w.setback_m)
      << "\nlighting = " << Num(w.lighting) << "\ntexture_seed = " << w.texture_seed << "\n";
  }
  if (w.laser_sees_user) o << "laser_sees_user = true\n";
  o << "\n[start]\nx_m = " << Num(s.start.x_m) << "\ny_m = " << Num(s.start.y_m)
    << "\nheading_deg = " << Num(s.start.yaw_rad * 180 / std::numbers::pi) << "\n";
  for (const Obstacle& ob : w.obstacles) {
    o << "\n[[obstacles]]\nx_m = " << Num(ob.centre_m.x) << "\ny_m = " << Num(ob.centre_m.y)
      << "\n";
    if (ob.shape == Obstacle::Shape::kCylinder) {
      o << "radius_m = " << Num(ob.radius_m) << "\n";
    } else {
      o << "size_m = [" << Num(ob.size_m.x) << ", " << Num(ob.size_m.y) << "]\n";
    }
    o << "height_m = " << Num(ob.height_m) << "\nshade = " << ob.shade << "\n";
    if (ob.velocity_mps.x != 0) o << "vx_mps = " << Num(ob.velocity_mps.x) << "\n";
    if (ob.velocity_mps.y != 0) o << "vy_mps = " << Num(ob.velocity_mps.y) << "\n";
    if (ob.walks_after_s != 0) o << "walks_after_s = " << Num(ob.walks_after_s) << "\n";
    if (ob.yields) o << "yields = true\n";
  }
  for (const ScriptedPress& p : s.presses) {
    if (p.at_m) {
      o << "\n[[presses]]\nat_x_m = " << Num(p.at_m->x) << "\nat_y_m = " << Num(p.at_m->y)
        << "\nwithin_m = " << Num(p.within_m);
    } else {
      o << "\n[[presses]]\nt_s = " << Num(p.t_s);
    }
    o << "\nbutton = " << Quoted(p.button) << "\ngesture = " << Quoted(p.gesture) << "\n";
  }
  if (s.goal_place) o << "\n[goal]\nplace = " << Quoted(*s.goal_place) << "\n";
  if (s.goal_xy_m) {
    o << "\n[goal]\nx_m = " << Num(s.goal_xy_m->x) << "\ny_m = " << Num(s.goal_xy_m->y)
      << "\nradius_m = " << Num(s.goal_radius_m) << "\n";
  } else if (s.goal_x_m) {
    o << "\n[goal]\nx_m = " << Num(*s.goal_x_m) << "\n";
  }
  const Scenario defaults;
  const CameraModel& c = s.camera;
  if (s.camera_fps != defaults.camera_fps || c.hfov_deg != defaults.camera.hfov_deg ||
      c.height_m != defaults.camera.height_m || c.tilt_deg != defaults.camera.tilt_deg) {
    o << "\n[camera]\nfps = " << Num(s.camera_fps) << "\nhfov_deg = " << Num(c.hfov_deg)
      << "\nheight_m = " << Num(c.height_m) << "\ntilt_deg = " << Num(c.tilt_deg) << "\n";
  }
  const nav::LaserMount& m = s.lidar_mount;
  if (m.x_m != defaults.lidar_mount.x_m || m.y_m != defaults.lidar_mount.y_m ||
      m.yaw_rad != defaults.lidar_mount.yaw_rad) {
    o << "\n[lidar]\nmount_x_m = " << Num(m.x_m) << "\nmount_y_m = " << Num(m.y_m)
      << "\nmount_yaw_deg = " << Num(nav::RadToDeg(m.yaw_rad)) << "\n";
  }
  if (s.vision_method != defaults.vision_method || s.outdoor) {
    o << "\n[vision]\nmethod = " << Quoted(s.vision_method)
      << "\noutdoor = " << (s.outdoor ? "true" : "false") << "\n";
  }
  if (s.set_speed_mps) o << "\n[control]\nset_speed_mps = " << Num(*s.set_speed_mps) << "\n";
  const OdometryErrors& oe = s.odometry_errors;
  if (s.odometry_origin || oe.any()) {
    o << "\n[odometry]\n";
    if (s.odometry_origin) {
      o << "x_m = " << Num(s.odometry_origin->x_m) << "\ny_m = " << Num(s.odometry_origin->y_m)
        << "\nheading_deg = " << Num(s.odometry_origin->yaw_rad * 180 / std::numbers::pi) << "\n";
    }
    if (oe.any()) {
      o << "scale = " << Num(oe.scale) << "\nturn_scale = " << Num(oe.turn_scale)
        << "\nslip_m = " << Num(oe.slip_m) << "\nturn_slip_deg = " << Num(oe.turn_slip_deg)
        << "\nseed = " << oe.seed << "\n";
    }
  }
  if (s.localization_start) {
    o << "\n[localization]\nstart = " << Quoted(*s.localization_start) << "\n";
    if (!s.places_path.empty()) o << "places = " << Quoted(s.places_path) << "\n";
  }
  return o.str();
}

RobotPose OdometryPose(const Scenario& s, const RobotPose& world) {
  if (!s.odometry_origin) return world;
  const RobotPose& o = *s.odometry_origin;
  const cv::Point2d p = nav::Pose2d{o.x_m, o.y_m, o.yaw_rad}.ToRobot({world.x_m, world.y_m});
  return {p.x, p.y, std::remainder(world.yaw_rad - o.yaw_rad, 2 * std::numbers::pi)};
}

RobotPose WorldPose(const Scenario& s, const RobotPose& odometry) {
  if (!s.odometry_origin) return odometry;
  const RobotPose& o = *s.odometry_origin;
  const cv::Point2d p = nav::Pose2d{o.x_m, o.y_m, o.yaw_rad}.ToWorld({odometry.x_m, odometry.y_m});
  return {p.x, p.y, std::remainder(odometry.yaw_rad + o.yaw_rad, 2 * std::numbers::pi)};
}

ScenarioLoad ParseScenario(const std::string& text, const std::string& source) {
  ScenarioLoad load;
  const std::optional<toml::table> parsed = devices::ParseToml(text, source, load.errors);
  if (!parsed) return load;
  const toml::table& root = *parsed;
  Scenario s;
  auto& errors = load.errors;
  TableReader top(root, "", source, errors);
  top.String("name", s.name, {});
  top.Number("duration_s", s.duration_s, 1, 3600);
  top.Require("name");
  top.Require("duration_s");
  std::vector<std::string> tables = {"world",  "start",   "goal",    "camera",
                                     "lidar",  "vision",  "control", "odometry",
                                     "localization"};

  if (const toml::table* w = SubTable(root, "world", source, errors)) {
    TableReader r(*w, "world", source, errors);
    std::string kind = "corridor";
    r.String("kind", kind, {"corridor", "sidewalk", "map"});
    s.world.kind = kind == "sidewalk" ? WorldKind::kSidewalk
                   : kind == "map"    ? WorldKind::kMap
                                      : WorldKind::kCorridor;
    if (s.world.kind == WorldKind::kMap) {
      s.world.wall_height_m = 2.5;
      r.NonEmptyString("map", s.world.map_file, "an occupancy map's YAML file (ROS map_server)");
      r.Require("map");
    } else {
      r.Number("width_m", s.world.width_m, 0.8, 20);
      r.Number("length_m", s.world.length_m, 3, 2000);
      r.Number("setback_m", s.world.setback_m, 0.5, 50);
    }
    r.Number("wall_height_m", s.world.wall_height_m, 1.8, 10);
    r.Number("lighting", s.world.lighting, 0.05, 2);
    r.Unsigned("texture_seed", s.world.texture_seed);
    r.Bool("laser_sees_user", s.world.laser_sees_user);
    r.RejectUnknown();
    if (s.world.kind == WorldKind::kMap && !s.world.map_file.empty()) {
      namespace fs = std::filesystem;
      fs::path file(s.world.map_file);
      if (file.is_relative()) file = fs::path(source).parent_path() / file;
      s.map_path = file.lexically_normal().string();
      MapLoad m = LoadOccupancyMap(s.map_path);
      for (std::string& e : m.errors) {
        errors.push_back(source + ":" + std::to_string(w->get("map")->source().begin.line) +
                         ": world.map: " + e);
      }
      s.world.map = m.map;
    }
  } else {
    errors.push_back(source + ":1: a scenario needs a [world] table");
  }
  if (const toml::table* t = SubTable(root, "start", source, errors)) {
    TableReader r(*t, "start", source, errors);
    double heading_deg = 0;
    const bool on_map = s.world.kind == WorldKind::kMap;
    r.Number("x_m", s.start.x_m, on_map ? -1e4 : -1, on_map ? 1e4 : 2000);
    r.Number("y_m", s.start.y_m, on_map ? -1e4 : -10, on_map ? 1e4 : 10);
    r.Number("heading_deg", heading_deg, -180, 180);
    s.start.yaw_rad = heading_deg * std::numbers::pi / 180;
    r.RejectUnknown();
  }
  if (const toml::node* n = root.get("obstacles")) {
    const toml::array* arr = n->as_array();
    if (!arr) {
      errors.push_back(source + ":" + std::to_string(n->source().begin.line) +
                       ": 'obstacles' must be an array of tables, [[obstacles]]");
    } else if (arr->size() > kMaxObstacles) {
      // Every scan and frame looks at the obstacles near the robot; past a bound a scenario is
      // a mistake, and would run for minutes without a word (issue 15).
      errors.push_back(source + ":" + std::to_string(n->source().begin.line) +
                       ": 'obstacles' has " + std::to_string(arr->size()) +
                       " entries; allowed: at most " + std::to_string(kMaxObstacles));
    } else {
      for (std::size_t i = 0; i < arr->size(); ++i) {
        const toml::table* t = (*arr)[i].as_table();
        const std::string where = "obstacles[" + std::to_string(i) + "]";
        if (!t) {
          errors.push_back(source + ":" + std::to_string((*arr)[i].source().begin.line) + ": '" +
                           where + "' must be a table");
          continue;
        }
        TableReader r(*t, where, source, errors);
        Obstacle o;
        double shade = o.shade;
        const bool on_map = s.world.kind == WorldKind::kMap;
        r.Number("x_m", o.centre_m.x, on_map ? -1e4 : -10, on_map ? 1e4 : 2000);
        r.Number("y_m", o.centre_m.y, on_map ? -1e4 : -20, on_map ? 1e4 : 20);
        std::optional<double> radius;
        std::optional<cv::Point2d> size;
        r.OptionalNumber("radius_m", radius, 0.02, 5);
        r.Pair("size_m", size, 0.02, 20);
        r.Number("height_m", o.height_m, 0.05, 5);
        r.Number("vx_mps", o.velocity_mps.x, -5, 5);
        r.Number("vy_mps", o.velocity_mps.y, -5, 5);
        r.Number("shade", shade, 0, 255);
        r.Number("walks_after_s", o.walks_after_s, 0, 100000);
        r.Bool("yields", o.yields);
        r.Require("x_m");
        r.Require("y_m");
        r.RejectUnknown();
        if (radius.has_value() == size.has_value()) {
          errors.push_back(
              source + ":" + std::to_string(t->source().begin.line) + ": '" + where +
              "' needs exactly one of radius_m (a cylinder) or size_m = [dx, dy] (a box)");
        }
        if (size) {
          o.shape = Obstacle::Shape::kBox;
          o.size_m = *size;
          if (!t->get("height_m")) o.height_m = 1.0;
        } else if (radius) {
          o.radius_m = *radius;
        }
        o.shade = static_cast<int>(shade);
        s.world.obstacles.push_back(o);
      }
    }
  }
  if (const toml::node* n = root.get("presses")) {
    const toml::array* arr = n->as_array();
    if (!arr) {
      errors.push_back(source + ":" + std::to_string(n->source().begin.line) +
                       ": 'presses' must be an array of tables, [[presses]]");
    } else if (arr->size() > 1000) {
      errors.push_back(source + ":" + std::to_string(n->source().begin.line) +
                       ": 'presses' has more than 1000 entries");
    } else {
      for (std::size_t i = 0; i < arr->size(); ++i) {
        const toml::table* t = (*arr)[i].as_table();
        const std::string where = "presses[" + std::to_string(i) + "]";
        if (!t) {
          errors.push_back(source + ":" + std::to_string((*arr)[i].source().begin.line) + ": '" +
                           where + "' must be a table");
          continue;
        }
        TableReader r(*t, where, source, errors);
        ScriptedPress p;
        r.Number("t_s", p.t_s, 0, 100000);
        std::optional<double> at_x, at_y;
        r.OptionalNumber("at_x_m", at_x, -1e4, 1e4);
        r.OptionalNumber("at_y_m", at_y, -1e4, 1e4);
        r.Number("within_m", p.within_m, 0.1, 20);
        if (at_x.has_value() != at_y.has_value()) {
          errors.push_back(source + ":" + std::to_string(t->source().begin.line) + ": '" + where +
                           "' needs both at_x_m and at_y_m (a place), or neither (t_s: a time)");
        } else if (at_x) {
          p.at_m = cv::Point2d(*at_x, *at_y);
        }
        r.String("button", p.button, {"main", "up", "down", "left", "right", "deadman"});
        r.String("gesture", p.gesture, {});
        if (!p.at_m) r.Require("t_s");
        r.RejectUnknown();
        const std::string& g = p.gesture;
        const bool counted = (g.rfind("click", 0) == 0 || g.rfind("hold", 0) == 0) &&
                             g.size() == (g[0] == 'c' ? 6u : 5u) && g.back() >= '1' &&
                             g.back() <= '9';
        if (g != "press" && g != "release" && !counted) {
          errors.push_back(source + ":" + std::to_string(t->source().begin.line) + ": '" + where +
                           ".gesture' is \"" + g +
                           "\"; allowed: \"press\", \"release\", \"clickN\" or \"holdN\" (N 1 to "
                           "9)");
        }
        if (!p.at_m && !s.presses.empty() && !s.presses.back().at_m &&
            p.t_s < s.presses.back().t_s) {
          errors.push_back(source + ":" + std::to_string(t->source().begin.line) + ": '" + where +
                           ".t_s' comes before the press above it; list presses in time order");
        }
        s.presses.push_back(p);
      }
    }
  }
  if (const toml::table* t = SubTable(root, "goal", source, errors)) {
    TableReader r(*t, "goal", source, errors);
    if (s.world.kind == WorldKind::kMap && t->get("place")) {
      std::string place;
      r.String("place", place, {});
      if (place.empty()) r.Error("place", "is empty: name a place of the places file");
      s.goal_place = place;
    } else if (s.world.kind == WorldKind::kMap) {
      cv::Point2d g;
      r.Number("x_m", g.x, -1e4, 1e4);
      r.Number("y_m", g.y, -1e4, 1e4);
      r.Number("radius_m", s.goal_radius_m, 0.1, 10);
      r.Require("x_m");
      r.Require("y_m");
      s.goal_xy_m = g;
    } else {
      r.OptionalNumber("x_m", s.goal_x_m, 0, 2000);
    }
    r.RejectUnknown();
  }
  if (const toml::table* t = SubTable(root, "camera", source, errors)) {
    TableReader r(*t, "camera", source, errors);
    r.Number("fps", s.camera_fps, 1, 60);
    r.Number("hfov_deg", s.camera.hfov_deg, nav::kCameraHfovRangeDeg.min,
             nav::kCameraHfovRangeDeg.max);
    r.Number("height_m", s.camera.height_m, 0.2, 2.5);
    r.Number("tilt_deg", s.camera.tilt_deg, -30, 30);
    r.RejectUnknown();
  }
  if (const toml::table* t = SubTable(root, "lidar", source, errors)) {
    TableReader r(*t, "lidar", source, errors);
    double yaw_deg = nav::RadToDeg(s.lidar_mount.yaw_rad);
    r.Number("mount_x_m", s.lidar_mount.x_m, -1, 1);
    r.Number("mount_y_m", s.lidar_mount.y_m, -1, 1);
    r.Number("mount_yaw_deg", yaw_deg, -180, 180);
    s.lidar_mount.yaw_rad = nav::DegToRad(yaw_deg);
    r.RejectUnknown();
  }
  if (const toml::table* t = SubTable(root, "vision", source, errors)) {
    TableReader r(*t, "vision", source, errors);
    r.String("method", s.vision_method, {"robust", "paper"});
    r.Bool("outdoor", s.outdoor);
    r.RejectUnknown();
  }
  if (const toml::table* t = SubTable(root, "control", source, errors)) {
    TableReader r(*t, "control", source, errors);
    r.OptionalNumber("set_speed_mps", s.set_speed_mps, 0.05, 0.5);
    r.RejectUnknown();
  }
  if (const toml::table* t = SubTable(root, "odometry", source, errors)) {
    TableReader r(*t, "odometry", source, errors);
    RobotPose o;
    double heading_deg = 0;
    r.Number("x_m", o.x_m, -1e5, 1e5);
    r.Number("y_m", o.y_m, -1e5, 1e5);
    r.Number("heading_deg", heading_deg, -180, 180);
    o.yaw_rad = heading_deg * std::numbers::pi / 180;
    OdometryErrors& e = s.odometry_errors;
    r.Number("scale", e.scale, 0.9, 1.1);
    r.Number("turn_scale", e.turn_scale, 0.9, 1.1);
    r.Number("slip_m", e.slip_m, 0, 0.2);
    r.Number("turn_slip_deg", e.turn_slip_deg, 0, 10);
    r.Unsigned("seed", e.seed);
    r.RejectUnknown();
    if (t->get("x_m") || t->get("y_m") || t->get("heading_deg")) s.odometry_origin = o;
  }
  if (const toml::table* t = SubTable(root, "localization", source, errors)) {
    TableReader r(*t, "localization", source, errors);
    std::string start = "known";
    r.String("start", start, {});
    std::string places;
    r.String("places", places, {});
    r.RejectUnknown();
    if (s.world.kind != WorldKind::kMap) {
      r.Error("start", "is for a floor plan: [world] kind = \"map\"");
    } else if (start != "known" && start != "unknown" &&
               !(start.rfind("place:", 0) == 0 && start.size() > 6)) {
      r.Error("start", "is \"" + start + "\"; allowed: \"known\", \"unknown\" or \"place:NAME\"");
    } else if (start.rfind("place:", 0) == 0 && places.empty()) {
      r.Error("start", "names a place: 'places' must name the places file");
    }
    s.localization_start = start;
    if (!places.empty()) {
      namespace fs = std::filesystem;
      fs::path file(places);
      if (file.is_relative()) file = fs::path(source).parent_path() / file;
      s.places_path = file.lexically_normal().string();
    }
  }
  // Unknown top-level keys.
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (key == "name" || key == "duration_s" || key == "obstacles" || key == "presses" ||
        std::find(tables.begin(), tables.end(), key) != tables.end()) {
      continue;
    }
    errors.push_back(source + ":" + std::to_string(v.source().begin.line) + ": '" + key +
                     "' is not a known key; known: name, duration_s, world, start, obstacles, "
                     "presses, goal, camera, lidar, vision, control, odometry");
  }
  if (s.goal_x_m && *s.goal_x_m > s.world.length_m) {
    errors.push_back(source + ": 'goal.x_m' lies beyond the world's length_m");
  }
  if (s.goal_place && s.places_path.empty()) {
    errors.push_back(source + ": '[goal]' place needs the places file: [localization] places");
  }
  if (s.world.kind == WorldKind::kMap) {
    if (s.world.map) {
      // The robot's disc (0.17 m) must stand on open floor; the goal must be on the floor.
      if (s.world.WallClearance({s.start.x_m, s.start.y_m}, 0.17) < 0) {
        errors.push_back(source + ": '[start]' x_m, y_m puts the robot into a wall of the map");
      }
      if (s.goal_xy_m && s.world.map->SolidAt(*s.goal_xy_m)) {
        errors.push_back(source + ": '[goal]' x_m, y_m lies in a wall of the map");
      }
    }
  } else if (std::abs(s.start.y_m) >= s.world.SideWallY() - 0.17) {
    errors.push_back(source + ": 'start.y_m' puts the robot into a wall");
  }
  if (!errors.empty()) return load;
  s.world.Build();
  load.scenario = s;
  return load;
}

ScenarioLoad LoadScenario(const std::string& path) {
  std::string why;
  const auto text = ReadSmallFile(path, kMaxScenarioBytes, "scenario file", &why);
  if (!text) {
    ScenarioLoad load;
    load.errors.push_back(why);
    return load;
  }
  return ParseScenario(*text, path);
}

}  // namespace idog::devices::sim
