// The vision module (paper 3.2).
#pragma once

#include <utility>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>

#include <opencv2/core/mat.hpp>

#include "app/modules/devices.hpp"
#include "app/modules/module.hpp"
#include "nav_core/vision/vanishing_point.hpp"

namespace idog::app {

// Vision (paper 3.2): frames from the FrameSource (a camera, or the simulated world rendered),
// one at a time on the source's thread (a frame due while the last is still being processed is
// skipped), the VP estimator, and a msg::Vision per frame.
class VisionModule : public Module {
 public:
  using FrameTap = std::function<void(std::int64_t frame, std::int64_t t_us, const cv::Mat&)>;
  explicit VisionModule(ModuleContext& context);
  ~VisionModule() override;
  const char* name() const override { return "vision"; }
  Status Start() override;
  void Stop() override;
  // Called on the vision thread with every frame processed (the recorder).
  void SetFrameTap(FrameTap tap) { tap_ = std::move(tap); }
  // Called on the vision thread with every frame and its report (the simulator's --video);
  // `keep_edges` asks the estimator for the edge image the overlay draws. Set before Start().
  using ReportTap = std::function<void(const cv::Mat&, const nav::VpReport&)>;
  void SetReportTap(ReportTap tap, bool keep_edges) {
    report_tap_ = std::move(tap);
    keep_edges_ = keep_edges;
  }
  // A frame is being made or processed (virtual time waits for it: the simulator is
  // deterministic only if each frame is done before the clock moves on).
  bool Busy();
  // Waits until no frame is in hand. In virtual time a frame is rendered and processed only
  // here, while the io_context's thread waits: its result is then posted at the same point of
  // every run, never in the middle of a poll (where it would land before or after other
  // handlers as the machine's load decides, and the same scenario would not run the same).
  // True when a frame was in hand.
  bool WaitIdle();

 private:
  // On the source's thread: estimate, publish, and hand the frame to the taps.
  void Process(const cv::Mat& frame, AppClock::time_point taken);
  // A picture with the overlay for the live view, when one is wanted and due (vision thread).
  void MaybePicture(const cv::Mat& frame, const nav::VpReport& report, std::int64_t n,
                    std::int64_t t_us);
  std::atomic<double> pictures_until_s_{-1e9};
  std::atomic<double> picture_every_s_{0.25};
  double last_picture_s_ = -1e9;  // Vision thread only.

  std::unique_ptr<FrameSource> source_;
  std::unique_ptr<nav::VanishingPointEstimator> estimator_;  // Vision thread only.
  std::int64_t frames_ = 0;                                  // Vision thread only.
  long errors_ = 0;                                          // Vision thread only.
  FrameTap tap_;
  ReportTap report_tap_;
  bool keep_edges_ = false;
};

}  // namespace idog::app
