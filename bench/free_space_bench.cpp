// The laser's free space and the way planned in it, per scan, on one core: the local grid's
// update from a whole URG-04LX scan (682 beams) and the lattice plan over it (4 m ahead, 2.5 m
// either side), in a drawn 1.6 m corridor with a side corridor's mouth and a box, the robot
// moving down it. Run: taskset -c 0 build/bench/free_space_bench
#include <cmath>
#include <numbers>
#include <vector>

#include <benchmark/benchmark.h>

#include "nav_core/guide/free_space.hpp"

namespace {

using idog::nav::Pose2d;

struct Segment {
  cv::Point2d a, b;
};

std::vector<Segment> World() {
  return {{{-2, -0.8}, {8, -0.8}}, {{-2, 0.8}, {0.6, 0.8}}, {{3.6, 0.8}, {8, 0.8}},
          {{0.6, 0.8}, {0.6, 4}},  {{3.6, 0.8}, {3.6, 4}},  {{2.45, -0.8}, {2.45, 0}},
          {{2.45, 0}, {2.95, 0}},  {{2.95, 0}, {2.95, -0.8}}};
}

std::vector<cv::Point2d> Scan(const Pose2d& pose, const std::vector<Segment>& world) {
  std::vector<cv::Point2d> returns;
  const cv::Point2d o = pose.ToWorld({0.10, 0});
  for (int k = 0; k < 682; ++k) {
    const double a = pose.yaw_rad + (k - 341) * 2 * std::numbers::pi / 1024;
    const cv::Point2d d(std::cos(a), std::sin(a));
    double best = 5.6;
    for (const Segment& s : world) {
      const cv::Point2d e = s.b - s.a, w = s.a - o;
      const double den = d.x * e.y - d.y * e.x;
      if (std::abs(den) < 1e-12) continue;
      const double t = (w.x * e.y - w.y * e.x) / den, u = (w.x * d.y - w.y * d.x) / den;
      if (t > 0.02 && u >= 0 && u <= 1) best = std::min(best, t);
    }
    if (best < 5.6) returns.push_back(pose.ToRobot(o + d * best));
  }
  return returns;
}

void BM_LocalGridAddScan(benchmark::State& state) {
  const std::vector<Segment> world = World();
  std::vector<std::vector<cv::Point2d>> scans;
  for (int k = 0; k < 20; ++k) scans.push_back(Scan({0.1 * k, 0, 0}, world));
  idog::nav::LocalGrid grid;
  int k = 0;
  for (auto _ : state) {
    grid.AddScan(0.1 * k, 0.1 * (k % 20), 0, 0, scans[static_cast<std::size_t>(k % 20)], {});
    benchmark::DoNotOptimize(grid.Clearance({1.0, 0.0}));  // The distance field, as planned.
    ++k;
  }
}
BENCHMARK(BM_LocalGridAddScan)->Unit(benchmark::kMicrosecond);

void BM_PlanInFreeSpace(benchmark::State& state) {
  const std::vector<Segment> world = World();
  idog::nav::LocalGrid grid;
  const Pose2d pose{1.0, -0.15, 0};
  for (int k = 0; k < 3; ++k) grid.AddScan(0.1 * k, pose.x_m, pose.y_m, 0, Scan(pose, world), {});
  idog::nav::PassingOptions p;
  p.user_side = 1;
  idog::nav::FreeSpaceQuery q;
  q.pose = pose;
  q.line_m = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(idog::nav::PlanInFreeSpace(grid, q, idog::nav::RobotShape{}, p,
                                                        idog::nav::FreeSpaceOptions{},
                                                        idog::nav::StoppingModel{}, 0.35));
  }
}
BENCHMARK(BM_PlanInFreeSpace)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
