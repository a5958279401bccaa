// The vanishing-point estimator's speed and accuracy over every York Urban photograph, for the
// paper's plain pipeline, the program's default (its segments found at 400 wide, issue 14) and
// the default with them found at full width, measured in one process on one thread so that their
// ratios come from one run:
//   taskset -c 1 build/bench/vp_york [--repeat N] [--csv] [--only paper|robust] [YORK_URBAN_DIR]
// (--only runs one method and prints nothing: for a profiler.)
// For each method: per stage, the median and 90th percentile over the images of each image's
// median time over N runs (the first run of each image is a warm-up and not counted); the
// share of forward-in-image vanishing points within 2 and 5 degrees and the median error.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "app/allocator_tuning.hpp"
#include "nav_core/vision/vanishing_point.hpp"
#include "tests/support/york_urban.hpp"

namespace {

using idog::nav::VpOptions;
using idog::nav::VpStageTimes;

using idog::testing::PercentWithin;
using idog::testing::Quantile;

struct Stage {
  const char* name;
  double VpStageTimes::*field;
};
constexpr Stage kStages[] = {{"preprocess", &VpStageTimes::preprocess_ms},
                             {"edges", &VpStageTimes::edges_ms},
                             {"lines", &VpStageTimes::lines_ms},
                             {"filter", &VpStageTimes::filter_ms},
                             {"consensus", &VpStageTimes::consensus_ms},
                             {"refine", &VpStageTimes::refine_ms},
                             {"total", &VpStageTimes::total_ms}};
constexpr int kStageCount = static_cast<int>(sizeof(kStages) / sizeof(kStages[0]));

struct MethodResult {
  std::string name;
  std::vector<double> per_image[kStageCount];  // Each image's median over the runs.
  std::vector<double> errors;                  // Forward-in-image images only, degrees.
};

MethodResult Measure(const char* name, const VpOptions& preset,
                     const std::vector<idog::testing::YorkUrbanImage>& images,
                     const std::vector<cv::Mat>& frames, int repeat) {
  MethodResult result;
  result.name = name;
  const idog::nav::StageClock clock = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::steady_clock::now().time_since_epoch());
  };
  // One estimator, as a camera stream has (the York photographs share one camera), so its
  // buffers are the stream's; reset before each run, so that each photograph is a first frame
  // with no history to use.
  VpOptions o = preset;
  o.principal_point_px = images.front().principal_point;
  idog::nav::VanishingPointEstimator estimator(o);
  for (std::size_t i = 0; i < images.size(); ++i) {
    std::vector<double> runs[kStageCount];
    idog::nav::VpReport report;
    for (int r = 0; r <= repeat; ++r) {
      estimator.Reset();
      report = estimator.Estimate(frames[i], clock);
      if (r == 0) continue;
      for (int s = 0; s < kStageCount; ++s) runs[s].push_back(report.times.*kStages[s].field);
    }
    for (int s = 0; s < kStageCount; ++s) result.per_image[s].push_back(Quantile(runs[s], 0.5));
    if (images[i].forward_in_image) {
      result.errors.push_back(idog::testing::ForwardErrorDeg(images[i], report.vp_least_squares));
    }
  }
  return result;
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  idog::app::TuneAllocatorForFrames();
  std::string dir = IDOG_SHARED_DIR "/data/vp/york_urban";
  int repeat = 5;
  bool csv = false;
  std::string only;  // --only paper|robust, for profiling one of them.
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--only") && i + 1 < argc) {
      only = argv[++i];
    } else if (!std::strcmp(argv[i], "--csv")) {
      csv = true;
    } else if (argv[i][0] == '-') {
      std::fprintf(stderr, "usage: vp_york [--repeat N] [--csv] [YORK_URBAN_DIR]\n");
      return 2;
    } else {
      dir = argv[i];
    }
  }
  std::string error;
  const auto images = idog::testing::LoadYorkUrban(dir, &error);
  if (images.empty()) {
    std::fprintf(stderr, "vp_york: %s\n", error.c_str());
    return 1;
  }
  std::vector<cv::Mat> frames;
  for (const auto& im : images) {
    if (im.principal_point != images.front().principal_point) {
      std::fprintf(stderr, "vp_york: %s has another camera's intrinsics\n", im.name.c_str());
      return 1;
    }
    frames.push_back(cv::imread(im.path));
    if (frames.back().empty()) {
      std::fprintf(stderr, "vp_york: cannot read %s\n", im.path.c_str());
      return 1;
    }
  }
  if (!only.empty()) {
    const auto m = idog::nav::ParseVpMethod(only);
    if (!m) {
      std::fprintf(stderr, "vp_york: --only paper or robust\n");
      return 2;
    }
    Measure(only.c_str(),
            *m == idog::nav::VpMethod::kPaper ? VpOptions::Paper() : VpOptions::Robust(), images,
            frames, repeat);
    return 0;
  }
  // The robust method as it ships (segments found on the frame shrunk to 400 wide and refined
  // at full resolution, issue 14) and with them found at full width, in the same run.
  VpOptions full = VpOptions::Robust();
  full.segment_detection_width_px = 0;
  const MethodResult results[] = {Measure("paper", VpOptions::Paper(), images, frames, repeat),
                                  Measure("robust", VpOptions::Robust(), images, frames, repeat),
                                  Measure("robust-full", full, images, frames, repeat)};

  if (csv) std::printf("method,stage,median_ms,p90_ms\n");
  for (const MethodResult& m : results) {
    if (!csv) {
      std::printf("%s: %zu images x %d runs, %zu with the forward VP in the frame\n",
                  m.name.c_str(), images.size(), repeat, m.errors.size());
    }
    for (int s = 0; s < kStageCount; ++s) {
      const double med = Quantile(m.per_image[s], 0.5), p90 = Quantile(m.per_image[s], 0.9);
      if (csv) {
        std::printf("%s,%s,%.4f,%.4f\n", m.name.c_str(), kStages[s].name, med, p90);
      } else {
        std::printf("  %-10s median %7.3f ms   p90 %7.3f ms\n", kStages[s].name, med, p90);
      }
    }
    if (!csv) {
      std::printf("  accuracy   within 2 deg %.1f%%, within 5 deg %.1f%%, median %.2f deg\n",
                  PercentWithin(m.errors, 2.0), PercentWithin(m.errors, 5.0),
                  Quantile(m.errors, 0.5));
    }
  }
  const double paper = Quantile(results[0].per_image[kStageCount - 1], 0.5);
  for (int k = 1; k < 3; ++k) {
    const double other = Quantile(results[k].per_image[kStageCount - 1], 0.5);
    std::printf(csv ? "ratio_%s,total,%.3f,\n" : "paper / %s, median total: %.2f\n",
                results[k].name.c_str(), other > 0 ? paper / other : 0.0);
  }
  return 0;
}
