// The guide's cost per control period (the way past with the user's room, the people tracker,
// walls, openings, the state machine): GuideController::Update on the simulated URG-04LX's
// scans down shipped scenarios with things in the way, the robot walked along its route at
// 0.35 m/s, one scan a period. The target is under 2 ms a period on one core (issue 42).
//   build/bench/guide_bench
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "bench/shipped_scenario.hpp"
#include "devices/sim/scenario.hpp"
#include "devices/sim/sim_lidar.hpp"
#include "nav_core/guide/guide_controller.hpp"
#include "nav_core/laser/scan_filters.hpp"

namespace {

namespace sim = idog::devices::sim;
namespace nav = idog::nav;

// One period: a scan where the robot is (walked straight on from the start, 3.5 cm a period,
// back to the start every 300 periods), and the controller's update.
void BM_GuidePeriod(benchmark::State& state, const std::string& name) {
  const sim::Scenario sc = idog::bench::ShippedScenario(name);
  sim::SimLidar lidar(sim::LidarModel{});
  // Scans made first: the cost measured is the controller's alone.
  std::vector<std::vector<cv::Point2d>> scans;
  std::vector<sim::RobotPose> poses;
  for (int k = 0; k < 300; ++k) {
    sim::RobotPose p = sc.start;
    p.x_m += 0.035 * k * std::cos(sc.start.yaw_rad);
    p.y_m += 0.035 * k * std::sin(sc.start.yaw_rad);
    const nav::LaserScan raw = lidar.Scan(sc.world, p, 0.1 * k);
    scans.push_back(nav::ScanToPoints(nav::MovingMedian(raw, 3), lidar.model().mount));
    poses.push_back(p);
  }
  nav::GuideController c(nav::ControlOptions{});
  std::uint64_t n = 0;
  std::vector<double> took_us;  // Each period's, for the median and the 99th percentile.
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t k = n % scans.size();
    nav::ControlInputs in;
    in.points_in_robot_frame = scans[k];
    in.vision_deviation = 128;
    in.odometry_yaw_rad = poses[k].yaw_rad;
    in.odometry_xy_m = cv::Point2d(poses[k].x_m, poses[k].y_m);
    in.scan_count = n + 1;
    if (n == 0) in.events.command = nav::UserCommand::kStart;
    const nav::ControlOutput out =
        c.Update(std::chrono::milliseconds(100 * static_cast<std::int64_t>(n)), in);
    benchmark::DoNotOptimize(out.command);
    took_us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    ++n;
  }
  std::sort(took_us.begin(), took_us.end());
  if (!took_us.empty()) {
    state.counters["median_us"] = took_us[took_us.size() / 2];
    const double last = static_cast<double>(took_us.size() - 1);
    state.counters["p99_us"] = took_us[static_cast<std::size_t>(0.99 * last)];
  }
}

BENCHMARK_CAPTURE(BM_GuidePeriod, cluttered_corridor, std::string("cluttered_corridor"))
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_GuidePeriod, slalom, std::string("slalom"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_GuidePeriod, box_in_middle, std::string("box_in_middle"))
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_GuidePeriod, intel_loop_people, std::string("intel_loop_people"))
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
