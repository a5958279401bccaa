// The modules of paper 3.1 (vision, laser, controller, robot) and of iDog (handle, speech, the
// live view), each talking to the others only through the bus (app/bus). `idog run` starts them
// all in one process; `idog daemon MODULE` starts one of them on the LCM bus; `idog sim` starts
// them on a virtual clock. A module's code is the same every way: what it is given is here, and
// each module has its header beside this one (app/modules/NAME_module.hpp, the view's in
// app/view).
//
// Simulation is per device, behind the interfaces of app/modules/devices.hpp: a "sim" camera
// renders, and a "sim" laser scans, the scenario's world from the pose the robot module reports
// (the truth for a simulated base, odometry for a real one), so a simulated camera and laser can
// run against a real Create or its emulator.
#pragma once

#include <utility>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <boost/asio.hpp>

#include "accessibility/guide_voice.hpp"
#include "accessibility/messages.hpp"
#include "app/bus/bus.hpp"
#include "app/bus/log_limiter.hpp"
#include "app/bus/messages.hpp"
#include "app/clock.hpp"
#include "app/config.hpp"
#include "devices/sim/scenario.hpp"
#include "nav_core/common/status.hpp"

namespace idog::app {

// What every module is given.
struct ModuleContext {
  boost::asio::io_context& io;
  Bus& bus;
  const Config& config;
  // The scenario when anything is simulated (loaded once by whoever starts the modules).
  const devices::sim::Scenario* scenario = nullptr;
  // The modules' clock: time since the start. Modules take time from here, never from the
  // system directly, so that one place decides what "now" is.
  AppClock::time_point start = AppClock::now();
  std::chrono::nanoseconds Elapsed() const {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(AppClock::now() - start);
  }
  double Now() const { return std::chrono::duration<double>(Elapsed()).count(); }
  // The bus link's counts (accepted, dropped, forged, ...) when the bus goes over LCM; unset in
  // one process.
  std::function<std::vector<std::pair<std::string, long>>()> link_counts = nullptr;
  // A line for the log, with its priority for journald (app/bus/journal.hpp).
  void Log(const std::string& module, const std::string& text,
           LogLevel level = LogLevel::kInfo) const {
    bus.Publish(msg::Event{msg::NowMicros(), module, text, level});
  }
  void Notice(const std::string& module, const std::string& text) const {
    Log(module, text, LogLevel::kNotice);
  }
  // What a person should look at: the robot stopped for it, or does less than it should.
  void Warn(const std::string& module, const std::string& text) const {
    Log(module, text, LogLevel::kWarning);
  }
  // What does not work at all (no sound).
  void Error(const std::string& module, const std::string& text) const {
    Log(module, text, LogLevel::kError);
  }
  // A device's trouble, which may come again and again while it lasts (a port that will not
  // open, a camera not there): the first line, then one every 30 s with how many were held.
  void LogDevice(const std::string& module, const std::string& text) const {
    if (auto line = device_log.Pass(Now(), module, text)) Warn(module, *line);
  }
  mutable LogLimiter device_log{};
  // Asks the speech module (here or elsewhere) to say it.
  void Say(access::Announcement a) const {
    bus.Publish(msg::Speech{msg::NowMicros(), msg::Speech::Kind::kSay, std::move(a), ""});
  }
};

class Module {
 public:
  explicit Module(ModuleContext& context) : ctx_(context) {}
  virtual ~Module() = default;
  Module(const Module&) = delete;
  Module& operator=(const Module&) = delete;

  virtual const char* name() const = 0;
  // Opens the module's devices and starts its loops; an error means nothing started.
  virtual Status Start() = 0;
  // For the shutdown path: stop whatever moves or streams, at once (synchronously).
  virtual void Stop() {}

 protected:
  ModuleContext& ctx_;
};

// The message catalogue with the caregiver's replacements (config [audio] messages).
access::MessageCatalogue Catalogue(const Config& config);

// Names accepted by `idog daemon`, in the order `idog run` starts them.
const std::vector<std::string>& ModuleNames();
// Makes the module called `name` (one of ModuleNames()).
std::unique_ptr<Module> MakeModule(const std::string& name, ModuleContext& context);
// True when `name`'s devices are simulated in this config (it then needs the scenario).
bool ModuleSimulated(const std::string& name, const Config& config);

}  // namespace idog::app
