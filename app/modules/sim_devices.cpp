// The simulated devices behind the modules' interfaces (app/modules/devices.hpp): the
// scenario's world rendered by the simulated camera, scanned by the simulated URG-04LX and
// driven by the simulated base, each paced by a timer on the app's clock. The camera and the
// laser look from where the base truly is (msg::Base's world pose, from a simulated base), or
// where it says it is (its odometry, from a real Create or its emulator).
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <random>
#include <thread>

#include "app/modules/devices.hpp"
#include "devices/sim/sim_base.hpp"
#include "devices/sim/sim_camera.hpp"
#include "devices/sim/sim_lidar.hpp"

namespace idog::app {

devices::sim::RobotPose WorldPoseOf(const devices::sim::Scenario& s, const msg::Base& b) {
  if (b.world_known) return {b.world_x_m, b.world_y_m, b.world_yaw_rad};
  return devices::sim::WorldPose(s, {b.x_m, b.y_m, b.yaw_rad});
}

namespace {

// Renders a frame at each camera period, on its own thread, from the pose known at the tick.
class RenderedFrames : public FrameSource {
 public:
  explicit RenderedFrames(ModuleContext& context) : ctx_(context), timer_(context.io) {}
  ~RenderedFrames() override { RenderedFrames::Stop(); }

  Status Start(Handler on_frame) override {
    if (!ctx_.scenario) return Status::Error("the simulated camera needs a scenario");
    on_frame_ = std::move(on_frame);
    devices::sim::CameraModel cam = ctx_.scenario->camera;
    cam.width = ctx_.config.camera.width;
    cam.height = ctx_.config.camera.height;
    camera_ = std::make_unique<devices::sim::SimCamera>(cam);
    pose_ = ctx_.scenario->start;
    ctx_.bus.Subscribe<msg::Base>([this](const msg::Base& b) {
      pose_ = WorldPoseOf(*ctx_.scenario, b);
      t_ = b.sim_time_s;
    });
    timer_.expires_after(Seconds(1.0 / ctx_.config.camera.fps));
    Tick();
    thread_ = std::thread([this] { Loop(); });
    return Status::Ok();
  }
  void Stop() override {
    timer_.cancel();
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  bool Busy() override {
    std::lock_guard<std::mutex> lock(mu_);
    return busy_;
  }
  bool WaitIdle() override {
    std::unique_lock<std::mutex> lock(mu_);
    if (!busy_) return false;
    released_ = true;
    cv_.notify_all();
    cv_.wait(lock, [this] { return !busy_ || stop_; });
    released_ = false;
    return true;
  }

 private:
  void Tick() {
    timer_.async_wait([this](const boost::system::error_code& e) {
      if (e) return;
      timer_.expires_at(timer_.expiry() + Seconds(1.0 / ctx_.config.camera.fps));
      // Render on the thread, from the pose known now; skip the frame while one is in hand.
      std::lock_guard<std::mutex> lock(mu_);
      if (!busy_) {
        busy_ = true;
        const devices::sim::RobotPose pose = pose_;
        const double t = t_;
        const auto n = static_cast<std::uint64_t>(frames_++);
        taken_ = AppClock::now();
        job_ = [this, pose, t, n] { return camera_->Render(ctx_.scenario->world, pose, t, n); };
        cv_.notify_one();
      }
      Tick();
    });
  }
  void Loop() {
    while (true) {
      std::function<cv::Mat()> job;
      AppClock::time_point taken;
      {
        std::unique_lock<std::mutex> lock(mu_);
        // In real time a frame goes as soon as it is rendered; in virtual time only while the
        // simulator waits for it (WaitIdle).
        const bool wait_release = AppClock::is_virtual();
        cv_.wait(lock,
                 [this, wait_release] { return stop_ || (job_ && (released_ || !wait_release)); });
        if (stop_) return;
        job = std::move(job_);
        job_ = nullptr;
        taken = taken_;
      }
      on_frame_(job(), taken);
      {
        std::lock_guard<std::mutex> lock(mu_);
        busy_ = false;
      }
      cv_.notify_all();
    }
  }

  ModuleContext& ctx_;
  Handler on_frame_;
  std::unique_ptr<devices::sim::SimCamera> camera_;
  devices::sim::RobotPose pose_;
  double t_ = 0;
  Timer timer_;
  std::thread thread_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::function<cv::Mat()> job_;
  AppClock::time_point taken_;  // When job_'s frame is for.
  std::int64_t frames_ = 0;
  bool stop_ = false, busy_ = false;
  bool released_ = false;  // Virtual time: the job may run (WaitIdle is waiting for it).
};

// The simulated URG-04LX: a scan every 100 ms.
class SimulatedScans : public ScanSource {
 public:
  explicit SimulatedScans(ModuleContext& context) : ctx_(context), timer_(context.io) {}
  Status Start(Handler on_scan) override {
    if (!ctx_.scenario) return Status::Error("the simulated laser needs a scenario");
    on_scan_ = std::move(on_scan);
    devices::sim::LidarModel model;
    model.mount = ctx_.scenario->lidar_mount;  // Where it really is; iDog believes its config.
    lidar_ = std::make_unique<devices::sim::SimLidar>(model, ctx_.scenario->world.texture_seed + 11);
    pose_ = ctx_.scenario->start;
    ctx_.bus.Subscribe<msg::Base>([this](const msg::Base& b) {
      pose_ = WorldPoseOf(*ctx_.scenario, b);
      t_ = b.sim_time_s;
    });
    timer_.expires_after(std::chrono::milliseconds(100));
    Tick();
    return Status::Ok();
  }
  void Stop() override { timer_.cancel(); }

 private:
  void Tick() {
    timer_.async_wait([this](const boost::system::error_code& e) {
      if (e) return;
      timer_.expires_at(timer_.expiry() + std::chrono::milliseconds(100));
      on_scan_(lidar_->Scan(ctx_.scenario->world, pose_, t_), AppClock::now());
      Tick();
    });
  }

  ModuleContext& ctx_;
  Handler on_scan_;
  std::unique_ptr<devices::sim::SimLidar> lidar_;
  devices::sim::RobotPose pose_;
  double t_ = 0;
  Timer timer_;
};

// The simulated base: its physics stepped every 10 ms, ready at once, a full battery.
class SimulatedBase : public BaseDevice {
 public:
  explicit SimulatedBase(ModuleContext& context) : ctx_(context), timer_(context.io) {}
  Status Start(Callbacks callbacks) override {
    if (!ctx_.scenario) return Status::Error("the simulated base needs a scenario");
    callbacks_ = std::move(callbacks);
    base_ =
        std::make_unique<devices::sim::SimBase>(devices::sim::BaseModel{}, ctx_.scenario->start);
    odometry_ = ctx_.scenario->start;
    last_truth_ = ctx_.scenario->start;
    rng_.seed(ctx_.scenario->odometry_errors.seed);
    callbacks_.on_ready(true);
    timer_.expires_after(std::chrono::milliseconds(10));
    Tick();
    return Status::Ok();
  }
  void Drive(const nav::DriveCommand& command) override {
    if (base_) base_->Command(command);
  }
  void Release() override { Drive(nav::DriveCommand::Stop()); }
  void Stop() override {
    Drive(nav::DriveCommand::Stop());
    timer_.cancel();
  }
  bool simulated() const override { return true; }

 private:
  void Tick() {
    timer_.async_wait([this](const boost::system::error_code& e) {
      if (e) return;
      timer_.expires_at(timer_.expiry() + std::chrono::milliseconds(10));
      base_->Step(ctx_.scenario->world, t_, 0.01);
      t_ += 0.01;
      StepOdometry(base_->pose());
      BaseReading r;
      // Odometry, in its own frame (the scenario's odometry origin), and the truth.
      const devices::sim::RobotPose odometry =
          devices::sim::OdometryPose(*ctx_.scenario, odometry_);
      r.world = base_->pose();
      r.x_m = odometry.x_m;
      r.y_m = odometry.y_m;
      r.yaw_rad = odometry.yaw_rad;
      r.bump = base_->bumper();
      r.battery_percent = 100;
      r.time_s = t_;
      callbacks_.on_reading(r);
      Tick();
    });
  }

  // The odometry follows the true motion, each step's run and turn read as the scenario's
  // errors say (in the world's frame; the odometry's origin is applied after).
  void StepOdometry(const devices::sim::RobotPose& truth) {
    const devices::sim::OdometryErrors& e = ctx_.scenario->odometry_errors;
    const nav::Pose2d before{last_truth_.x_m, last_truth_.y_m, last_truth_.yaw_rad};
    const cv::Point2d run =
        before.VectorToRobot({truth.x_m - last_truth_.x_m, truth.y_m - last_truth_.y_m});
    const double turn = nav::WrapAngle(truth.yaw_rad - last_truth_.yaw_rad);
    last_truth_ = truth;
    if (!e.any()) {
      odometry_ = truth;
      return;
    }
    std::normal_distribution<double> unit(0.0, 1.0);
    const double root = std::sqrt(std::hypot(run.x, run.y));  // A random walk in the distance.
    const double along = e.scale * run.x + e.slip_m * root * unit(rng_);
    const double across = e.scale * run.y + e.slip_m * root * unit(rng_);
    const double turned = e.turn_scale * turn + nav::DegToRad(e.turn_slip_deg) * root * unit(rng_);
    const nav::Pose2d odo{odometry_.x_m, odometry_.y_m, odometry_.yaw_rad};
    const cv::Point2d moved = odo.ToWorld({along, across});
    odometry_ = {moved.x, moved.y, nav::WrapAngle(odometry_.yaw_rad + turned)};
  }

  ModuleContext& ctx_;
  Callbacks callbacks_;
  std::unique_ptr<devices::sim::SimBase> base_;
  devices::sim::RobotPose odometry_, last_truth_;
  std::mt19937_64 rng_;
  double t_ = 0;
  Timer timer_;
};

}  // namespace

std::unique_ptr<FrameSource> MakeRenderedFrames(ModuleContext& context) {
  return std::make_unique<RenderedFrames>(context);
}
std::unique_ptr<ScanSource> MakeSimulatedScans(ModuleContext& context) {
  return std::make_unique<SimulatedScans>(context);
}
std::unique_ptr<BaseDevice> MakeSimulatedBase(ModuleContext& context) {
  return std::make_unique<SimulatedBase>(context);
}

}  // namespace idog::app
