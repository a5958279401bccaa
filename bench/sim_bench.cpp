// Speed of the simulator's sensors: one 640x480 camera frame and one URG-04LX scan, in the
// shipped scenarios (a corridor with doors, a cluttered corridor, a sidewalk) and in a
// floor-plan world (the Intel lab map from ../shared/data/maps).
//   build/bench/sim_bench
#include <benchmark/benchmark.h>

#include <string>

#include <opencv2/core/utility.hpp>

#include "bench/shipped_scenario.hpp"
#include "devices/sim/scenario.hpp"
#include "devices/sim/sim_camera.hpp"
#include "devices/sim/sim_lidar.hpp"

namespace {

namespace sim = idog::devices::sim;

void BM_CameraFrame(benchmark::State& state, const std::string& name) {
  const sim::Scenario sc = idog::bench::ShippedScenario(name);
  const sim::SimCamera cam(sc.camera);
  std::uint64_t n = 0;
  for (auto _ : state) {
    // Walk down the world so that what is in view changes.
    sim::RobotPose p = sc.start;
    p.x_m += 0.05 * static_cast<double>(n % 200);
    const cv::Mat f = cam.Render(sc.world, p, 0.1 * static_cast<double>(n % 200), n);
    benchmark::DoNotOptimize(f.data);
    ++n;
  }
}
BENCHMARK_CAPTURE(BM_CameraFrame, straight_offset, std::string("straight_offset"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CameraFrame, cluttered_corridor, std::string("cluttered_corridor"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CameraFrame, sidewalk, std::string("sidewalk"))->Unit(benchmark::kMillisecond);
// A floor plan: down the Intel lab's north corridor (the map is read from ../shared/data/maps).
BENCHMARK_CAPTURE(BM_CameraFrame, intel_corridor, std::string("intel_corridor"))
    ->Unit(benchmark::kMillisecond);

void BM_LaserScan(benchmark::State& state, const std::string& name) {
  const sim::Scenario sc = idog::bench::ShippedScenario(name);
  sim::SimLidar lidar(sim::LidarModel{});
  std::uint64_t n = 0;
  for (auto _ : state) {
    sim::RobotPose p = sc.start;
    p.x_m += 0.05 * static_cast<double>(n % 200);
    const auto s = lidar.Scan(sc.world, p, 0.1 * static_cast<double>(n % 200));
    benchmark::DoNotOptimize(s.ranges_mm.data());
    ++n;
  }
}
BENCHMARK_CAPTURE(BM_LaserScan, straight_offset, std::string("straight_offset"))
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_LaserScan, cluttered_corridor, std::string("cluttered_corridor"))
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_LaserScan, intel_corridor, std::string("intel_corridor"))
    ->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // One core, as the simulator's figures are given (issue 13).
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
