// Vision (paper 3.2) as a module: frames from its FrameSource, estimate, publish.
#include <algorithm>

#include <opencv2/core/utility.hpp>

#include "app/modules/vision_module.hpp"
#include "devices/media/media.hpp"
#include "nav_core/vision/vanishing_point.hpp"
#include "nav_core/vision/vp_overlay.hpp"

namespace idog::app {
VisionModule::VisionModule(ModuleContext& context) : Module(context) {}

VisionModule::~VisionModule() { Stop(); }

Status VisionModule::Start() {
  // One core for vision: the io_context thread and speech keep the other.
  cv::setNumThreads(1);
  estimator_ = std::make_unique<nav::VanishingPointEstimator>(ctx_.config.vision);
  // The live view wants pictures for the next few seconds (it asks again every second).
  ctx_.bus.Subscribe<msg::ViewWanted>([this](const msg::ViewWanted& w) {
    const double fps = std::clamp(w.frames_per_s, 0.5, 15.0);
    picture_every_s_.store(1.0 / fps);
    pictures_until_s_.store(ctx_.Now() + 3.0);
  });
  source_ = MakeFrameSource(ctx_);
  if (Status s = source_->Start([this](const cv::Mat& frame, AppClock::time_point taken) {
        Process(frame, taken);
      });
      !s.ok()) {
    source_.reset();
    return s;
  }
  return Status::Ok();
}

void VisionModule::Stop() {
  if (source_) source_->Stop();
}

bool VisionModule::Busy() { return source_ && source_->Busy(); }

bool VisionModule::WaitIdle() { return source_ && source_->WaitIdle(); }

void VisionModule::MaybePicture(const cv::Mat& frame, const nav::VpReport& report, std::int64_t n,
                                std::int64_t t_us) {
  const double now = ctx_.Now();
  if (now >= pictures_until_s_.load() || now - last_picture_s_ < picture_every_s_.load()) return;
  last_picture_s_ = now;
  try {
    const cv::Mat overlay = nav::DrawVpOverlay(frame, report);
    msg::Frame f;
    f.t_us = t_us;
    f.frame = n;
    f.width = overlay.cols;
    f.height = overlay.rows;
    if (!media::EncodeJpeg(overlay, 70, f.jpeg)) {  // TurboJPEG: no media plugin.
      if (errors_++ % 100 == 0)
        ctx_.Warn("vision", "no picture for the view: the JPEG encoder failed");
      return;
    }
    ctx_.bus.Publish(std::move(f));
  } catch (const std::exception& e) {
    if (errors_++ % 100 == 0)
      ctx_.Warn("vision", std::string("no picture for the view: ") + e.what());
  }
}

void VisionModule::Process(const cv::Mat& frame, AppClock::time_point taken) {
  const std::int64_t t_us = msg::MicrosAt(taken);  // The frame's time, not the result's.
  const std::int64_t n = frames_++;
  const auto t0 = std::chrono::steady_clock::now();  // The work's own duration: real time.
  nav::VpReport report;
  try {
    report = estimator_->Estimate(frame, nav::ZeroClock(), keep_edges_);
  } catch (const std::exception& e) {
    // One bad frame must not end the program (and leave the base driving): it is skipped; if
    // every frame fails, no results come and the camera's deadline stops the base.
    if (errors_++ % 100 == 0)
      ctx_.Warn("vision", std::string("a frame could not be processed: ") + e.what());
    return;
  }
  msg::Vision v;
  v.t_us = t_us;
  v.frame = n;
  v.found = report.found;
  v.deviation = report.deviation;
  if (report.vp_buffered) {
    v.vp_x = report.vp_buffered->x;
    v.vp_y = report.vp_buffered->y;
  }
  v.confidence = report.confidence;
  v.why = report.reason;
  v.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ctx_.bus.Publish(std::move(v));
  if (tap_) tap_(n, t_us, frame);
  MaybePicture(frame, report, n, t_us);
  if (report_tap_) report_tap_(frame, report);
}

}  // namespace idog::app
