// The LCM daemon tests' fixture (lcm_daemons_test.cpp, lcm_robot_test.cpp): a folder and a key
// per test, `idog daemon MODULE` processes with their logs, killed at the end, and waits on an
// emulator's thread. Each test runs in its own network namespace (tests/netns-run).
#pragma once

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <future>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <boost/asio.hpp>

#include "tests/app/lcm_support.hpp"
#include "tests/support/spawn.hpp"

namespace idog::app::lcmbus::test {

namespace asio = boost::asio;
using namespace std::chrono_literals;

class Daemons : public WithKey {
 protected:
  void TearDown() override {
    for (auto& [name, pid] : pids_) {
      if (pid > 0) {
        kill(pid, SIGKILL);
        waitpid(pid, nullptr, 0);
      }
    }
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string Config(const std::string& robot_port, bool autostart = true) {
    const std::string p = (dir_ / "idog.toml").string();
    // The base is an emulator on a pty, the sensors the simulator's: a bench test, said so.
    const bool sim = robot_port == "sim";
    std::ofstream(p) << "[robot]\nport = \"" << robot_port << "\"\n"
                     << (sim ? "" : "simulated_on_purpose = [\"camera\", \"lidar\"]\n")
                     << "[audio]\nsink = \"wav:" << (dir_ / "speech.wav").string()
                     << "\"\nearcons = \"" << IDOG_SOUNDS_DIR
                     << "\"\n[guide]\nautostart = " << (autostart ? "true" : "false")
                     << "\n[sim]\nscenario = \"" << IDOG_SCENARIO_DIR
                     << "/straight_offset.toml\"\n[lcm]\nurl = \"" << kUrl << "\"\nkey_file = \""
                     << key_path_ << "\"\n";
    return p;
  }
  pid_t Spawn(const std::string& name, std::vector<std::string> args, const std::string& log,
              const std::string& program = IDOG_BINARY) {
    args.insert(args.begin(), program);
    const pid_t pid = idog::testing::SpawnWithLog(args, (dir_ / log).string(), true);
    EXPECT_GT(pid, 0) << program;
    pids_[name] = pid;
    return pid;
  }
  pid_t Daemon(const std::string& module, const std::string& config,
               std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"daemon", module, "--config", config};
    args.insert(args.end(), extra.begin(), extra.end());
    return Spawn(module, args, module + ".log");
  }
  int Stop(const std::string& name, int sig = SIGTERM) {
    const pid_t pid = pids_[name];
    if (pid <= 0) return -1;
    if (sig) kill(pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    pids_[name] = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string Log(const std::string& module) {
    std::ifstream in(dir_ / (module + ".log"));
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  std::map<std::string, pid_t> pids_;
};

// Runs `f` on the emulator's thread and waits for its answer.
template <typename F>
auto OnLoop(asio::io_context& io, F f) {
  std::promise<decltype(f())> p;
  asio::post(io, [&] { p.set_value(f()); });
  return p.get_future().get();
}

template <typename F>
inline double MillisUntil(F done, std::chrono::milliseconds limit) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!done() && std::chrono::steady_clock::now() - t0 < limit) std::this_thread::sleep_for(2ms);
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace idog::app::lcmbus::test
