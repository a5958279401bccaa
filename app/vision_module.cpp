// Vision (paper 3.2) as a module: capture or render on a worker, estimate, publish.
#include <algorithm>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "app/modules.hpp"
#include "devices/camera/camera_source.hpp"
#include "nav_core/vanishing_point.hpp"
#include "nav_core/vp_overlay.hpp"

namespace idog::app {
VisionModule::VisionModule(ModuleContext& context) : Module(context), frame_timer_(context.io) {}

VisionModule::~VisionModule() { Stop(); }

Status VisionModule::Start() {
  sim_ = ModuleSimulated("vision", ctx_.config);
  if (sim_) {
    if (!ctx_.scenario) return Status::Error("the simulated camera needs a scenario");
    devices::sim::CameraModel cam = ctx_.scenario->camera;
    cam.width = ctx_.config.camera.width;
    cam.height = ctx_.config.camera.height;
    camera_ = std::make_unique<devices::sim::SimCamera>(cam);
    pose_ = ctx_.scenario->start;
    // The simulated camera looks at the world from wherever the base says it is.
    ctx_.bus.Subscribe<msg::Base>([this](const msg::Base& b) {
      pose_ = {b.x_m, b.y_m, b.yaw_rad};
      sim_t_ = b.sim_time_s;
    });
    frame_timer_.expires_after(Seconds(1.0 / ctx_.config.camera.fps));
    FrameTick();
  }
  // The live view wants pictures for the next few seconds (it asks again every second).
  ctx_.bus.Subscribe<msg::ViewWanted>([this](const msg::ViewWanted& w) {
    const double fps = std::clamp(w.frames_per_s, 0.5, 15.0);
    picture_every_s_.store(1.0 / fps);
    pictures_until_s_.store(ctx_.Now() + 3.0);
  });
  thread_ = std::thread([this] { Loop(); });
  return Status::Ok();
}

void VisionModule::Stop() {
  frame_timer_.cancel();
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool VisionModule::Busy() {
  std::lock_guard<std::mutex> lock(mu_);
  return busy_;
}

void VisionModule::WaitIdle() {
  std::unique_lock<std::mutex> lock(mu_);
  released_ = true;
  cv_.notify_all();
  cv_.wait(lock, [this] { return !busy_ || stop_; });
  released_ = false;
}

void VisionModule::FrameTick() {
  frame_timer_.async_wait([this](const boost::system::error_code& e) {
    if (e) return;
    frame_timer_.expires_at(frame_timer_.expiry() + Seconds(1.0 / ctx_.config.camera.fps));
    // Render on the worker, from the pose known now; skip the frame while one is in hand.
    std::lock_guard<std::mutex> lock(mu_);
    if (!busy_) {
      busy_ = true;
      const devices::sim::RobotPose pose = pose_;
      const double t = sim_t_;
      const std::int64_t n = frames_;
      job_ = [this, pose, t, n] {
        return camera_->Render(ctx_.scenario->world, pose, t, static_cast<std::uint64_t>(n));
      };
      cv_.notify_one();
    }
    FrameTick();
  });
}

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
    cv::imencode(".jpg", overlay, f.jpeg, {cv::IMWRITE_JPEG_QUALITY, 70});
    ctx_.bus.Publish(std::move(f));
  } catch (const std::exception& e) {
    if (errors_++ % 100 == 0)
      ctx_.Log("vision", std::string("no picture for the view: ") + e.what());
  }
}

void VisionModule::Loop() {
  // One core for vision: the io_context thread and speech keep the other.
  cv::setNumThreads(1);
  nav::VanishingPointEstimator estimator(ctx_.config.vision);
  std::unique_ptr<devices::camera::CameraSource> camera;
  if (!sim_) {
    const auto& c = ctx_.config.camera;
    camera = std::make_unique<devices::camera::CameraSource>(devices::camera::CameraOptions{
        c.source, c.width, c.height, c.fps, true, true, std::chrono::milliseconds(500)});
    if (const Status s = camera->Open(); !s.ok()) ctx_.Log("vision", "camera: " + s.message());
  }
  while (true) {
    cv::Mat frame;
    if (sim_) {
      std::function<cv::Mat()> job;
      {
        std::unique_lock<std::mutex> lock(mu_);
        // In real time a frame goes as soon as it is rendered; in virtual time only while
        // the simulator waits for it (WaitIdle).
        const bool wait_release = AppClock::is_virtual();
        cv_.wait(lock,
                 [this, wait_release] { return stop_ || (job_ && (released_ || !wait_release)); });
        if (stop_) return;
        job = std::move(job_);
        job_ = nullptr;
      }
      frame = job();
    } else {
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (stop_) return;
      }
      const devices::camera::ReadResult r = camera->Read();
      if (!r.frame) {
        ctx_.Log("vision", "camera: " + r.error);
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait_for(lock, std::chrono::milliseconds(100), [this] { return stop_; });
        continue;
      }
      frame = r.frame->image;
    }
    const std::int64_t t_us = msg::NowMicros();
    const std::int64_t n = frames_;
    const auto t0 = std::chrono::steady_clock::now();
    nav::VpReport report;
    try {
      report = estimator.Estimate(frame, nav::ZeroClock(), keep_edges_);
    } catch (const std::exception& e) {
      // One bad frame must not end the program (and leave the base driving): it is skipped;
      // if every frame fails, no results come and the camera's deadline stops the base.
      if (errors_++ % 100 == 0)
        ctx_.Log("vision", std::string("a frame could not be processed: ") + e.what());
      {
        std::lock_guard<std::mutex> lock(mu_);
        ++frames_;
        busy_ = false;
      }
      cv_.notify_all();
      continue;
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
    {
      std::lock_guard<std::mutex> lock(mu_);
      ++frames_;
      busy_ = false;
    }
    cv_.notify_all();
  }
}

}  // namespace idog::app
