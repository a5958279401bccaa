// The caregiver's config: one TOML file read into one options tree and validated before anything
// starts (DESIGN.md). Every key has a default, so a file need only hold what it changes; every
// error names the key, its line and column, and what is allowed; unknown keys are errors; all
// errors are listed. `idog config check FILE` runs only this.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "accessibility/speech_synth.hpp"
#include "app/paths.hpp"
#include "nav_core/common/geometry.hpp"
#include "nav_core/guide/guide_controller.hpp"
#include "nav_core/laser/laser_scan.hpp"
#include "nav_core/vision/vanishing_point_options.hpp"

namespace idog::app {

struct CameraConfig {
  std::string source = "sim";  // "sim", /dev/videoN, a video file or an image pattern.
  int width = 640;
  int height = 480;
  double fps = 15;
  // Calibration (`idog calibrate` measures it): the lens's horizontal field of view, through
  // which the vanishing point's place across the picture is the corridor's direction.
  double hfov_deg = 60;
};

struct LidarConfig {
  std::string port = "sim";  // "sim" or a serial device path.
  unsigned baud = 115200;
  // The spatial filter over neighbouring beams (paper 3.3): "median", "average" or "none".
  std::string filter = "median";
  int filter_window = 3;  // Beams, odd.
  // Calibration: where the laser sits on the robot, from the middle of the wheels (x forward,
  // y left, metres) and how it is turned (+ = to the left). `idog calibrate` measures the turn.
  double mount_x_m = 0.10;
  double mount_y_m = 0.0;
  double mount_yaw_deg = 0.0;
  nav::LaserMount Mount() const { return {mount_x_m, mount_y_m, nav::DegToRad(mount_yaw_deg)}; }
};

struct RobotConfig {
  std::string port = "sim";
  std::string model = "create";
  double max_speed_mps = 0.5;
  bool full_mode = false;
  // The OI mode the base guardian leaves the base in when iDog ends abnormally: "passive"
  // (motors released, it can be pushed) or "safe" (ready for the next start).
  std::string stop_mode = "passive";
  // A real base with simulated sensors is refused (it would be steered by a world that is not
  // there) unless each simulated one is named here on purpose: "camera", "lidar". A bench
  // test with the wheels off the floor; `idog run` says so aloud at start.
  std::vector<std::string> simulated_on_purpose;
  // Calibration of the Create's odometry: its distances times odometry_scale (worn or other
  // tyres), its angles as for a wheel base of wheel_base_m (the Create counts 0.258 m).
  double odometry_scale = 1.0;
  double wheel_base_m = 0.258;
};

struct HandleConfig {
  std::string device = "keyboard";  // "none", "keyboard" or an input device path.
  // The handle's device for iDog alone (EVIOCGRAB): no other program gets its presses.
  bool grab = true;
  bool deadman = false;
  std::map<std::string, std::string> keys;      // Button name -> key name, e.g. main = "KEY_ENTER".
  std::map<std::string, std::string> gestures;  // "main.press" -> "stop".
};

struct AudioConfig {
  std::string sink = "default";                      // "default", an ALSA device, or "wav:PATH".
  // Used when `sink` cannot open; "" = silence. By default a WAV in iDog's state folder.
  std::string fallback = "wav:" + (StateDir() / "idog-speech.wav").string();
  // The language spoken (app/language.hpp): its catalogue, and espeak-ng's voice of that name
  // unless `voice` is given.
  std::string language = "en";
  access::VoiceOptions voice;
  std::string messages;  // A caregiver's own wording over the language's; "" = none.
  std::string earcons = (DataDir() / "sounds").string();
  // A real robot whose sound output (`sink`) will not open: "refuse" to start (its user could
  // not hear what it does, nor why it stops), or "guide" without speech (the handle's
  // vibrations only). A WAV fallback is a record, not something the user hears. The
  // simulated robot always goes on.
  std::string without_sound = "refuse";
};

struct SafetyConfig {
  double camera_stale_s = 0.5;
  double lidar_stale_s = 0.3;
  double base_watchdog_s = 0.3;  // The robot module stops the base without drive commands.
  double base_stale_s = 0.5;     // The controller stops when the base's reports stop.
  double handle_stale_s = 1.0;   // ... and when the handle module goes silent.
};

struct GuideConfig {
  bool autostart = false;
};

// The building (issue 45): its floor plan, on which iDog knows where it is, and its named
// places. Without a floor plan iDog guides along corridors and the user chooses the turns.
struct MapConfig {
  std::string file;    // A ROS map_server YAML file (its image beside it); "" = none.
  std::string places;  // The named places (app/places.hpp); "" = none.
  // Where iDog starts: "unknown" (it finds itself on the whole plan as it goes), "pose" (at
  // start_x_m, start_y_m facing start_heading_deg, on the plan's frame) or "place:NAME".
  std::string start = "unknown";
  double start_x_m = 0, start_y_m = 0, start_heading_deg = 0;
};

struct SimConfig {
  std::string scenario = (DataDir() / "config/scenarios/straight_offset.toml").string();
};

// The LCM bus for `idog daemon` (modules in separate processes, maybe on separate machines).
struct LcmConfig {
  // LCM's URL: multicast group, port and TTL (0 = this host only; 1 = the local network).
  std::string url = "udpm://239.255.76.67:7667?ttl=0";
  std::string key_file;    // The shared HMAC key, readable only by the service user.
  double max_age_s = 0.5;  // Older messages are dropped.
};

// The live view (app/view): a local web page for the caregiver and the engineer.
struct ViewConfig {
  std::string listen;      // "ADDRESS:PORT" ("127.0.0.1:8080"; port 0 = any free one); "" = off.
  std::string token_file;  // Start, pause, speed and tuning need this token; "" = only Stop.
  // Names the page may be asked for under, beyond the loopback names and (listening on 0.0.0.0
  // or ::) the machine's own hostname and addresses: "idog.local", a DNS name of the robot.
  std::vector<std::string> hosts;
  int max_viewers = 8;
  double frames_per_s = 4;  // Camera pictures a second, only while someone watches them.
  // The address and port of `listen` (app/view/view_protocol.hpp's ParseListen); false when it
  // is not "ADDRESS:PORT".
  bool Parse(std::string& host, int& port) const;
};

// Sessions kept for later analysis (app/bus/recorder.hpp): each `idog run` records into a new
// folder under `dir` named by its date and time (`idog run --record DIR` does the same under
// DIR), never over another; the oldest sessions there are removed first to keep at most `keep`
// of them and `max_mb` megabytes in all (a session that alone outgrows it stops recording).
// The camera's frames are most of it: about 1.7 GB an hour.
struct RecordConfig {
  std::string dir;  // "" = no recording unless --record names a folder.
  double max_mb = 2000;
  int keep = 20;
};

struct Config {
  CameraConfig camera;
  LidarConfig lidar;
  RobotConfig robot;
  HandleConfig handle;
  AudioConfig audio;
  nav::VpOptions vision = nav::VpOptions::Default();
  nav::ControlOptions control;
  SafetyConfig safety;
  GuideConfig guide;
  MapConfig map;
  SimConfig sim;
  LcmConfig lcm;
  ViewConfig view;
  RecordConfig record;
};

struct ConfigLoad {
  std::optional<Config> config;
  std::vector<std::string> errors;  // "FILE:LINE:COLUMN: 'table.key' ...", all of them.
  // What is not wrong but a caregiver should know (a language file's sentences left out,
  // which will be said in English).
  std::vector<std::string> notes;
};

// A relative path the file writes (a file it reads, a WAV it writes) is from the file's own
// folder; one it leaves out is the default above (the shipped data, iDog's state folder).
ConfigLoad LoadConfig(const std::string& path);
// The same from text; relative paths from `folder` when it is given, else as written.
ConfigLoad ParseConfig(const std::string& toml_text, const std::string& source,
                       const std::filesystem::path& folder = {});

}  // namespace idog::app
