// The laser's free space and the way planned in it, per scan, on one core: the local grid's
// update from a whole URG-04LX scan (682 beams) and the lattice plan over it (4 m ahead, 2.5 m
// either side), in a drawn 1.6 m corridor with a side corridor's mouth and a box, the robot
// moving down it; and the user's room beside the robot looked at in that grid. Run:
// taskset -c 0 build/bench/free_space_bench
#include <cmath>
#include <numbers>
#include <vector>

#include <benchmark/benchmark.h>

#include "nav_core/guide/free_space.hpp"
#include "nav_core/guide/turn_round.hpp"
#include "nav_core/guide/user_room.hpp"
#include "tests/nav_core/laser/laser_scenes.hpp"

namespace {

using idog::nav::Pose2d;

using idog::nav::scenes::Segment;

std::vector<Segment> World() {
  return {{{-2, -0.8}, {8, -0.8}}, {{-2, 0.8}, {0.6, 0.8}}, {{3.6, 0.8}, {8, 0.8}},
          {{0.6, 0.8}, {0.6, 4}},  {{3.6, 0.8}, {3.6, 4}},  {{2.45, -0.8}, {2.45, 0}},
          {{2.45, 0}, {2.95, 0}},  {{2.95, 0}, {2.95, -0.8}}};
}

std::vector<cv::Point2d> Scan(const Pose2d& pose, const std::vector<Segment>& world) {
  return idog::nav::scenes::ScanSegments(world, {pose.x_m, pose.y_m}, pose.yaw_rad);
}

void BM_LocalGridAddScan(benchmark::State& state) {
  const std::vector<Segment> world = World();
  std::vector<std::vector<cv::Point2d>> scans;
  for (int k = 0; k < 20; ++k) scans.push_back(Scan({0.1 * k, 0, 0}, world));
  idog::nav::LocalGrid grid;
  int k = 0;
  for (auto _ : state) {
    grid.AddScan(0.1 * k, 0.1 * (k % 20), 0, 0, scans[static_cast<std::size_t>(k % 20)], {});
    // With the distance field, as when a way is planned in it.
    if (state.range(0)) benchmark::DoNotOptimize(grid.Clearance({1.0, 0.0}));
    ++k;
  }
}
BENCHMARK(BM_LocalGridAddScan)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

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

// The user's room beside the robot along its next 0.725 m (the controller looks every period,
// along the way it steers and straight on: twice this).
void BM_UserRoomAlong(benchmark::State& state) {
  const std::vector<Segment> world = World();
  idog::nav::LocalGrid grid;
  for (int k = 0; k < 10; ++k) {
    grid.AddScan(0.1 * k, 0.1 * k, 0, 0, Scan({0.1 * k, 0, 0}, world), {});
  }
  const idog::nav::PassingOptions o;
  for (auto _ : state) {
    benchmark::DoNotOptimize(idog::nav::UserRoomAlong(grid, {0.9, 0, 0}, 0.2, 0.725, o, 0.13));
  }
}
BENCHMARK(BM_UserRoomAlong)->Unit(benchmark::kMicrosecond);

// Turning round with the user (turn_round.hpp) in the 1.6 m corridor, the grid seen both ways:
// a way round chosen (none has room there: all four looked at), and the arcs to room looked at
// (88 arcs, each with the ways round from its end): the two looks of a period while it looks.
void BM_TurnRound(benchmark::State& state) {
  const std::vector<Segment> world = World();
  idog::nav::LocalGrid grid;
  const Pose2d pose{1.0, -0.3, 0};
  grid.AddScan(0, pose.x_m, pose.y_m, 0, Scan(pose, world), {});
  grid.AddScan(0.1, pose.x_m, pose.y_m, std::numbers::pi,
               Scan({pose.x_m, pose.y_m, std::numbers::pi}, world), {});
  idog::nav::TurnRoundGeometry g;
  g.grid = &grid;
  const idog::nav::EnvelopeOptions e;
  g.shape = idog::nav::ShapeOf(e);
  g.turning_envelope_m = e.LengthM(0.15);
  g.looking_envelope_m = e.LengthM(0.2);
  g.turned_envelope_m = 1.5;
  for (auto _ : state) {
    benchmark::DoNotOptimize(idog::nav::ChooseTurnRound(g, pose, std::numbers::pi));
    if (state.range(0)) {
      benchmark::DoNotOptimize(idog::nav::ApproachToTurnRound(g, pose, std::numbers::pi, false));
    }
  }
}
BENCHMARK(BM_TurnRound)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
