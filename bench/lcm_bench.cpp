// Latency from a vision result to the drive command it leads to, over LCM on one host and in
// one process (issue: distributed modules). The "vision + robot" side publishes a msg::Vision
// and waits for the msg::Drive; the "controller" side runs the guide controller's update on
// each vision result and publishes its command at once (the daemon's 10 Hz period, which adds
// 0..100 ms of waiting in both deployments, is left out so that the transport is what is
// measured). Over LCM the controller side is a forked process with its own LcmTransport: two
// signed, checked hops through the kernel's multicast loopback. Each iteration is one round;
// p50 and p99 are counters over all rounds.
//
// Multicast must stay on this host: run it in a private network namespace,
//   tests/netns-run build/bench/lcm_bench
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <vector>

#include <benchmark/benchmark.h>

#include "app/bus/bus.hpp"
#include "app/bus/messages.hpp"
#include "app/lcm/auth.hpp"
#include "app/lcm/lcm_transport.hpp"
#include "nav_core/guide/guide_controller.hpp"

namespace {

namespace asio = boost::asio;
namespace app = idog::app;
namespace msg = idog::app::msg;
using Clock = std::chrono::steady_clock;

// The controller side: on every vision result, one controller update, one drive command.
void ServeController(app::Bus& bus, idog::nav::GuideController& controller,
                     std::chrono::nanoseconds& now) {
  bus.Subscribe<msg::Vision>([&](const msg::Vision& v) {
    idog::nav::ControlInputs in;
    in.vision_deviation = v.deviation;
    in.events.command = idog::nav::UserCommand::kStart;
    now += std::chrono::milliseconds(100);
    const auto out = controller.Update(now, in);
    bus.Publish(msg::Drive{msg::NowMicros(), out.command, false});
  });
}

void Report(benchmark::State& state, std::vector<double>& us) {
  std::sort(us.begin(), us.end());
  if (us.empty()) return;
  state.counters["p50_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[us.size() * 99 / 100];
  state.counters["max_us"] = us.back();
}

// One round: publish a vision result, run the loop until the drive command is back.
template <class Setup>
void Rounds(benchmark::State& state, asio::io_context& io, app::Bus& bus, Setup) {
  bool got = false;
  bus.Subscribe<msg::Drive>([&](const msg::Drive&) { got = true; });
  std::vector<double> us;
  std::int64_t frame = 0;
  for (auto _ : state) {
    got = false;
    msg::Vision v;
    v.t_us = msg::NowMicros();
    v.frame = frame++;
    v.found = true;
    v.deviation = 120 + static_cast<int>(frame % 16);
    const auto t0 = Clock::now();
    bus.Publish(v);
    while (!got) {
      io.restart();
      io.run_one_for(std::chrono::milliseconds(200));
      if (Clock::now() - t0 > std::chrono::seconds(1)) {
        state.SkipWithError("no drive command within 1 s");
        return;
      }
    }
    const double d = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    state.SetIterationTime(d / 1e6);
    us.push_back(d);
  }
  Report(state, us);
}

void BM_VisionToDriveInOneProcess(benchmark::State& state) {
  asio::io_context io;
  app::Bus bus(io.get_executor());
  idog::nav::GuideController controller{idog::nav::ControlOptions{}};
  std::chrono::nanoseconds now{0};
  ServeController(bus, controller, now);
  Rounds(state, io, bus, 0);
}
BENCHMARK(BM_VisionToDriveInOneProcess)->UseManualTime()->Iterations(5000);

std::string KeyFile() {
  const std::string path =
      std::filesystem::temp_directory_path() / ("idog_bench_" + std::to_string(getpid()) + ".key");
  std::filesystem::remove(path);
  idog::app::lcmbus::WriteNewKey(path);
  return path;
}

void BM_VisionToDriveOverLcm(benchmark::State& state) {
  const std::string key = KeyFile();
  app::lcmbus::LcmOptions options;
  options.key_file = key;
  const pid_t child = fork();
  if (child == 0) {
    asio::io_context io;
    app::Bus bus(io.get_executor());
    options.sender_name = "controller";
    app::lcmbus::LcmTransport t(io, bus, options);
    if (!t.Start().ok()) _exit(1);
    idog::nav::GuideController controller{idog::nav::ControlOptions{}};
    std::chrono::nanoseconds now{0};
    ServeController(bus, controller, now);
    io.run();
    _exit(0);
  }
  asio::io_context io;
  app::Bus bus(io.get_executor());
  options.sender_name = "vision";
  app::lcmbus::LcmTransport t(io, bus, options);
  if (!t.Start().ok()) {
    state.SkipWithError("LCM does not start (run in tests/netns-run)");
  } else {
    // Let the child join the group first.
    const auto until = Clock::now() + std::chrono::milliseconds(300);
    while (Clock::now() < until) {
      io.restart();
      io.run_for(std::chrono::milliseconds(10));
    }
    Rounds(state, io, bus, 0);
  }
  kill(child, SIGTERM);
  waitpid(child, nullptr, 0);
  std::filesystem::remove(key);
}
BENCHMARK(BM_VisionToDriveOverLcm)->UseManualTime()->Iterations(5000);

}  // namespace

BENCHMARK_MAIN();
