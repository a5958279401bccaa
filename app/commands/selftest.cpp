#include "app/commands/selftest.hpp"

#include <utility>  // Before Asio under C++20 with Boost 1.74.

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <ostream>

#include <boost/asio.hpp>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "accessibility/device_voice.hpp"
#include "accessibility/messages.hpp"
#include "accessibility/speech_worker.hpp"
#include "app/bus/journal.hpp"
#include "app/commands/sim_runner.hpp"
#include "app/config.hpp"
#include "app/lcm/auth.hpp"
#include "app/modules/handle_module.hpp"
#include "app/modules/module.hpp"
#include "app/view/view_server.hpp"
#include "devices/audio/audio_sink.hpp"
#include "devices/camera/camera_source.hpp"
#include "devices/common/serial.hpp"
#include "devices/create/create_driver.hpp"
#include "devices/handle/handle_device.hpp"
#include "devices/hokuyo/urg_driver.hpp"
#include "devices/sim/scenario.hpp"
#include "devices/sim/sim_camera.hpp"
#include "devices/sim/sim_lidar.hpp"
#include "devices/sim/synthetic_corridor.hpp"
#include "nav_core/vision/vanishing_point.hpp"

namespace idog::app {
namespace {

namespace asio = boost::asio;
using namespace std::chrono_literals;

struct Check {
  std::string name;
  bool passed = false;
  std::string detail;
  double ms = 0;
};

Check Timed(const std::string& name, const std::function<bool(std::string&)>& f) {
  Check c;
  c.name = name;
  const auto t0 = std::chrono::steady_clock::now();
  c.passed = f(c.detail);
  // The drivers' own words are for a program that goes on trying; a check tries once.
  if (const auto again = c.detail.find("; trying again in "); again != std::string::npos)
    c.detail.erase(again);
  c.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

std::string Fmt(const char* f, double a, double b = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

bool CameraCheck(const Config& c, const std::optional<devices::sim::Scenario>& sc,
                 const std::string& scenario_error, std::string& d) {
  if (c.camera.source == "sim") {
    if (!sc) return d = scenario_error, false;
    devices::sim::SimCamera cam(sc->camera);
    const cv::Mat f = cam.Render(sc->world, sc->start, 0, 0);
    if (devices::camera::IsBlack(f)) return d = "the simulated frame is black", false;
    d = "simulated camera, " + std::to_string(f.cols) + "x" + std::to_string(f.rows);
    return true;
  }
  devices::camera::CameraSource cam(devices::camera::ConfiguredCamera(
      c.camera.source, c.camera.width, c.camera.height, c.camera.fps));
  if (const Status s = cam.Open(); !s.ok()) return d = s.message(), false;
  const auto t0 = std::chrono::steady_clock::now();
  int frames = 0, black = 0;
  while (frames < 15 && std::chrono::steady_clock::now() - t0 < 3s) {
    const auto r = cam.Read();
    if (!r.frame) return d = r.error, false;
    ++frames;
    black += devices::camera::IsBlack(r.frame->image);
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double fps = frames / std::max(secs, 1e-3);
  d = Fmt("%.1f frames a second (configured %.0f)", fps, c.camera.fps) + ", " +
      std::to_string(cam.size().width) + "x" + std::to_string(cam.size().height) + ", " +
      cam.backend();
  if (black == frames) return d += "; every frame is black: is the lens covered?", false;
  // A file plays as fast as it is read; a device must keep up with its rate.
  return cam.kind() != devices::camera::SourceKind::kDevice || fps >= 0.8 * c.camera.fps;
}

bool LidarCheck(const Config& c, const std::optional<devices::sim::Scenario>& sc,
                const std::string& scenario_error, std::string& d) {
  if (c.lidar.port == "sim") {
    // The scenario may be unreadable: report it, never read through an empty optional.
    if (!sc) return d = scenario_error, false;
    devices::sim::SimLidar l({});
    const auto s = l.Scan(sc->world, sc->start, 0);
    int valid = 0;
    for (int i = 0; i < static_cast<int>(s.ranges_mm.size()); ++i) valid += s.Valid(i);
    d = "simulated URG-04LX, " + std::to_string(valid) + " of 682 beams return";
    return valid > 0;
  }
  asio::io_context io;
  int scans = 0, valid = 0;
  std::string identity, last_event;
  devices::hokuyo::UrgOptions o;
  o.port = c.lidar.port;
  o.baud = c.lidar.baud;
  std::chrono::steady_clock::time_point first;
  devices::hokuyo::UrgDriver drv(
      io.get_executor(), o,
      [&](const nav::LaserScan& s) {
        if (scans++ == 0) first = std::chrono::steady_clock::now();
        valid = 0;
        for (int i = 0; i < static_cast<int>(s.ranges_mm.size()); ++i) valid += s.Valid(i);
      },
      [&](const devices::hokuyo::UrgDriver::Event& e) {
        if (e.kind == devices::hokuyo::UrgDriver::EventKind::kStreaming) identity = e.message;
        last_event = e.message;
      });
  drv.Start();
  io.run_for(2500ms);
  const double secs =
      scans > 1 ? std::chrono::duration<double>(std::chrono::steady_clock::now() - first).count()
                : 0;
  drv.Stop();
  if (identity.empty())
    return d = last_event.empty() ? "no answer from " + c.lidar.port : last_event, false;
  const double hz = secs > 0 ? (scans - 1) / secs : 0;
  d = identity + Fmt("; %.1f scans a second, %.0f valid ranges", hz, valid);
  return hz >= 8.0 && valid > 0;
}

bool BaseCheck(const Config& c, std::string& d) {
  if (c.robot.port == "sim") return d = "simulated iRobot Create", true;
  asio::io_context io;
  std::string last;
  devices::create::CreateOptions o;
  o.port = c.robot.port;
  devices::create::CreateDriver drv(
      io.get_executor(), o, nullptr,
      [&](const devices::create::CreateDriver::Event& e) { last = e.message; });
  drv.Start();
  const auto until = std::chrono::steady_clock::now() + 2s;
  while (!drv.ready() && std::chrono::steady_clock::now() < until) io.run_for(50ms);
  io.run_for(100ms);
  const bool ok = drv.ready();
  const auto pct = drv.state().BatteryPercent();
  d = ok ? std::string("OI mode ") + devices::create::ToString(drv.state().oi_mode) + ", battery " +
               (pct ? std::to_string(*pct) + " %" : std::string("unknown")) +
               Fmt(", %.2f V", drv.state().voltage_mv / 1000.0)
         : (last.empty() ? "no answer from " + c.robot.port : last);
  drv.Stop();
  return ok;
}

bool HandleCheck(const Config& c, std::string& d) {
  if (c.handle.device == "none") return d = "no handle configured", true;
  if (c.handle.device == "keyboard")
    return d = "keyboard fallback (for developers at a terminal)", true;
  asio::io_context io;
  std::string msg;
  bool connected = false;
  devices::handle::HandleOptions o;
  o.device = c.handle.device;
  o.keys = ConfiguredButtons(c.handle).codes();
  o.grab = false;  // A look, not a taking: the running program's grab is its own.
  devices::handle::HandleDevice h(
      io.get_executor(), o, nullptr, [&](const devices::handle::HandleDevice::Event& e) {
        msg = e.message;
        connected = e.kind == devices::handle::HandleDevice::EventKind::kConnected;
      });
  h.Start();
  io.run_for(100ms);
  h.Stop();
  d = msg.empty() ? "no answer from " + c.handle.device : msg;
  return connected;
}

bool VisionCheck(const Config& c, std::string& d) {
  idog::devices::sim::SyntheticCorridorOptions o;
  o.vp = {352.0, 228.0};
  o.clutter_lines = 6;
  o.seed = 7;
  nav::VanishingPointEstimator est(c.vision);
  const nav::VpReport r = est.Estimate(idog::devices::sim::DrawSyntheticCorridor(o));
  if (!r.found) return d = "no vanishing point in the reference image: " + r.reason, false;
  const double err = std::hypot(r.vp_least_squares->x - o.vp.x, r.vp_least_squares->y - o.vp.y);
  d = Fmt("reference corridor: vanishing point %.1f px from where it is", err);
  return err < 5.0;
}

// The LCM bus of `idog daemon`, when a key is configured: the key is private and well formed,
// and the bus opens.
bool LcmCheck(const Config& c, std::string& d) {
  std::string e;
  if (!lcmbus::LoadKey(c.lcm.key_file, &e)) return d = e, false;
  lcm::LCM bus(c.lcm.url);
  if (!bus.good()) return d = "LCM cannot open " + c.lcm.url, false;
  d = "key " + c.lcm.key_file + " is private, " + c.lcm.url + " opens";
  return true;
}

bool LoopCheck(const Config& c, std::string& d) {
  auto load = devices::sim::LoadScenario(c.sim.scenario);
  if (!load.scenario) return d = load.errors.empty() ? "no scenario" : load.errors[0], false;
  load.scenario->duration_s = 15;
  // The closed loop through the modules in virtual time, with this config's settings; it
  // starts by itself here, whatever the config says, as nobody presses the button.
  Config sim = c;
  sim.guide.autostart = true;
  const SimResult r = RunScenario(*load.scenario, sim);
  d = Fmt("15 s simulated: %.1f m driven, collisions ", r.distance_m) +
      std::to_string(r.collisions) +
      (r.time_to_parallel_s ? Fmt(", parallel after %.1f s", *r.time_to_parallel_s)
                            : ", never parallel");
  return r.collisions == 0 && r.time_to_parallel_s.has_value() && r.distance_m > 1.0;
}

// What a check is called aloud ("" = not said: the config, which was valid to get this far).
std::string Spoken(const std::string& check, const access::MessageCatalogue& m) {
  using access::Device;
  if (check == "camera") return access::DeviceWords(Device::kCamera, m);
  if (check == "lidar") return access::DeviceWords(Device::kLaser, m);
  if (check == "base") return access::DeviceWords(Device::kBase, m);
  if (check == "handle") return access::DeviceWords(Device::kHandle, m);
  if (check == "audio") return m.Text(access::MessageId::kCheckSound);
  if (check == "vision") return m.Text(access::MessageId::kCheckVision);
  if (check == "closed loop") return m.Text(access::MessageId::kCheckGuide);
  if (check == "view") return m.Text(access::MessageId::kCheckView);
  if (check == "lcm") return m.Text(access::MessageId::kCheckLink);
  return "";
}

access::Announcement SpokenSummary(const std::vector<Check>& checks,
                                   const access::MessageCatalogue& m) {
  std::string down, up;
  for (const Check& k : checks) {
    const std::string name = Spoken(k.name, m);
    if (name.empty()) continue;
    const bool device = k.name == "camera" || k.name == "lidar" || k.name == "base" ||
                        k.name == "handle";
    std::string& to = k.passed ? up : down;
    to += (to.empty() ? "" : " ") +
          (k.passed ? m.Format(access::MessageId::kDeviceWorks, {{"device", name}})
           : device ? m.Format(access::MessageId::kDeviceNotAnswering, {{"device", name}})
                    : m.Format(access::MessageId::kDeviceNotWorking, {{"device", name}}));
  }
  const bool passed = down.empty();
  const std::string detail = down + (down.empty() || up.empty() ? "" : " ") + up;
  return {m.Format(passed ? access::MessageId::kSelftestPassed : access::MessageId::kSelftestFailed,
                   {{"detail", detail}}),
          access::Priority::kNormal, "summary", "", {}};
}

}  // namespace

namespace {

// GET `path` from the live view at host:port; the response's body, or nothing (no answer, not
// 200, over 1 MB) within `wait`.
std::optional<std::string> ViewGet(const std::string& host, int port, const std::string& path,
                                   std::chrono::milliseconds wait) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(host, ec);
  if (ec) return std::nullopt;
  const auto to = address.is_unspecified() ? asio::ip::make_address("127.0.0.1") : address;
  asio::io_context io;
  asio::ip::tcp::socket socket(io);
  const std::string request = "GET " + path + " HTTP/1.1\r\nHost: " +
                              (to.is_v6() ? "[" + to.to_string() + "]" : to.to_string()) + ":" +
                              std::to_string(port) + "\r\nConnection: close\r\n\r\n";
  std::string response;
  std::array<char, 4096> chunk{};
  bool ended = false;
  std::function<void(const boost::system::error_code&, std::size_t)> on_read =
      [&](const boost::system::error_code& e, std::size_t n) {
        response.append(chunk.data(), n);
        if (e || response.size() > (1u << 20)) {
          ended = !e || e == asio::error::eof;
          return;
        }
        socket.async_read_some(asio::buffer(chunk), on_read);
      };
  socket.async_connect({to, static_cast<unsigned short>(port)},
                       [&](const boost::system::error_code& e) {
                         if (e) return;
                         asio::async_write(socket, asio::buffer(request),
                                           [&](const boost::system::error_code& w, std::size_t) {
                                             if (!w)
                                               socket.async_read_some(asio::buffer(chunk), on_read);
                                           });
                       });
  io.run_for(wait);
  const auto body = response.find("\r\n\r\n");
  if (!ended || response.rfind("HTTP/1.1 200", 0) != 0 || body == std::string::npos) {
    return std::nullopt;
  }
  return response.substr(body + 4);
}

// Who runs this robot already, when an iDog holds the config's real base or laser ("idog (pid
// 1234)"); "" when none does.
std::string RunningIdog(const Config& c) {
  for (const std::string& port : {c.robot.port, c.lidar.port}) {
    if (port == "sim") continue;
    const std::string who = devices::SerialPortHolder(port);
    if (who.rfind("idog ", 0) == 0) return who;
  }
  return "";
}

// The running iDog's own view of its devices, asked over its live view (/state.json), for a
// self-test started beside it: opening the devices would be refused (each is held by one
// program) and must not disturb the guiding.
void AskTheRunningIdog(const Config& c, const std::string& who, std::vector<Check>& checks) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto done = [&](Check k) {
    k.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    checks.push_back(std::move(k));
  };
  std::string host;
  int port = 0;
  if (c.view.listen.empty() || !c.view.Parse(host, port)) {
    return done({"running", false,
                 who + " is guiding with these devices, and its live view is off ([view] listen), "
                       "so there is nothing to ask it: use the handle's check (up held 3 s), or "
                       "stop it and run the self-test again",
                 0});
  }
  const auto body = ViewGet(host, port, "/state.json", 2s);
  nlohmann::json state;
  if (body) state = nlohmann::json::parse(*body, nullptr, false);
  if (!body || !state.is_object()) {
    return done({"running", false,
                 who + " is guiding with these devices and does not answer at http://" +
                     c.view.listen + "/state.json",
                 0});
  }
  const std::string guide = state.value("state", std::string("unknown"));
  const std::string reason = state.value("reason", std::string());
  done({"running", guide != "fault",
        who + " has these devices; asked at http://" + c.view.listen + "/state.json: " + guide +
            (reason.empty() ? "" : " (" + reason + ")"),
        0});
  const auto stream = [&](const char* name) -> nlohmann::json {
    if (state.contains("streams") && state["streams"].is_array()) {
      for (const auto& s : state["streams"]) {
        if (s.is_object() && s.value("name", std::string()) == name) return s;
      }
    }
    return nlohmann::json::object();
  };
  const auto heard = [&](const char* check, const char* name, const std::string& what) {
    const nlohmann::json s = stream(name);
    const bool fresh =
        s.is_object() && s.contains("stale") && s["stale"].is_boolean() && !s["stale"].get<bool>();
    std::string d;
    if (fresh) {
      d = "the running iDog hears " + what;
    } else if (s.contains("age_s") && s["age_s"].is_number()) {
      d = "the running iDog has heard nothing from " + what + " for " +
          Fmt("%.1f s", s["age_s"].get<double>());
    } else {
      d = "the running iDog has never heard from " + what;
    }
    done({check, fresh, d, 0});
  };
  heard("camera", "camera", "the camera (through the corridor finder)");
  heard("lidar", "laser", "the laser scanner");
  heard("base", "base", "the robot base");
  if (c.handle.device != "none" && c.handle.device != "keyboard") {
    const bool connected = state.contains("handle") && state["handle"].is_object() &&
                           state["handle"].value("connected", false);
    done(
        {"handle", connected,
         connected ? "the running iDog has the handle" : "the running iDog has no handle connected",
         0});
  }
}

}  // namespace

// The live view, when one is configured: it can listen where the config says, serves its page
// to a request made here, and its token file (if any) is private and well formed.
bool SelftestView(const Config& c, std::string& d) {
  namespace asio = boost::asio;
  std::string host;
  int port = 0;
  if (!c.view.Parse(host, port)) return d = "[view] listen is not ADDRESS:PORT", false;
  std::string token_note = "Stop only: no token file";
  std::error_code ec;
  if (!c.view.token_file.empty() && !std::filesystem::exists(c.view.token_file, ec)) {
    // As the run does: the page works, with Stop only, until the token is made.
    token_note = "Stop only: the token file " + c.view.token_file +
                 " is not there (make it with `idog keygen " + c.view.token_file + "`)";
  } else if (!c.view.token_file.empty()) {
    std::string e;
    if (!lcmbus::LoadKey(c.view.token_file, &e)) return d = e, false;
    token_note = "token " + c.view.token_file + " is private";
  }
  asio::io_context io;
  view::ServerOptions o;
  o.address = host;
  o.port = static_cast<unsigned short>(port);
  view::ViewServer server(io, o, [] { return 0.0; });
  if (const Status s = server.Start(); !s.ok()) {
    d = s.message();
    if (d.find("in use") != std::string::npos) d += " (is idog already running?)";
    return false;
  }
  boost::system::error_code ignored;
  const auto target = asio::ip::make_address(host, ignored);
  const auto to = target.is_unspecified() ? asio::ip::make_address("127.0.0.1") : target;
  const std::string authority = (to.is_v6() ? "[" + to.to_string() + "]" : to.to_string()) + ":" +
                                std::to_string(server.port());
  asio::ip::tcp::socket socket(io);
  const std::string request =
      "GET / HTTP/1.1\r\nHost: " + authority + "\r\nConnection: close\r\n\r\n";
  std::string response;
  std::array<char, 4096> chunk{};
  std::function<void(const boost::system::error_code&, std::size_t)> on_read =
      [&](const boost::system::error_code& e, std::size_t n) {
        response.append(chunk.data(), n);
        if (!e && response.size() < 1 << 20) socket.async_read_some(asio::buffer(chunk), on_read);
      };
  socket.async_connect({to, server.port()}, [&](const boost::system::error_code& e) {
    if (e) return;
    asio::async_write(socket, asio::buffer(request),
                      [&](const boost::system::error_code& w, std::size_t) {
                        if (!w) socket.async_read_some(asio::buffer(chunk), on_read);
                      });
  });
  io.run_for(std::chrono::seconds(3));
  server.Stop();
  if (response.rfind("HTTP/1.1 200", 0) != 0 ||
      response.find("<title>iDog live view</title>") == std::string::npos) {
    return d = "the page at http://" + authority + "/ did not come back", false;
  }
  d = "serves its page on " + c.view.listen + "; " + token_note;
  return true;
}

// The checks of the config's own devices, opened here, and the summary said through its sound.
static void DeviceChecks(const Config& c, const access::MessageCatalogue& messages, bool daemon,
                         std::vector<Check>& checks, std::string& said) {
  std::optional<devices::sim::Scenario> sc;
  std::string scenario_error;
  if (c.camera.source == "sim" || c.lidar.port == "sim") {
    auto scenario = devices::sim::LoadScenario(c.sim.scenario);
    sc = std::move(scenario.scenario);
    if (!sc) {
      scenario_error = "the simulated world's scenario cannot be used: " +
                       (scenario.errors.empty() ? c.sim.scenario : scenario.errors[0]);
    }
  }
  checks.push_back(
      Timed("camera", [&](std::string& d) { return CameraCheck(c, sc, scenario_error, d); }));
  checks.push_back(
      Timed("lidar", [&](std::string& d) { return LidarCheck(c, sc, scenario_error, d); }));
  checks.push_back(Timed("base", [&](std::string& d) { return BaseCheck(c, d); }));
  checks.push_back(Timed("handle", [&](std::string& d) { return HandleCheck(c, d); }));
  std::unique_ptr<access::SpeechWorker> speech;
  access::EarconBank earcons;
  earcons.Load(c.audio.earcons);
  checks.push_back(Timed("audio", [&](std::string& d) {
    speech = std::make_unique<access::SpeechWorker>(devices::audio::MakeSink(c.audio.sink),
                                                    c.audio.voice, &earcons);
    const Status s = speech->Start();
    if (!s.ok()) {
      d = s.message();
      speech.reset();
      return false;
    }
    speech->Say({messages.Text(access::MessageId::kSelftestIntro),
                 access::Priority::kNormal,
                 "selftest",
                 "button",
                 {}});
    speech->Flush();
    d = "speaks through " + c.audio.sink;
    return speech->stats().spoken == 1 && speech->stats().device_errors == 0;
  }));
  checks.push_back(Timed("vision", [&](std::string& d) { return VisionCheck(c, d); }));
  // The guide in the simulator with this config's settings: for a simulated robot, and for a
  // real one where the simulator's scenario is at hand (a robot without it needs no world).
  std::error_code ec;
  if (sc || scenario_error.size() || std::filesystem::exists(c.sim.scenario, ec))
    checks.push_back(Timed("closed loop", [&](std::string& d) { return LoopCheck(c, d); }));
  if (daemon) checks.push_back(Timed("lcm", [&](std::string& d) { return LcmCheck(c, d); }));
  if (!c.view.listen.empty())
    checks.push_back(Timed("view", [&](std::string& d) { return SelftestView(c, d); }));
  // Speak the summary (where audio works), in plain words: the devices that do not work
  // first, then those that do; the checks without a device by what they are.
  const access::Announcement summary = SpokenSummary(checks, messages);
  said = summary.text;
  if (speech) {
    speech->Say(summary);
    speech->Flush();
    speech->Stop();
  } else {
    said.clear();  // No sound: nothing was said.
  }
}

int RunSelftest(const std::string& config_path, bool json, std::ostream& out, std::ostream& err,
                bool daemon) {
  std::vector<Check> checks;
  std::string said;  // The summary spoken, when there was sound to speak it.
  const ConfigLoad load = LoadConfig(config_path);
  checks.push_back({"config", load.config.has_value(),
                    load.config ? config_path + " is valid"
                    : load.errors.size() == 1
                        ? "an error: " + load.errors[0]
                        : std::to_string(load.errors.size()) + " errors, the first: " + load.errors[0],
                    0});
  if (!load.config) {
    err << Priority(LogLevel::kError) << "idog selftest: the config " << config_path
        << " has errors:\n";
    for (const auto& e : load.errors) err << "  " << e << "\n";
  } else {
    const Config& c = *load.config;
    const access::MessageCatalogue messages = Catalogue(c);
    if (const std::string who = RunningIdog(c); !who.empty()) {
      AskTheRunningIdog(c, who, checks);
    } else {
      DeviceChecks(c, messages, daemon, checks, said);
    }
  }
  bool all = true;
  for (const auto& k : checks) all = all && k.passed;
  if (json) {
    nlohmann::json j;
    j["passed"] = all;
    j["said"] = said;
    j["checks"] = nlohmann::json::array();
    for (const auto& k : checks) {
      j["checks"].push_back({{"name", k.name},
                             {"passed", k.passed},
                             {"detail", k.detail},
                             {"ms", std::round(k.ms * 10) / 10}});
    }
    out << j.dump() << "\n";
  } else {
    out << "iDog self test (" << config_path << ")\n";
    for (const auto& k : checks) {
      char line[64];
      std::snprintf(line, sizeof line, "  %-4s %-12s", k.passed ? "ok" : "FAIL", k.name.c_str());
      out << line << k.detail << "\n";
    }
    out << (all ? "All checks passed.\n" : "Some checks failed.\n");
    if (!said.empty()) out << "Said: \"" << said << "\"\n";
  }
  if (!load.config) return 2;
  return all ? 0 : 1;
}

}  // namespace idog::app
