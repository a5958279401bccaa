// `idog run` and `idog daemon`: modules (app/modules/module.hpp) on one Boost.Asio io_context thread
// with one bus (DESIGN.md, "Run time"). Device I/O, timers, the control period and the guide
// state machine run on that thread and need no locks; vision and speech run on their workers
// and post back through the bus. `idog run` starts every module in this process; a daemon
// starts one and carries the bus over LCM. Every exit path stops the base.
#pragma once

#include <utility>

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <boost/asio.hpp>

#include "app/bus/bus.hpp"
#include "app/bus/messages.hpp"
#include "app/config.hpp"
#include "app/modules/module.hpp"
#include "app/bus/recorder.hpp"
#include "app/commands/vp_command.hpp"
#include "devices/sim/scenario.hpp"

namespace idog::app {

struct RunOptions {
  std::optional<double> duration_s;  // Stop after this long; none = until a signal.
  // Keep the session in a new folder under this one; "" = under [record] dir when
  // `record_from_config` (app/bus/recorder.hpp), else do not record.
  std::string record_dir;
  bool record_from_config = true;
  std::vector<std::string> modules;  // Which modules run here; empty = all of them.
  std::string log_tag = "idog";      // Each log line starts with this.
};

class GuideApp {
 public:
  GuideApp(boost::asio::io_context& io, Config config, RunOptions options, std::ostream& log);
  ~GuideApp();

  // Sets everything up and starts the loops; an error (e.g. a missing scenario) means nothing
  // started and the base never moved.
  Status Start();
  // Stops the base, says why, and ends the loop once speech has finished (at most 3 s).
  void Shutdown(const std::string& why);
  Bus& bus() { return bus_; }
  // The bus link's counts for the live view (a daemon's LCM transport); before Start().
  void set_link_counts(std::function<std::vector<std::pair<std::string, long>>()> f) {
    context_.link_counts = std::move(f);
  }
  nav::GuideState state() const { return status_.state; }

 private:
  void Log(const std::string& line, LogLevel level = LogLevel::kInfo);
  Module* Find(const std::string& name);

  boost::asio::io_context& io_;
  Config config_;
  RunOptions options_;
  std::ostream& log_;
  Bus bus_;
  std::optional<devices::sim::Scenario> scenario_;
  ModuleContext context_;
  std::vector<std::unique_ptr<Module>> modules_;
  std::unique_ptr<Recorder> recorder_;
  Timer duration_timer_, exit_timer_;
  boost::asio::signal_set signals_;
  msg::Status status_;
  msg::Base base_;
  bool shutting_down_ = false;
};

// Loads the config (exit 2 when invalid, before anything opens) and runs until a signal or the
// duration; the exit status.
int RunGuide(const std::string& config_path, const RunOptions& options, std::ostream& out,
             std::ostream& log);

struct DaemonOptions {
  std::string module;
  std::optional<double> duration_s;
  bool replay = false;  // Accept a recorded session (lcm-logplayer); never with a robot.
};
struct BaseStopArgs {
  std::string port;         // "" = the config's [robot] port.
  std::string config_path;  // "" = none: --port is needed.
  std::string module;       // "" or "robot": stop; another module does not drive the base.
  std::string mode;         // "passive", "safe", or "" = the config's stop_mode (passive).
};
// `idog base-stop`: the stop sequence to the base's port, from outside (ExecStopPost=).
int RunBaseStop(const BaseStopArgs& args, std::ostream& out, std::ostream& log);

// `idog keygen FILE [--owner USER[:GROUP]]`: a new key, readable only by its owner (mode
// 0600); with an owner, given to that user (and group: else the user's own), so that the
// service's user can read a key root made. A key that cannot be given is not left behind.
Status MakeKeyFile(const std::string& path, const std::string& owner = {});
// `idog daemon MODULE`: one module in this process, the others reached over LCM.
int RunDaemon(const std::string& config_path, const DaemonOptions& options, std::ostream& out,
              std::ostream& log);

}  // namespace idog::app
