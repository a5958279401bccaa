#include "app/commands/guide_app.hpp"

#include <grp.h>
#include <pwd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "accessibility/guide_voice.hpp"
#include "app/bus/json.hpp"
#include "app/commands/spoken_exit.hpp"
#include "app/guardian.hpp"
#include "app/lcm/lcm_transport.hpp"
#include "app/modules/speech_module.hpp"
#include "app/modules/vision_module.hpp"

namespace idog::app {
namespace {

namespace asio = boost::asio;

}  // namespace

GuideApp::GuideApp(asio::io_context& io, Config config, RunOptions options, std::ostream& log)
    : io_(io),
      config_(std::move(config)),
      options_(std::move(options)),
      log_(log),
      bus_(io.get_executor()),
      context_{io, bus_, config_},
      duration_timer_(io),
      exit_timer_(io),
      signals_(io, SIGINT, SIGTERM) {
  if (options_.modules.empty()) options_.modules = ModuleNames();
}

GuideApp::~GuideApp() {
  // Every exit path stops the base: the robot module's Stop writes the stop bytes at once.
  for (auto it = modules_.rbegin(); it != modules_.rend(); ++it) (*it)->Stop();
  modules_.clear();
}

void GuideApp::Log(const std::string& line, LogLevel level) {
  char stamp[32];
  std::snprintf(stamp, sizeof stamp, "[%7.2f s] ", context_.Now());
  log_ << Priority(level) << options_.log_tag << ": " << stamp << line << std::endl;
}

Module* GuideApp::Find(const std::string& name) {
  for (auto& m : modules_)
    if (name == m->name()) return m.get();
  return nullptr;
}

Status GuideApp::Start() {
  bool any_sim = false;
  for (const auto& name : options_.modules) any_sim = any_sim || ModuleSimulated(name, config_);
  if (any_sim) {
    const auto load = devices::sim::LoadScenario(config_.sim.scenario);
    if (!load.scenario) {
      std::string all;
      for (const auto& e : load.errors) all += "\n  " + e;
      return Status::Error("the simulator's scenario cannot be used:" + all);
    }
    scenario_ = load.scenario;
    context_.scenario = &*scenario_;
  }

  // The log: what a person and journald read.
  // Only what happens in this process: a daemon logs its own module, not the others'.
  bus_.SubscribeLocal<msg::Event>([this](const msg::Event& e) { Log(e.text, e.level); });
  bus_.Subscribe<msg::Status>([this](const msg::Status& s) { status_ = s; });
  bus_.SubscribeLocal<msg::Status>([this](const msg::Status& s) {
    if (s.transition) {
      // A fault is what a person must look at; the other changes are the run's story.
      Log(std::string(nav::ToString(s.transition->from)) + " -> " +
              nav::ToString(s.transition->to) + ": " + access::ReasonWords(s.transition->reason),
          s.transition->to == nav::GuideState::kFault ? LogLevel::kWarning : LogLevel::kInfo);
    }
  });
  bus_.SubscribeLocal<msg::User>([this](const msg::User& u) {
    if (u.kind == msg::User::Kind::kAction) {
      Log(std::string("user: ") + access::ToString(u.action));
    }
  });
  bus_.Subscribe<msg::Base>([this](const msg::Base& b) { base_ = b; });

  // A session is recorded under --record's folder, else [record] dir's (a daemon records none).
  const std::string record_root = !options_.record_dir.empty()  ? options_.record_dir
                                  : options_.record_from_config ? config_.record.dir
                                                                : std::string();
  if (!record_root.empty()) {
    recorder_ = std::make_unique<Recorder>(bus_, record_root,
                                           RecordLimits{config_.record.max_mb, config_.record.keep},
                                           config_.camera.fps, std::chrono::system_clock::now());
    if (const Status s = recorder_->Open(); !s.ok()) return s;
  }

  for (const auto& name : options_.modules) {
    std::unique_ptr<Module> m = MakeModule(name, context_);
    if (!m) return Status::Error("there is no module called \"" + name + "\"");
    if (auto* v = dynamic_cast<VisionModule*>(m.get()); v && recorder_) {
      v->SetFrameTap([r = recorder_.get()](std::int64_t n, std::int64_t t, const cv::Mat& f) {
        r->Frame(n, t, f);
      });
    }
    if (const Status s = m->Start(); !s.ok()) {
      return Status::Error(std::string("the ") + m->name() +
                           " module cannot start: " + s.message());
    }
    modules_.push_back(std::move(m));
  }

  signals_.async_wait([this](const boost::system::error_code& e, int sig) {
    if (!e) Shutdown(sig == SIGINT ? "interrupted (SIGINT)" : "asked to end (SIGTERM)");
  });
  if (options_.duration_s) {
    duration_timer_.expires_after(Seconds(*options_.duration_s));
    duration_timer_.async_wait([this](const boost::system::error_code& e) {
      if (!e) Shutdown("the run's duration is over");
    });
  }
  // A real base with a simulated sensor, named on purpose in the config: said aloud, and
  // logged, at every start.
  if (config_.robot.port != "sim" && !config_.robot.simulated_on_purpose.empty()) {
    const access::MessageCatalogue messages = Catalogue(config_);
    std::vector<std::string> which;
    for (const std::string& d : config_.robot.simulated_on_purpose) {
      which.push_back(messages.Text(d == "camera" ? access::MessageId::kDeviceCamera
                                                  : access::MessageId::kDeviceLaser));
    }
    const std::string warning =
        messages.Format(access::MessageId::kTestMode, {{"device", messages.List(which)}});
    Log("warning: " + warning);
    bus_.Publish(msg::Speech{msg::NowMicros(),
                             msg::Speech::Kind::kSay,
                             {warning, access::Priority::kUrgent, "test_mode", "fault", {}},
                             ""});
  }
  std::string what;
  for (const auto& m : modules_) what += std::string(what.empty() ? "" : ", ") + m->name();
  const bool all_sim = scenario_ && ModuleSimulated("robot", config_);
  Log("started " + what + (scenario_ ? " in the simulated world " + scenario_->name : "") +
      (scenario_ && !all_sim ? " (with real devices)" : "") +
      (recorder_ ? "; recording to " + recorder_->folder() : ""));
  return Status::Ok();
}

void GuideApp::Shutdown(const std::string& why) {
  if (shutting_down_) return;
  shutting_down_ = true;
  // The robot first: its Stop writes the stop bytes synchronously.
  if (Module* r = Find("robot")) r->Stop();
  for (auto& m : modules_) {
    if (std::string(m->name()) != "robot" && std::string(m->name()) != "speech") m->Stop();
  }
  std::string where;
  if (base_.simulated && scenario_) {
    const devices::sim::RobotPose at =
        devices::sim::WorldPose(*scenario_, {base_.x_m, base_.y_m, base_.yaw_rad});
    char buf[96];
    std::snprintf(buf, sizeof buf, " (%.1f m along the corridor, %.2f m from its middle)", at.x_m,
                  at.y_m);
    where = buf;
  }
  Log("stopping: " + why + where);
  duration_timer_.cancel();
  signals_.cancel();
  const std::string stopped = Catalogue(config_).Text(access::MessageId::kStopped);
  if (auto* s = dynamic_cast<SpeechModule*>(Find("speech"))) {
    s->SayFinal(stopped, std::chrono::milliseconds(3000));
    io_.stop();
    return;
  }
  // No speech here (a daemon): ask the speech module elsewhere, and give the message a moment.
  bus_.Publish(msg::Speech{msg::NowMicros(),
                           msg::Speech::Kind::kSay,
                           {stopped, access::Priority::kUrgent, "state", "stop", {}},
                           ""});
  exit_timer_.expires_after(std::chrono::milliseconds(100));
  exit_timer_.async_wait([this](const boost::system::error_code&) { io_.stop(); });
}

// An invalid config: every error, and nothing opened or moved; exit status 2.
static int ExplainInvalid(const std::string& path, const ConfigLoad& load, std::ostream& log) {
  log << Priority(LogLevel::kError) << "idog: the config " << path
      << " has errors; the robot will not move:\n";
  for (const auto& e : load.errors) log << "  " << e << "\n";
  return 2;
}

// A real base driven from this process: the base guardian first (app/guardian.hpp); false when
// it could not be started and nothing may drive.
static bool GuardTheBase(const Config& config, const std::string& tag, std::ostream& log) {
  if (config.robot.port == "sim") return true;
  GuardianOptions g;
  g.port = config.robot.port;
  g.stop_mode = config.robot.stop_mode == "safe" ? devices::create::StopMode::kSafe
                                                 : devices::create::StopMode::kPassive;
  g.log_tag = tag;
  if (const Status s = StartBaseGuardian(g, log); !s.ok()) {
    log << Priority(LogLevel::kError) << tag << ": " << s.message()
        << "; the robot will not move\n";
    return false;
  }
  return true;
}

int RunGuide(const std::string& config_path, const RunOptions& options, std::ostream& out,
             std::ostream& log) {
  const ConfigLoad load = LoadConfig(config_path);
  if (!load.config) {
    const int code = ExplainInvalid(config_path, load, log);
    log << Priority(LogLevel::kError) << "idog: " << SayConfigRefused(config_path) << "\n";
    return code;
  }
  if (!GuardTheBase(*load.config, options.log_tag, log)) return 1;
  asio::io_context io;
  GuideApp app(io, *load.config, options, log);
  if (const Status s = app.Start(); !s.ok()) {
    log << Priority(LogLevel::kError) << "idog: cannot start: " << s.message() << "\n";
    return 1;
  }
  try {
    io.run();
  } catch (const std::exception& e) {
    log << Priority(LogLevel::kCritical) << "idog: fatal error: " << e.what()
        << "; stopping the base\n";
    app.Shutdown(std::string("fatal error: ") + e.what());
    return 1;
  }
  out << "idog: ended in state " << nav::ToString(app.state()) << "\n";
  return 0;
}

int RunBaseStop(const BaseStopArgs& args, std::ostream& out, std::ostream& log) {
  if (!args.module.empty() && args.module != "robot") return 0;  // It drives no base.
  std::string port = args.port, mode = args.mode;
  if (!args.config_path.empty()) {
    const ConfigLoad load = LoadConfig(args.config_path);
    if (!load.config && port.empty()) {
      log << Priority(LogLevel::kError) << "idog base-stop: the config " << args.config_path
          << " has errors and no --port was given; the base's port is unknown\n";
      return 2;
    }
    if (load.config) {
      if (port.empty()) port = load.config->robot.port;
      if (mode.empty()) mode = load.config->robot.stop_mode;
    }
  }
  if (port.empty()) {
    log << Priority(LogLevel::kError)
        << "idog base-stop: say which port (--port) or which config (--config)\n";
    return kExitUsage;
  }
  if (port == "sim") {
    out << "idog base-stop: the config drives the simulated base; nothing to stop\n";
    return 0;
  }
  const auto stop_mode =
      mode == "safe" ? devices::create::StopMode::kSafe : devices::create::StopMode::kPassive;
  if (const int err = devices::create::WriteBaseStop(port.c_str(), stop_mode); err != 0) {
    log << Priority(LogLevel::kCritical) << "idog base-stop: cannot stop the base on " << port
        << ": " << std::strerror(err) << "\n";
    return 1;
  }
  out << "idog base-stop: the base on " << port << " was told to stop (Drive 0, "
      << (stop_mode == devices::create::StopMode::kSafe ? "Safe" : "Passive") << " mode)\n";
  return 0;
}

Status MakeKeyFile(const std::string& path, const std::string& owner) {
  uid_t uid = 0;
  gid_t gid = 0;
  if (!owner.empty()) {
    // Who, before anything is written: a name that is not there leaves no key behind.
    const std::size_t colon = owner.find(':');
    const std::string user = owner.substr(0, colon);
    const passwd* pw = ::getpwnam(user.c_str());
    if (pw == nullptr) {
      return Status::Error("there is no user \"" + user +
                           "\" to give the key to (make the service's user first: useradd)");
    }
    uid = pw->pw_uid;
    gid = pw->pw_gid;
    if (colon != std::string::npos) {
      const std::string group_name = owner.substr(colon + 1);
      const struct group* gr = ::getgrnam(group_name.c_str());
      if (gr == nullptr) return Status::Error("there is no group \"" + group_name + "\"");
      gid = gr->gr_gid;
    }
  }
  if (const Status s = lcmbus::WriteNewKey(path); !s.ok()) return s;
  if (!owner.empty() && ::chown(path.c_str(), uid, gid) != 0) {
    const int err = errno;
    ::unlink(path.c_str());
    return Status::Error("cannot give " + path + " to " + owner + ": " + std::strerror(err) +
                         (err == EPERM ? " (only root can: run it with sudo)" : "") +
                         "; no key was left");
  }
  return Status::Ok();
}

int RunDaemon(const std::string& config_path, const DaemonOptions& options, std::ostream& out,
              std::ostream& log) {
  const ConfigLoad load = LoadConfig(config_path);
  if (!load.config) {
    const int code = ExplainInvalid(config_path, load, log);
    // The speech daemon says it, once for the robot.
    if (options.module == "speech") {
      log << Priority(LogLevel::kError) << "idog speech: " << SayConfigRefused(config_path) << "\n";
    }
    return code;
  }
  const auto& names = ModuleNames();
  if (std::find(names.begin(), names.end(), options.module) == names.end()) {
    std::string all;
    for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
    log << Priority(LogLevel::kError) << "idog: there is no module \"" << options.module
        << "\"; the modules are: " << all << "\n";
    return kExitUsage;
  }
  if (options.replay && options.module == "robot") {
    log << Priority(LogLevel::kError) << "idog: the robot module never takes a replayed session\n";
    return kExitUsage;
  }
  if (options.module == "robot" && !GuardTheBase(*load.config, "idog robot", log)) return 1;
  asio::io_context io;
  RunOptions run;
  run.duration_s = options.duration_s;
  run.modules = {options.module};
  run.log_tag = "idog " + options.module;
  run.record_from_config = false;  // One module's daemon is not the session.
  GuideApp app(io, *load.config, run, log);
  lcmbus::LcmOptions lo;
  lo.url = load.config->lcm.url;
  lo.key_file = load.config->lcm.key_file;
  lo.max_age_s = load.config->lcm.max_age_s;
  lo.replay = options.replay;
  lo.sender_name = options.module;
  lcmbus::LcmTransport transport(io, app.bus(), lo);
  app.set_link_counts([&transport] {
    std::vector<std::pair<std::string, long>> counts;
    for (const auto& [verdict, n] : transport.counters().by_verdict)
      counts.emplace_back(lcmbus::ToString(verdict), n);
    return counts;
  });
  if (const Status s = transport.Start(); !s.ok()) {
    log << Priority(LogLevel::kError) << "idog " << options.module
        << ": cannot join the LCM bus: " << s.message() << "\n";
    return 1;
  }
  log << "idog " << options.module << ": on the LCM bus " << lo.url << " as " << transport.sender()
      << (options.replay ? " (replay: recorded timestamps accepted)" : "") << "\n";
  if (const Status s = app.Start(); !s.ok()) {
    log << Priority(LogLevel::kError) << "idog " << options.module
        << ": cannot start: " << s.message() << "\n";
    return 1;
  }
  try {
    io.run();
  } catch (const std::exception& e) {
    log << Priority(LogLevel::kCritical) << "idog " << options.module
        << ": fatal error: " << e.what() << "; stopping\n";
    app.Shutdown(std::string("fatal error: ") + e.what());
    return 1;
  }
  log << "idog " << options.module << ": messages received: " << transport.counters().Summary()
      << "\n";
  out << "idog " << options.module << ": ended\n";
  return 0;
}

}  // namespace idog::app
