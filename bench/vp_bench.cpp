// Speed of the vanishing-point estimator on 640x480 frames, one thread: each stage alone and
// the whole estimator, for both presets, on a drawn corridor and (when the data is there) a
// real York Urban photograph.
//   build/bench/vp_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/allocator_tuning.hpp"
#include "devices/sim/synthetic_corridor.hpp"
#include "nav_core/vision/edge_segments.hpp"
#include "nav_core/vision/vanishing_point.hpp"
#include "nav_core/vision/vp_stages.hpp"

namespace {

using namespace idog::nav;

const cv::Mat& Frame(int which) {
  static const cv::Mat corridor = [] {
    idog::devices::sim::SyntheticCorridorOptions o;
    o.vp = {340, 235};
    o.clutter_lines = 8;
    return idog::devices::sim::DrawSyntheticCorridor(o);
  }();
  static const cv::Mat real = [] {
    cv::Mat m = cv::imread(IDOG_SHARED_DIR "/data/vp/york_urban/P1080074.jpg");
    return m.empty() ? corridor : m;
  }();
  return which == 0 ? corridor : real;
}

cv::Mat Gray(int which) {
  std::string e;
  return ToGray8(Frame(which), &e);
}

void SetLabel(benchmark::State& state) {
  state.SetLabel(state.range(0) == 0 ? "corridor" : "york");
}

void BM_Preprocess(benchmark::State& state, VpOptions o) {
  const cv::Mat gray = Gray(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(Preprocess(gray, o).data);
  SetLabel(state);
}

void BM_Canny(benchmark::State& state, VpOptions o) {
  const cv::Mat pre = Preprocess(Gray(static_cast<int>(state.range(0))), o);
  const CannyThresholds t = AdaptiveCannyThresholds(pre, o);
  cv::Mat edges;
  for (auto _ : state) cv::Canny(pre, edges, t.low, t.high);
  SetLabel(state);
}

void BM_Hough(benchmark::State& state) {
  const VpOptions o = VpOptions::Paper();
  const cv::Mat pre = Preprocess(Gray(static_cast<int>(state.range(0))), o);
  const CannyThresholds t = AdaptiveCannyThresholds(pre, o);
  cv::Mat edges;
  cv::Canny(pre, edges, t.low, t.high);
  for (auto _ : state) benchmark::DoNotOptimize(HoughLinesStrongestFirst(edges, o, o.max_lines));
  SetLabel(state);
}

void BM_EdgeSegments(benchmark::State& state) {
  const VpOptions o = VpOptions::Robust();
  const cv::Mat pre = Preprocess(Gray(static_cast<int>(state.range(0))), o);
  const CannyThresholds t = AdaptiveCannyThresholds(pre, o);
  EdgeSegmentOptions so;
  so.canny_low = t.low;
  so.canny_high = t.high;
  for (auto _ : state) benchmark::DoNotOptimize(DetectEdgeSegments(pre, so));
  SetLabel(state);
}

// Steps 5 and 7 of the paper pipeline on the lines of a real frame.
void BM_RansacAndLeastSquares(benchmark::State& state) {
  const VpOptions o = VpOptions::Paper();
  const cv::Mat pre = Preprocess(Gray(static_cast<int>(state.range(0))), o);
  const CannyThresholds t = AdaptiveCannyThresholds(pre, o);
  cv::Mat edges;
  cv::Canny(pre, edges, t.low, t.high);
  std::vector<ImageLine> lines = HoughLinesStrongestFirst(edges, o, o.max_lines);
  RejectByAngle(lines, o);
  std::vector<int> kept;
  for (int i = 0; i < static_cast<int>(lines.size()); ++i) {
    if (lines[i].use == LineUse::kKept) kept.push_back(i);
  }
  const cv::Rect2d region = CandidateRegion(pre.size(), o);
  for (auto _ : state) {
    const PairRansacResult r = PairRansac(lines, kept, region, o);
    std::vector<ImageLine> in;
    if (r.vp) {
      for (int i : kept) {
        if (IsInlier(lines[i], *r.vp, o.sigma_px)) in.push_back(lines[i]);
      }
    }
    benchmark::DoNotOptimize(LeastSquaresVp(in));
  }
  SetLabel(state);
}

void BM_Estimator(benchmark::State& state, VpOptions o) {
  const cv::Mat& frame = Frame(static_cast<int>(state.range(0)));
  VanishingPointEstimator est(o);
  VpReport r;
  for (auto _ : state) {
    r = est.Estimate(frame);
    benchmark::DoNotOptimize(r.found);
  }
  state.counters["lines"] = r.lines_kept;
  state.counters["candidates"] = r.iterations;
  SetLabel(state);
}

BENCHMARK_CAPTURE(BM_Preprocess, paper, VpOptions::Paper())
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Preprocess, robust, VpOptions::Robust())
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Canny, paper, VpOptions::Paper())
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Hough)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RansacAndLeastSquares)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EdgeSegments)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Estimator, paper, VpOptions::Paper())
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Estimator, robust, VpOptions::Robust())
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);
// The same frame over and over is a stream standing still: Robust() searches near the last
// point (issue 14's temporal reuse) in ten frames of eleven; these search everything each time.
VpOptions RobustUntracked() {
  VpOptions o = VpOptions::Robust();
  o.track_radius_px = 0;
  return o;
}
BENCHMARK_CAPTURE(BM_Estimator, robust_untracked, RobustUntracked())
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // Single thread, as the issue asks: OpenCV would use both cores.
  idog::app::TuneAllocatorForFrames();  // As the idog program runs.
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
