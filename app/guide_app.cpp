#include "app/guide_app.hpp"

#include <termios.h>
#include <unistd.h>

#include <cstdio>

#include <opencv2/core/utility.hpp>

#include "devices/audio/audio_sink.hpp"
#include "devices/camera/camera_source.hpp"
#include "nav_core/scan_filters.hpp"
#include "nav_core/vanishing_point.hpp"

namespace idog::app {
namespace {

namespace asio = boost::asio;

std::chrono::steady_clock::duration Seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}

}  // namespace

GuideApp::GuideApp(asio::io_context& io, Config config, RunOptions options, std::ostream& log)
    : io_(io),
      config_(std::move(config)),
      options_(options),
      log_(log),
      controller_(config_.control),
      control_timer_(io),
      physics_timer_(io),
      scan_timer_(io),
      frame_timer_(io),
      duration_timer_(io),
      exit_timer_(io),
      signals_(io, SIGINT, SIGTERM),
      stdin_(io),
      gesture_timer_(io) {}

GuideApp::~GuideApp() {
  if (terminal_raw_) {
    termios t{};
    tcgetattr(0, &t);
    t.c_lflag |= ICANON | ECHO;
    tcsetattr(0, TCSANOW, &t);
  }
  {
    std::lock_guard<std::mutex> lock(vision_mu_);
    vision_stop_ = true;
  }
  vision_cv_.notify_all();
  if (vision_thread_.joinable()) vision_thread_.join();
  if (sim_base_) sim_base_->Command(nav::DriveCommand::Stop());
  create_.reset();  // Its destructor stops the wheels.
  urg_.reset();     // QT: the laser goes off.
  if (speech_) speech_->Stop();
}

double GuideApp::Now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void GuideApp::Log(const std::string& line) {
  char stamp[32];
  std::snprintf(stamp, sizeof stamp, "[%7.2f s] ", Now());
  log_ << "idog: " << stamp << line << std::endl;
}

void GuideApp::Announce(const access::Announcement& a) {
  if (speech_) speech_->Say(a);
}

Status GuideApp::Start() {
  // Speech first, so that everything after it can be said.
  if (const Status e = earcons_.Load(config_.audio.earcons); !e.ok())
    Log("no earcons: " + e.message());
  if (!config_.audio.messages.empty()) {
    for (const auto& e : messages_.LoadOverrides(config_.audio.messages)) Log("message file: " + e);
  }
  auto on_error = [this](const std::string& e) {
    asio::post(io_, [this, e] { Log("sound: " + e); });
  };
  speech_ = std::make_unique<access::SpeechWorker>(devices::audio::MakeSink(config_.audio.sink),
                                                   config_.audio.voice, &earcons_,
                                                   access::AnnouncerOptions{}, on_error);
  if (const Status s = speech_->Start(); !s.ok()) {
    Log(s.message());
    speech_.reset();
    if (!config_.audio.fallback.empty()) {
      Log("speech goes to " + config_.audio.fallback + " instead");
      speech_ = std::make_unique<access::SpeechWorker>(
          devices::audio::MakeSink(config_.audio.fallback), config_.audio.voice, &earcons_,
          access::AnnouncerOptions{}, on_error);
      if (const Status f = speech_->Start(); !f.ok()) {
        Log("no speech at all: " + f.message() + "; guiding goes on without it");
      }
    }
  }

  const bool cam_sim = config_.camera.source == "sim", lidar_sim = config_.lidar.port == "sim",
             base_sim = config_.robot.port == "sim";
  if (cam_sim != lidar_sim || lidar_sim != base_sim) {
    return Status::Error(
        "the camera, the laser and the robot must all be \"sim\" or all real devices");
  }
  sim_ = cam_sim;
  if (sim_) {
    const auto load = devices::sim::LoadScenario(config_.sim.scenario);
    if (!load.scenario) {
      std::string all;
      for (const auto& e : load.errors) all += "\n  " + e;
      return Status::Error("the simulator's scenario cannot be used:" + all);
    }
    scenario_ = load.scenario;
    StartSim();
  } else {
    StartReal();
  }

  StartHandle();
  signals_.async_wait([this](const boost::system::error_code& e, int sig) {
    if (!e) Shutdown(sig == SIGINT ? "interrupted (SIGINT)" : "asked to end (SIGTERM)");
  });
  if (options_.duration_s) {
    duration_timer_.expires_after(Seconds(*options_.duration_s));
    duration_timer_.async_wait([this](const boost::system::error_code& e) {
      if (!e) Shutdown("the run's duration is over");
    });
  }
  control_timer_.expires_after(Seconds(config_.control.period_s));
  ControlTick();
  Log(std::string("started: ") + (sim_ ? "simulated world " + scenario_->name : "real devices"));
  return Status::Ok();
}

void GuideApp::StartSim() {
  sim_base_ = std::make_unique<devices::sim::SimBase>(devices::sim::BaseModel{}, scenario_->start);
  sim_lidar_ = std::make_unique<devices::sim::SimLidar>(devices::sim::LidarModel{},
                                                        scenario_->world.texture_seed + 11);
  devices::sim::CameraModel cam = scenario_->camera;
  cam.width = config_.camera.width;
  cam.height = config_.camera.height;
  sim_camera_ = std::make_unique<devices::sim::SimCamera>(cam);
  base_ready_ = true;
  vision_thread_ = std::thread([this] { VisionLoop(); });
  physics_timer_.expires_after(std::chrono::milliseconds(10));
  PhysicsTick();
  scan_timer_.expires_after(std::chrono::milliseconds(100));
  SimScanTick();
  frame_timer_.expires_after(Seconds(1.0 / config_.camera.fps));
  SimFrameTick();
}

void GuideApp::PhysicsTick() {
  physics_timer_.async_wait([this](const boost::system::error_code& e) {
    if (e) return;
    physics_timer_.expires_at(physics_timer_.expiry() + std::chrono::milliseconds(10));
    sim_base_->Step(scenario_->world, sim_t_, 0.01);
    sim_t_ += 0.01;
    bumper_ = sim_base_->bumper();
    PhysicsTick();
  });
}

void GuideApp::SimScanTick() {
  scan_timer_.async_wait([this](const boost::system::error_code& e) {
    if (e) return;
    scan_timer_.expires_at(scan_timer_.expiry() + std::chrono::milliseconds(100));
    points_ = nav::ScanToPoints(
        nav::MovingMedian(sim_lidar_->Scan(scenario_->world, sim_base_->pose(), sim_t_), 3),
        devices::sim::LidarModel{}.mount);
    last_scan_s_ = Now();
    SimScanTick();
  });
}

void GuideApp::SimFrameTick() {
  frame_timer_.async_wait([this](const boost::system::error_code& e) {
    if (e) return;
    frame_timer_.expires_at(frame_timer_.expiry() + Seconds(1.0 / config_.camera.fps));
    // Render on the worker, from a snapshot of the world taken here.
    std::lock_guard<std::mutex> lock(vision_mu_);
    if (!vision_busy_) {
      vision_busy_ = true;
      const devices::sim::World world = scenario_->world;
      const devices::sim::RobotPose pose = sim_base_->pose();
      const double t = sim_t_;
      const long n = frames_++;
      vision_job_ = [this, world, pose, t, n] {
        return sim_camera_->Render(world, pose, t, static_cast<std::uint64_t>(n));
      };
      vision_cv_.notify_one();
    }
    SimFrameTick();
  });
}

void GuideApp::VisionLoop() {
  // One core for vision: the io_context thread and speech keep the other.
  cv::setNumThreads(1);
  nav::VanishingPointEstimator estimator(config_.vision);
  std::unique_ptr<devices::camera::CameraSource> camera;
  if (!sim_) {
    camera = std::make_unique<devices::camera::CameraSource>(devices::camera::CameraOptions{
        config_.camera.source, config_.camera.width, config_.camera.height, config_.camera.fps,
        true, true, std::chrono::milliseconds(500)});
    if (const Status s = camera->Open(); !s.ok()) {
      asio::post(io_, [this, m = s.message()] { Log("camera: " + m); });
    }
  }
  while (true) {
    cv::Mat frame;
    if (sim_) {
      std::function<cv::Mat()> job;
      {
        std::unique_lock<std::mutex> lock(vision_mu_);
        vision_cv_.wait(lock, [this] { return vision_stop_ || vision_job_; });
        if (vision_stop_) return;
        job = std::move(vision_job_);
        vision_job_ = nullptr;
      }
      frame = job();
    } else {
      {
        std::lock_guard<std::mutex> lock(vision_mu_);
        if (vision_stop_) return;
      }
      const devices::camera::ReadResult r = camera->Read();
      if (!r.frame) {
        asio::post(io_, [this, m = r.error] { Log("camera: " + m); });
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        continue;
      }
      frame = r.frame->image;
    }
    const nav::VpReport report = estimator.Estimate(frame);
    asio::post(io_, [this, d = report.deviation] {
      deviation_ = d;
      last_vision_s_ = Now();
    });
    std::lock_guard<std::mutex> lock(vision_mu_);
    vision_busy_ = false;
  }
}

void GuideApp::StartReal() {
  devices::hokuyo::UrgOptions u;
  u.port = config_.lidar.port;
  u.baud = config_.lidar.baud;
  u.stall_timeout =
      std::chrono::milliseconds(static_cast<int>(config_.safety.lidar_stale_s * 1000));
  urg_ = std::make_unique<devices::hokuyo::UrgDriver>(
      io_.get_executor(), u,
      [this](const nav::LaserScan& s) {
        points_ = nav::ScanToPoints(nav::MovingMedian(s, 3), nav::LaserMount{});
        last_scan_s_ = Now();
      },
      [this](const devices::hokuyo::UrgDriver::Event& e) {
        Log(std::string("laser scanner: ") + devices::hokuyo::ToString(e.kind) + ": " + e.message);
      });
  devices::create::CreateOptions c;
  c.port = config_.robot.port;
  c.full_mode = config_.robot.full_mode;
  c.watchdog = std::chrono::milliseconds(static_cast<int>(config_.safety.base_watchdog_s * 1000));
  create_ = std::make_unique<devices::create::CreateDriver>(
      io_.get_executor(), c,
      [this](const devices::create::SensorState& s) {
        bumper_ = s.AnyBump();
        cliff_ = s.AnyCliff();
        wheel_drop_ = s.AnyWheelDrop();
      },
      [this](const devices::create::CreateDriver::Event& e) {
        Log(std::string("robot base: ") + devices::create::ToString(e.kind) + ": " + e.message);
        if (e.kind == devices::create::CreateDriver::EventKind::kReady) base_ready_ = true;
        if (e.kind == devices::create::CreateDriver::EventKind::kLost ||
            e.kind == devices::create::CreateDriver::EventKind::kStale) {
          base_ready_ = false;
        }
        if (e.kind == devices::create::CreateDriver::EventKind::kBattery) {
          const int pct = std::stoi(e.message);
          if (pct <= 15) {
            Announce({messages_.Format(access::MessageId::kBatteryLow, {{"percent", e.message}}),
                      access::Priority::kNormal,
                      "battery",
                      "battery_low",
                      {}});
          }
          (void)pct;
        }
      });
  urg_->Start();
  create_->Start();
  vision_thread_ = std::thread([this] { VisionLoop(); });
}

void GuideApp::Drive(const nav::DriveCommand& c) {
  last_command_ = c;
  if (sim_base_) sim_base_->Command(c);
  if (create_) create_->Drive(c);
}

void GuideApp::ControlTick() {
  control_timer_.async_wait([this](const boost::system::error_code& e) {
    if (e || shutting_down_) return;
    control_timer_.expires_at(control_timer_.expiry() + Seconds(config_.control.period_s));
    const double now = Now();
    const bool have_all = last_vision_s_ >= 0 && last_scan_s_ >= 0 && base_ready_;
    nav::ControlInputs in;
    in.vision_deviation = deviation_;
    in.points_in_robot_frame = points_;
    in.events.bumper = bumper_;
    in.events.cliff = cliff_;
    in.events.wheel_drop = wheel_drop_;
    // A stream counts as stale once it has delivered and then gone quiet; before the first
    // data the robot simply waits in idle.
    in.events.camera_stale =
        last_vision_s_ >= 0 && now - last_vision_s_ > config_.safety.camera_stale_s;
    in.events.lidar_stale = last_scan_s_ >= 0 && now - last_scan_s_ > config_.safety.lidar_stale_s;
    in.events.base_stale = started_command_sent_ && !base_ready_;
    if (sim_base_) in.odometry_yaw_rad = sim_base_->pose().yaw_rad;
    if (started_command_sent_) {
      in.events.command = pending_command_;
      pending_command_ = nav::UserCommand::kNone;
    }
    if (have_all && !started_command_sent_) {
      started_command_sent_ = true;
      Announce(
          {messages_.Text(access::MessageId::kReady), access::Priority::kNormal, "ready", "", {}});
      Log("ready");
      if (config_.guide.autostart) in.events.command = nav::UserCommand::kStart;
    }
    const nav::ControlOutput out = controller_.Update(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(now)),
        in);
    Drive(out.command);
    if (out.transition) {
      nav::GuideTransition t = *out.transition;
      if (t.reason == nav::GuideReason::kUserStart &&
          in.events.command == nav::UserCommand::kStart && config_.guide.autostart &&
          t.from == nav::GuideState::kIdle) {
        t.reason = nav::GuideReason::kAutostart;
      }
      Log(std::string(nav::ToString(t.from)) + " -> " + nav::ToString(t.to) + ": " +
          access::ReasonWords(t.reason));
      std::optional<double> y;
      if (out.envelope.centroid_in_robot_frame) y = out.envelope.centroid_in_robot_frame->y;
      const access::Feedback f = access::ForTransition(t, messages_, y);
      if (f.speech) Announce(*f.speech);
      if (f.haptic && handle_) handle_->Vibrate(access::ToRumble(access::Pattern(*f.haptic)));
    }
    ControlTick();
  });
}

void GuideApp::Shutdown(const std::string& why) {
  if (shutting_down_) return;
  shutting_down_ = true;
  Drive(nav::DriveCommand::Stop());
  if (create_) create_->Stop();  // Stop bytes written synchronously.
  if (urg_) urg_->Stop();
  std::string where;
  if (sim_base_) {
    char buf[96];
    std::snprintf(buf, sizeof buf, " (%.1f m along the corridor, %.2f m from its middle)",
                  sim_base_->pose().x_m, sim_base_->pose().y_m);
    where = buf;
  }
  Log("stopping: " + why + where);
  Announce({messages_.Text(access::MessageId::kStopped),
            access::Priority::kUrgent,
            "state",
            "stop",
            {}});
  for (auto* t : {&control_timer_, &physics_timer_, &scan_timer_, &frame_timer_, &duration_timer_})
    t->cancel();
  signals_.cancel();
  if (speech_) speech_->Flush(std::chrono::milliseconds(3000));
  io_.stop();
}

void GuideApp::StartHandle() {
  access::CommandMap map = access::CommandMap::Default();
  for (const auto& [gesture, action] : config_.handle.gestures) {
    std::string ignored;
    map.Bind(*access::ParseBinding(gesture, &ignored),
             *access::ParseUserAction(action));  // Validated.
  }
  commands_ = std::make_unique<access::HandleCommands>(map, config_.handle.deadman);
  speed_.emplace(config_.control.set_speed_mps, 0.1, config_.control.max_speed_mps);
  if (!config_.handle.keys.empty()) {
    buttons_ = access::ButtonMap();
    const std::map<std::string, access::Button> names = {{"main", access::Button::kMain},
                                                         {"up", access::Button::kUp},
                                                         {"down", access::Button::kDown},
                                                         {"deadman", access::Button::kDeadman}};
    for (const auto& [b, key] : config_.handle.keys) {
      std::string ignored;
      buttons_.Add(key, names.at(b), &ignored);  // Validated with the config.
    }
  }
  gesture_timer_.expires_after(std::chrono::milliseconds(50));
  GestureTick();
  if (config_.handle.device == "none") return;
  if (config_.handle.device == "keyboard") {
    if (!isatty(0)) return;  // A service or a test: no terminal to read.
    termios t{};
    tcgetattr(0, &t);
    t.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
    tcsetattr(0, TCSANOW, &t);
    terminal_raw_ = true;
    stdin_.assign(dup(0));
    Log("keyboard: space = main button (click: start, press: stop), + / - = faster / slower, w = "
        "why, s = status, "
        "m = mute, x = stop");
    ReadKeyboard();
    return;
  }
  devices::handle::HandleOptions h;
  h.device = config_.handle.device;
  h.keys = buttons_.codes();
  handle_ = std::make_unique<devices::handle::HandleDevice>(
      io_.get_executor(), h,
      [this](const devices::handle::KeyChange& k) {
        const auto b = buttons_.Lookup(k.code);
        if (!b || k.repeat) return;
        // The kernel's event times share no clock with ours: the gesture timing uses arrival.
        OnGestures(
            gestures_.Event(*b, k.pressed, std::chrono::steady_clock::now().time_since_epoch()));
      },
      [this](const devices::handle::HandleDevice::Event& e) {
        Log("handle: " + e.message);
        if (e.kind == devices::handle::HandleDevice::EventKind::kLost) {
          pending_command_ =
              nav::UserCommand::kStop;  // Without its handle the user cannot stop it.
          Announce({messages_.Format(access::MessageId::kDeviceLost, {{"device", "handle"}}),
                    access::Priority::kUrgent,
                    "handle",
                    "fault",
                    {}});
        } else if (e.kind == devices::handle::HandleDevice::EventKind::kConnected &&
                   started_command_sent_) {
          Announce({messages_.Format(access::MessageId::kDeviceBack, {{"device", "handle"}}),
                    access::Priority::kNormal,
                    "handle",
                    "start",
                    {}});
        }
      });
  handle_->Start();
}

void GuideApp::ReadKeyboard() {
  stdin_.async_read_some(asio::buffer(key_buffer_), [this](const boost::system::error_code& e,
                                                           std::size_t n) {
    if (e || shutting_down_) return;
    const auto now = std::chrono::steady_clock::now().time_since_epoch();
    for (const access::KeyboardCommand& k : keyboard_.Feed(std::string(key_buffer_.data(), n))) {
      using K = access::KeyboardCommand;
      if (k.kind == K::Kind::kButton) {
        // A key is a press and a release at once: a click.
        OnGestures(gestures_.Event(k.button, true, now));
        OnGestures(gestures_.Event(k.button, false, now + std::chrono::milliseconds(60)));
      } else if (k.kind == K::Kind::kAction) {
        Act(k.action);
      } else {
        Log("arrow keys: the manual override is not available in idog run; use the buttons");
      }
    }
    ReadKeyboard();
  });
}

void GuideApp::GestureTick() {
  gesture_timer_.async_wait([this](const boost::system::error_code& e) {
    if (e) return;
    gesture_timer_.expires_at(gesture_timer_.expiry() + std::chrono::milliseconds(50));
    OnGestures(gestures_.Tick(std::chrono::steady_clock::now().time_since_epoch()));
    GestureTick();
  });
}

void GuideApp::OnGestures(const std::vector<access::Gesture>& gestures) {
  const bool moving = controller_.state() == nav::GuideState::kGuiding ||
                      controller_.state() == nav::GuideState::kAvoiding;
  for (const access::Gesture& g : gestures) {
    if (const auto a = commands_->OnGesture(g, moving)) Act(*a);
  }
}

void GuideApp::Act(access::UserAction action) {
  using access::UserAction;
  Log(std::string("user: ") + access::ToString(action));
  if (speech_ && action != UserAction::kStop) speech_->Earcon("button");
  switch (action) {
    case UserAction::kStart:
      pending_command_ = nav::UserCommand::kStart;
      break;
    case UserAction::kStop:
      pending_command_ = nav::UserCommand::kStop;
      Drive(nav::DriveCommand::Stop());  // At once, before the next control period.
      break;
    case UserAction::kFaster:
    case UserAction::kSlower: {
      const access::Announcement a =
          action == UserAction::kFaster ? speed_->Faster(messages_) : speed_->Slower(messages_);
      controller_.set_speed_mps(speed_->value_mps());
      Announce(a);
      break;
    }
    case UserAction::kMute:
      muted_ = !muted_;
      if (speech_) {
        if (!muted_) speech_->SetMuted(false);
        speech_->Earcon("mute");
        Announce({messages_.Text(muted_ ? access::MessageId::kMuted : access::MessageId::kUnmuted),
                  access::Priority::kUrgent,
                  "mute",
                  "",
                  {}});
        if (muted_) speech_->SetMuted(true);
      }
      break;
    case UserAction::kWhy:
      Announce(access::WhyAnswer(controller_.state(), controller_.reason(), messages_));
      break;
    case UserAction::kStatus: {
      std::string pct = "unknown";
      if (create_ && create_->state().BatteryPercent())
        pct = std::to_string(*create_->state().BatteryPercent());
      if (sim_) pct = "100";
      Announce({messages_.Format(access::MessageId::kStatus,
                                 {{"speed", access::SpeedSetting::Words(speed_->value_mps())},
                                  {"percent", pct}}),
                access::Priority::kChatty,
                "status",
                "",
                {}});
      break;
    }
    case UserAction::kRelease:
      pending_command_ = nav::UserCommand::kStop;
      Drive(nav::DriveCommand::Stop());
      if (create_) create_->ReleaseMotors();
      Announce({messages_.Text(access::MessageId::kMotorsReleased),
                access::Priority::kUrgent,
                "state",
                "stop",
                {}});
      break;
  }
}

int RunGuide(const std::string& config_path, const RunOptions& options, std::ostream& out,
             std::ostream& log) {
  const ConfigLoad load = LoadConfig(config_path);
  if (!load.config) {
    log << "idog: the config " << config_path << " has errors; the robot will not move:\n";
    for (const auto& e : load.errors) log << "  " << e << "\n";
    return 2;
  }
  asio::io_context io;
  GuideApp app(io, *load.config, options, log);
  if (const Status s = app.Start(); !s.ok()) {
    log << "idog: cannot start: " << s.message() << "\n";
    return 1;
  }
  try {
    io.run();
  } catch (const std::exception& e) {
    log << "idog: fatal error: " << e.what() << "; stopping the base\n";
    app.Shutdown(std::string("fatal error: ") + e.what());
    return 1;
  }
  out << "idog: ended in state " << nav::ToString(app.state()) << "\n";
  return 0;
}

}  // namespace idog::app
