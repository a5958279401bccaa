// Monte Carlo localization per scan, on one core, on a real building: the Intel lab's floor
// plan and its SLAM-corrected log (../shared/data), the returns within the URG-04LX's 5.6 m,
// odometry with a Create's errors. Each benchmark iteration walks the whole log (910 scans,
// 500 m); the counters give each scan's cost: median and 99th percentile (milliseconds), and
// the share of scans weighed (the rest only move the estimate on). Tracking is from a known
// start (500 particles, KLD-sampling); the start anywhere's first scan places 20000 particles
// over the whole plan where it fits (the cost a global start and a loss pay once).
// Run: taskset -c 0 build/bench/localize_bench
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "devices/sim/occupancy_map.hpp"
#include "nav_core/localize/monte_carlo_localizer.hpp"
#include "nav_core/route/route_planner.hpp"
#include "tests/support/carmen_log.hpp"

namespace {

using idog::nav::Pose2d;

struct Log {
  std::shared_ptr<const idog::nav::FloorPlan> plan;
  std::vector<Pose2d> odometry;
  std::vector<std::vector<cv::Point2d>> returns;
  Pose2d start;
};

const Log& IntelLog() {
  static const Log log = [] {
    Log l;
    const auto load = idog::devices::sim::LoadOccupancyMap(std::string(IDOG_SHARED_DIR) +
                                                           "/data/maps/intel.yaml");
    if (!load.map) return l;
    l.plan = std::make_shared<idog::nav::FloorPlan>(load.free_mask, load.occupied_mask,
                                                    load.resolution_m, load.origin_m);
    const auto scans = idog::testing::LoadAllCarmenScans(
        std::string(IDOG_SHARED_DIR) + "/data/lidar/intel-lab/intel-corrected.log");
    std::mt19937_64 rng(1);
    std::normal_distribution<double> unit(0, 1);
    Pose2d odo{};
    for (std::size_t k = 0; k < scans.size(); ++k) {
      const Pose2d truth{scans[k].x_m, scans[k].y_m, scans[k].theta_rad};
      if (k == 0) {
        l.start = truth;
      } else {
        const Pose2d prev{scans[k - 1].x_m, scans[k - 1].y_m, scans[k - 1].theta_rad};
        const cv::Point2d d = prev.VectorToRobot({truth.x_m - prev.x_m, truth.y_m - prev.y_m});
        const double dyaw = idog::nav::WrapAngle(truth.yaw_rad - prev.yaw_rad);
        const double slip = std::max(0.005, 0.02 * std::hypot(d.x, d.y));
        const cv::Point2d step =
            odo.ToWorld({1.03 * d.x + slip * unit(rng), 1.03 * d.y + slip * unit(rng)});
        odo = {step.x, step.y, idog::nav::WrapAngle(odo.yaw_rad + 0.98 * dyaw + 0.017 * unit(rng))};
      }
      l.odometry.push_back(odo);
      l.returns.push_back(scans[k].Points(5.6));
    }
    return l;
  }();
  return log;
}

void Percentiles(benchmark::State& state, std::vector<double>& ms, int weighed, int scans) {
  std::sort(ms.begin(), ms.end());
  if (ms.empty()) return;
  state.counters["median_ms"] = ms[ms.size() / 2];
  state.counters["p99_ms"] = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
  state.counters["max_ms"] = ms.back();
  state.counters["weighed_share"] = static_cast<double>(weighed) / std::max(scans, 1);
}

void BM_LocalizeTracking(benchmark::State& state) {
  const Log& log = IntelLog();
  if (!log.plan) {
    state.SkipWithError("no floor plan in ../shared/data/maps");
    return;
  }
  std::vector<double> ms;
  int weighed = 0, scans = 0;
  for (auto _ : state) {
    idog::nav::MonteCarloLocalizer mcl(log.plan, {});
    mcl.StartAt(log.start, 0.1, 0.05);
    for (std::size_t k = 0; k < log.odometry.size(); ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = mcl.Update(log.odometry[k], log.returns[k]);
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      weighed += r.weighed ? 1 : 0;
      ++scans;
      benchmark::DoNotOptimize(r);
    }
  }
  Percentiles(state, ms, weighed, scans);
}
BENCHMARK(BM_LocalizeTracking)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_LocalizeStartAnywhereFirstScan(benchmark::State& state) {
  const Log& log = IntelLog();
  if (!log.plan) {
    state.SkipWithError("no floor plan in ../shared/data/maps");
    return;
  }
  std::size_t k = 0;
  for (auto _ : state) {
    idog::nav::MonteCarloLocalizer mcl(log.plan, {});
    mcl.StartAnywhere();
    benchmark::DoNotOptimize(mcl.Update(log.odometry[k], log.returns[k]));
    k = (k + 97) % log.odometry.size();
  }
}
BENCHMARK(BM_LocalizeStartAnywhereFirstScan)->Unit(benchmark::kMillisecond);

void BM_LocalizeStartAnywhereFirst40m(benchmark::State& state) {
  // The scans after a start anywhere: 20000 particles at first, fewer as the belief settles.
  const Log& log = IntelLog();
  if (!log.plan) {
    state.SkipWithError("no floor plan in ../shared/data/maps");
    return;
  }
  std::vector<double> ms;
  int weighed = 0, scans = 0;
  for (auto _ : state) {
    idog::nav::MonteCarloLocalizer mcl(log.plan, {});
    mcl.StartAnywhere();
    for (std::size_t k = 0; k < 75; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = mcl.Update(log.odometry[k], log.returns[k]);
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      weighed += r.weighed ? 1 : 0;
      ++scans;
    }
  }
  Percentiles(state, ms, weighed, scans);
}
BENCHMARK(BM_LocalizeStartAnywhereFirst40m)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_RouteAcrossTheIntelLab(benchmark::State& state) {
  // The way from the north corridor's west end to the east corridor's south end (30 m, one
  // turn), A* over the plan's 1.1 million cells; and the planner's making (its distance field).
  const Log& log = IntelLog();
  if (!log.plan) {
    state.SkipWithError("no floor plan in ../shared/data/maps");
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const idog::nav::RoutePlanner planner(log.plan, {});
  state.counters["planner_made_ms"] =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  for (auto _ : state) benchmark::DoNotOptimize(planner.Plan({-7.0, -0.3}, {13.0, -12.0}));
}
BENCHMARK(BM_RouteAcrossTheIntelLab)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
