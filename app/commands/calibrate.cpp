#include "app/commands/calibrate.hpp"

#include <utility>

#include <cmath>
#include <functional>
#include <iomanip>
#include <memory>
#include <sstream>
#include <vector>

#include <boost/asio.hpp>
#include <nlohmann/json.hpp>

#include "app/clock.hpp"
#include "app/config.hpp"
#include "app/guardian.hpp"
#include "app/modules/module.hpp"
#include "app/modules/vision_module.hpp"
#include "devices/sim/scenario.hpp"
#include "nav_core/common/geometry.hpp"
#include "nav_core/laser/calibration.hpp"
#include "nav_core/laser/laser_scan.hpp"
#include "nav_core/safety/supervisor.hpp"

namespace idog::app {
namespace {

namespace asio = boost::asio;

struct Measured {
  bool ok = false;
  std::string problem;
  double driven_m = 0;  // How far it drove straight on.
  nav::LaserYawFit laser;
  nav::CameraFit camera;
};

// The procedure: a state a step, every 0.1 s; what the laser and camera see at each standstill.
class Calibrator {
 public:
  Calibrator(ModuleContext& ctx, std::function<void(const Measured&)> done)
      : ctx_(ctx), done_(std::move(done)), timer_(ctx.io) {}

  void Start() {
    ctx_.bus.Subscribe<msg::Scan>([this](const msg::Scan& s) { OnScan(s); });
    ctx_.bus.Subscribe<msg::Obstacles>([this](const msg::Obstacles& o) {
      facts_.points_in_robot_frame = o.points;
      facts_.laser_s = ctx_.Now() - msg::AgeS(o.t_us);
    });
    ctx_.bus.Subscribe<msg::Vision>([this](const msg::Vision& v) {
      facts_.camera_s = ctx_.Now() - msg::AgeS(v.t_us);
      if (collecting_ && v.found) view_.AddVanishingPoint({v.vp_x, v.vp_y});
    });
    ctx_.bus.Subscribe<msg::Base>([this](const msg::Base& b) {
      if (b.ready) facts_.base_s = ctx_.Now() - msg::AgeS(b.t_us);
      facts_.base_ready = b.ready;
      facts_.bump = b.bump;
      facts_.cliff = b.cliff;
      facts_.wheel_drop = b.wheel_drop;
      base_ = b;
    });
    timer_.expires_after(std::chrono::milliseconds(100));
    Tick();
  }
  void Stop() {
    stopped_ = true;
    timer_.cancel();
    Send(nav::DriveCommand::Stop());
  }

 private:
  enum class Step { kWaiting, kStandAtStart, kForward, kStandAhead, kLeft, kStandLeft, kRight,
                    kStandRight, kBack, kDone };

  void OnScan(const msg::Scan& s) {
    if (!collecting_) return;
    nav::LaserScan scan;
    scan.geometry = {s.first_step, s.front_step, s.steps_per_revolution, s.min_range_mm,
                     s.max_range_mm};
    scan.ranges_mm = s.ranges_mm;
    // In the laser's own frame: what is measured is how it is turned.
    view_.AddScan(nav::ScanToPoints(scan, nav::LaserMount{0, 0, 0}));
  }
  void Send(const nav::DriveCommand& c) {
    ctx_.bus.Publish(msg::Drive{msg::NowMicros(), c, false});
  }
  void Fail(const std::string& why) {
    Send(nav::DriveCommand::Stop());
    Measured m;
    m.problem = why;
    m.driven_m = std::hypot(base_.x_m - start_x_, base_.y_m - start_y_);
    step_ = Step::kDone;
    done_(m);
  }
  double Yaw() const { return base_.yaw_rad; }
  void Begin(Step s) {
    step_ = s;
    since_s_ = ctx_.Now();
    start_x_ = base_.x_m;
    start_y_ = base_.y_m;
  }
  // A standstill: settle 0.5 s, then 2 s of scans and frames into a view.
  bool Stood(std::vector<nav::CalibrationView>& into) {
    Send(nav::DriveCommand::Stop());
    const double t = ctx_.Now() - since_s_;
    if (t >= 0.5 && !collecting_) {
      collecting_ = true;
      view_ = {};
    }
    if (t < 2.5) return false;
    collecting_ = false;
    into.push_back(view_.View());
    return true;
  }
  void Tick() {
    timer_.async_wait([this](const boost::system::error_code& e) {
      if (e || stopped_ || step_ == Step::kDone) return;
      timer_.expires_at(timer_.expiry() + std::chrono::milliseconds(100));
      Update();
      if (step_ != Step::kDone) Tick();
    });
  }
  // Forward only through the supervisor's gate (a thing ahead, a stale laser or base stops it).
  void Drive(const nav::DriveCommand& c) {
    const double now = ctx_.Now();
    supervisor_.Update(now, facts_);
    Send(supervisor_.Gate(now, facts_, c).command);
  }
  double Turned() const { return nav::WrapAngle(Yaw() - yaw0_); }

  void Update() {
    const double now = ctx_.Now(), in_step = now - since_s_;
    switch (step_) {
      case Step::kWaiting:
        Send(nav::DriveCommand::Stop());  // The base's watchdog hears from us.
        if (facts_.base_s && facts_.base_ready && facts_.laser_s && facts_.camera_s) {
          yaw0_ = Yaw();
          Begin(Step::kStandAtStart);
        } else if (now > 15) {
          Fail(std::string("the ") +
               (!facts_.base_s ? "robot base" : !facts_.laser_s ? "laser" : "camera") +
               " is not answering");
        }
        return;
      case Step::kStandAtStart:
        if (Stood(views_)) {
          Begin(Step::kForward);
        }
        return;
      case Step::kForward: {
        const double driven = std::hypot(base_.x_m - start_x_, base_.y_m - start_y_);
        if (driven >= kDriveM) {
          driven_ = driven;
          Begin(Step::kStandAhead);
        } else if (in_step > kDriveM / kSpeedMps + 8) {
          Fail("something is in the way ahead: the robot needs 1.5 m free in front of it");
        } else {
          Drive(nav::DriveFromCurvature(kSpeedMps, 0));
        }
        return;
      }
      case Step::kStandAhead:
        if (Stood(ahead_)) {
          yaw0_ = Yaw();
          Begin(Step::kLeft);
        }
        return;
      case Step::kLeft:
        if (Turned() >= kTurnRad) Begin(Step::kStandLeft);
        else Drive(nav::Spin(kSpinMps, true));
        return;
      case Step::kStandLeft:
        if (Stood(ahead_)) Begin(Step::kRight);
        return;
      case Step::kRight:
        if (Turned() <= -kTurnRad) Begin(Step::kStandRight);
        else Drive(nav::Spin(kSpinMps, false));
        return;
      case Step::kStandRight:
        if (Stood(ahead_)) Begin(Step::kBack);
        return;
      case Step::kBack:
        if (Turned() >= 0) {
          Send(nav::DriveCommand::Stop());
          Finish();
        } else {
          Drive(nav::Spin(kSpinMps, true));
        }
        return;
      case Step::kDone:
        return;
    }
  }
  void Finish() {
    step_ = Step::kDone;
    Measured m;
    m.driven_m = driven_;
    m.laser = nav::LaserYawFromDrive(views_[0], ahead_[0], driven_);
    if (!m.laser.yaw_rad) {
      m.problem = m.laser.problem;
      done_(m);
      return;
    }
    const Config& c = ctx_.config;
    const cv::Point2d principal = c.vision.principal_point_px.value_or(
        cv::Point2d(c.camera.width / 2.0, c.camera.height / 2.0));
    m.camera = nav::CameraFromViews(ahead_, *m.laser.yaw_rad, {c.camera.width, c.camera.height},
                                    principal);
    m.ok = m.camera.tilt_rad.has_value();
    if (!m.ok) m.problem = m.camera.problem;
    done_(m);
  }

  static constexpr double kDriveM = 1.0, kSpeedMps = 0.15, kSpinMps = 0.08;
  static constexpr double kTurnRad = nav::DegToRad(12);
  ModuleContext& ctx_;
  std::function<void(const Measured&)> done_;
  Timer timer_;
  nav::Supervisor supervisor_;
  nav::SupervisorInputs facts_;
  msg::Base base_;
  Step step_ = Step::kWaiting;
  bool stopped_ = false, collecting_ = false;
  double since_s_ = 0, start_x_ = 0, start_y_ = 0, yaw0_ = 0, driven_ = 0;
  nav::ViewAverager view_;
  std::vector<nav::CalibrationView> views_, ahead_;
};

std::string Fixed(double v, int digits) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return os.str();
}

int Report(const Measured& m, const Config& config, bool json, std::ostream& out,
           std::ostream& log) {
  if (!m.ok) {
    log << "idog calibrate: could not measure: " << m.problem << "\n";
    if (json) {
      out << nlohmann::json{{"ok", false}, {"problem", m.problem}, {"driven_m", m.driven_m}}.dump()
          << "\n";
    }
    return 1;
  }
  const double yaw = nav::RadToDeg(*m.laser.yaw_rad), tilt = nav::RadToDeg(*m.camera.tilt_rad);
  const double hfov = nav::RadToDeg(*m.camera.hfov_rad), pan = nav::RadToDeg(*m.camera.pan_rad);
  const double heading = nav::RadToDeg(*m.laser.robot_heading_rad);
  if (json) {
    out << nlohmann::json{{"ok", true},
                          {"lidar_mount_yaw_deg", yaw},
                          {"camera_tilt_deg", tilt},
                          {"camera_hfov_deg", hfov},
                          {"camera_pan_deg", pan},
                          {"robot_heading_deg", heading},
                          {"driven_m", m.driven_m}}
               .dump()
        << "\n";
    return 0;
  }
  out << "idog calibrate: measured (the robot stood " << Fixed(heading, 1)
      << " degrees from the corridor's line). Put these lines in the config:\n\n"
      << "[camera]\nhfov_deg = " << Fixed(hfov, 1) << "\n\n[lidar]\nmount_yaw_deg = "
      << Fixed(yaw, 1) << "\n\n"
      << "(the config has hfov_deg " << Fixed(config.camera.hfov_deg, 1) << " and mount_yaw_deg "
      << Fixed(config.lidar.mount_yaw_deg, 1) << ")\n"
      << "The camera looks " << Fixed(std::abs(tilt), 1) << " degrees "
      << (tilt >= 0 ? "down" : "up") << " from level"
      << (std::abs(tilt) > 20 ? ": tip it nearer level, the corridor's far end must be in view.\n"
                              : ".\n");
  if (std::abs(pan) > 2) {
    out << "The camera is turned " << Fixed(std::abs(pan), 1) << " degrees to the "
        << (pan > 0 ? "left" : "right")
        << " on the robot: straighten it on its mount (iDog steers by where it points).\n";
  }
  return 0;
}

}  // namespace

int RunCalibrate(const CalibrateArgs& args, std::ostream& out, std::ostream& log) {
  Config config;
  if (!args.config_path.empty()) {
    const ConfigLoad load = LoadConfig(args.config_path);
    if (!load.config) {
      log << "idog calibrate: the config " << args.config_path << " has errors:\n";
      for (const auto& e : load.errors) log << "  " << e << "\n";
      return 2;
    }
    config = *load.config;
  }
  std::optional<devices::sim::Scenario> scenario;
  if (!args.scenario_path.empty()) {
    devices::sim::ScenarioLoad loaded = devices::sim::LoadScenario(args.scenario_path);
    if (!loaded.scenario) {
      log << "idog calibrate: the scenario " << args.scenario_path << " has errors:\n";
      for (const auto& e : loaded.errors) log << "  " << e << "\n";
      return 2;
    }
    scenario = std::move(loaded.scenario);
    // The scenario's devices are the hardware; the config's calibration stays what iDog
    // believes.
    config.camera.source = config.lidar.port = config.robot.port = "sim";
    config.handle.device = "none";
    config.camera.width = scenario->camera.width;
    config.camera.height = scenario->camera.height;
    config.camera.fps = scenario->camera_fps;
  } else if (config.robot.port == "sim") {
    log << "idog calibrate: the config drives the simulated base: give a scenario "
           "(--scenario) to calibrate in the simulated world, or a config with the robot's "
           "devices\n";
    return 2;
  }
  std::optional<VirtualTime> clock;
  if (scenario) clock.emplace();
  if (!scenario) {
    GuardianOptions g;
    g.port = config.robot.port;
    g.stop_mode = config.robot.stop_mode == "safe" ? devices::create::StopMode::kSafe
                                                  : devices::create::StopMode::kPassive;
    g.log_tag = "idog calibrate";
    if (const Status s = StartBaseGuardian(g, log); !s.ok()) {
      log << "idog calibrate: " << s.message() << "; the robot will not move\n";
      return 1;
    }
  }
  asio::io_context io;
  Bus bus(io.get_executor());
  ModuleContext ctx{io, bus, config, scenario ? &*scenario : nullptr};
  bus.Subscribe<msg::Event>([&](const msg::Event& e) {
    log << "idog calibrate: [" << Fixed(ctx.Now(), 2) << " s] " << e.text << "\n";
  });
  std::vector<std::unique_ptr<Module>> modules;
  VisionModule* vision = nullptr;
  for (const char* name : {"robot", "laser", "vision"}) {
    std::unique_ptr<Module> m = MakeModule(name, ctx);
    if (auto* v = dynamic_cast<VisionModule*>(m.get())) vision = v;
    if (const Status s = m->Start(); !s.ok()) {
      log << "idog calibrate: the " << name << " module cannot start: " << s.message() << "\n";
      for (auto& started : modules) started->Stop();
      return 1;
    }
    modules.push_back(std::move(m));
  }
  std::optional<Measured> result;
  Calibrator calibrator(ctx, [&](const Measured& m) { result = m; });
  calibrator.Start();
  log << "idog calibrate: standing, then 1 m straight on, then 12 degrees left and right\n";
  if (scenario) {
    // As the simulator steps (app/commands/sim_runner.cpp): what is due runs, a frame in hand
    // is finished and its result run, then the clock moves to the next timer.
    while (!result && ctx.Now() < 120) {
      io.poll();
      if (vision && vision->WaitIdle()) io.poll();
      const auto wait = NextTimerWait(io);
      clock->Advance(std::min<AppClock::duration>(
          std::max<AppClock::duration>(wait.value_or(std::chrono::milliseconds(10)),
                                       std::chrono::milliseconds(1)),
          std::chrono::milliseconds(10)));
    }
  } else {
    asio::signal_set signals(io, SIGINT, SIGTERM);
    signals.async_wait([&](const boost::system::error_code& e, int) {
      if (!e) result = Measured{false, "interrupted", 0, {}, {}};
    });
    while (!result && !io.stopped()) io.run_one_for(std::chrono::milliseconds(100));
  }
  calibrator.Stop();
  io.poll();
  for (auto it = modules.rbegin(); it != modules.rend(); ++it) (*it)->Stop();
  if (!result) result = Measured{false, "it took too long (2 minutes)", 0, {}, {}};
  return Report(*result, config, args.json, out, log);
}

}  // namespace idog::app
