// The real devices behind the modules' interfaces (app/modules/devices.hpp): the camera, the
// Hokuyo URG-04LX (SCIP 2.0) and the iRobot Create (Open Interface), each driver's events
// logged under its module's name.
#include <numbers>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "app/modules/devices.hpp"
#include "devices/camera/camera_source.hpp"
#include "devices/create/create_driver.hpp"
#include "devices/hokuyo/urg_driver.hpp"

namespace idog::app {
namespace {


// A camera (a V4L2 device, a video file or an image sequence): Read() blocks until a frame
// comes, so the thread reads as fast as frames come and hands each over.
class CameraFrames : public FrameSource {
 public:
  explicit CameraFrames(ModuleContext& context) : ctx_(context) {}
  ~CameraFrames() override { CameraFrames::Stop(); }

  Status Start(Handler on_frame) override {
    on_frame_ = std::move(on_frame);
    thread_ = std::thread([this] { Loop(); });
    return Status::Ok();
  }
  void Stop() override {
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
    const bool was_busy = busy_;
    cv_.wait(lock, [this] { return !busy_ || stop_; });
    return was_busy;
  }

 private:
  void Loop() {
    const auto& c = ctx_.config.camera;
    devices::camera::CameraSource camera(
        devices::camera::ConfiguredCamera(c.source, c.width, c.height, c.fps));
    if (const Status s = camera.Open(); !s.ok()) {
      ctx_.LogDevice("vision", "camera: " + s.message());
    } else {
      ctx_.Log("vision", "camera: " + c.source + ", " + std::to_string(camera.size().width) + " x " +
                             std::to_string(camera.size().height) + " at " +
                             std::to_string(static_cast<int>(camera.fps() + 0.5)) + " fps (" +
                             camera.backend() + ")");
    }
    while (true) {
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (stop_) return;
      }
      const devices::camera::ReadResult r = camera.Read();
      if (!r.frame) {
        ctx_.LogDevice("vision", "camera: " + r.error);
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait_for(lock, std::chrono::milliseconds(100), [this] { return stop_; });
        continue;
      }
      {
        std::lock_guard<std::mutex> lock(mu_);
        busy_ = true;
      }
      // The capture's stamp is the steady clock's, which is the app's clock in real time.
      on_frame_(r.frame->image,
                AppClock::time_point(std::chrono::duration_cast<AppClock::duration>(r.frame->stamp)));
      {
        std::lock_guard<std::mutex> lock(mu_);
        busy_ = false;
      }
      cv_.notify_all();
    }
  }

  ModuleContext& ctx_;
  Handler on_frame_;
  std::thread thread_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false, busy_ = false;
};

// The URG-04LX on its serial port; the driver reopens it on its own after a loss.
class UrgScans : public ScanSource {
 public:
  explicit UrgScans(ModuleContext& context) : ctx_(context) {}
  Status Start(Handler on_scan) override {
    devices::hokuyo::UrgOptions u;
    u.port = ctx_.config.lidar.port;
    u.baud = ctx_.config.lidar.baud;
    u.stall_timeout =
        std::chrono::milliseconds(static_cast<int>(ctx_.config.safety.lidar_stale_s * 1000));
    urg_ = std::make_unique<devices::hokuyo::UrgDriver>(
        ctx_.io.get_executor(), u,
        [on_scan = std::move(on_scan)](const nav::LaserScan& s) {
          on_scan(s, AppClock::time_point(std::chrono::duration_cast<AppClock::duration>(s.stamp)));
        },
        [this](const devices::hokuyo::UrgDriver::Event& e) {
          using K = devices::hokuyo::UrgDriver::EventKind;
          const bool trouble = e.kind == K::kOpenFailed || e.kind == K::kLost ||
                               e.kind == K::kStalled || e.kind == K::kBadScan;
          const std::string line =
              std::string("laser scanner: ") + devices::hokuyo::ToString(e.kind) + ": " + e.message;
          if (trouble) {
            ctx_.LogDevice("laser", line);
          } else {
            ctx_.Log("laser", line);
          }
        });
    urg_->Start();
    return Status::Ok();
  }
  void Stop() override {
    if (urg_) urg_->Stop();  // QT: the laser goes off.
  }

 private:
  ModuleContext& ctx_;
  std::unique_ptr<devices::hokuyo::UrgDriver> urg_;
};

// The Create on its serial port. Its pose is odometry from where the scenario (if any) starts.
class CreateBase : public BaseDevice {
 public:
  explicit CreateBase(ModuleContext& context) : ctx_(context) {
    if (ctx_.scenario) {
      reading_.x_m = ctx_.scenario->start.x_m;
      reading_.y_m = ctx_.scenario->start.y_m;
      reading_.yaw_rad = ctx_.scenario->start.yaw_rad;
    }
  }
  Status Start(Callbacks callbacks) override {
    callbacks_ = std::move(callbacks);
    devices::create::CreateOptions c;
    c.port = ctx_.config.robot.port;
    c.full_mode = ctx_.config.robot.full_mode;
    c.watchdog =
        std::chrono::milliseconds(static_cast<int>(ctx_.config.safety.base_watchdog_s * 1000));
    create_ = std::make_unique<devices::create::CreateDriver>(
        ctx_.io.get_executor(), c, [this](const devices::create::SensorState& s) { OnSensors(s); },
        [this](const devices::create::CreateDriver::Event& e) {
          using K = devices::create::CreateDriver::EventKind;
          const bool trouble = e.kind == K::kOpenFailed || e.kind == K::kLost || e.kind == K::kStale;
          const std::string line =
              std::string("robot base: ") + devices::create::ToString(e.kind) + ": " + e.message;
          if (trouble) {
            ctx_.LogDevice("robot", line);
          } else {
            ctx_.Log("robot", line);
          }
          if (e.kind == K::kReady) callbacks_.on_ready(true);
          if (trouble) callbacks_.on_ready(false);
        });
    create_->Start();
    return Status::Ok();
  }
  void Drive(const nav::DriveCommand& command) override {
    if (create_) create_->Drive(command);
  }
  void Release() override {
    if (create_) create_->ReleaseMotors();
  }
  void Stop() override {
    if (create_) create_->Stop();  // Stop bytes written synchronously.
  }
  bool simulated() const override { return false; }

 private:
  void OnSensors(const devices::create::SensorState& s) {
    // Odometry: the distance and angle since the last frame, at the midpoint heading. The
    // Create 1 rounds its angle badly (../shared/specs/create_oi.md, section 7), so this heading
    // drifts on a real base: the guide steers by vision and the walls, and uses it only to
    // limit an escape turn and to place a simulated camera and laser.
    // Calibrated: the distance by the tyres' scale, the angle for the real wheel base (the
    // Create works its angle out for 0.258 m).
    const RobotConfig& rc = ctx_.config.robot;
    const double d = s.distance_mm / 1000.0 * rc.odometry_scale;
    const double a = s.angle_deg * std::numbers::pi / 180.0 * (0.258 / rc.wheel_base_m);
    reading_.x_m += d * std::cos(reading_.yaw_rad + a / 2);
    reading_.y_m += d * std::sin(reading_.yaw_rad + a / 2);
    reading_.yaw_rad += a;
    reading_.bump = s.AnyBump();
    reading_.cliff = s.AnyCliff();
    reading_.wheel_drop = s.AnyWheelDrop();
    reading_.battery_percent = s.BatteryPercent();
    reading_.time_s = ctx_.Now();
    callbacks_.on_reading(reading_);
  }

  ModuleContext& ctx_;
  Callbacks callbacks_;
  BaseReading reading_;
  std::unique_ptr<devices::create::CreateDriver> create_;
};

}  // namespace

std::unique_ptr<FrameSource> MakeCameraFrames(ModuleContext& context) {
  return std::make_unique<CameraFrames>(context);
}
std::unique_ptr<ScanSource> MakeUrgScans(ModuleContext& context) {
  return std::make_unique<UrgScans>(context);
}
std::unique_ptr<BaseDevice> MakeCreateBase(ModuleContext& context) {
  return std::make_unique<CreateBase>(context);
}

std::unique_ptr<FrameSource> MakeFrameSource(ModuleContext& context) {
  return ModuleSimulated("vision", context.config) ? MakeRenderedFrames(context)
                                                   : MakeCameraFrames(context);
}
std::unique_ptr<ScanSource> MakeScanSource(ModuleContext& context) {
  return ModuleSimulated("laser", context.config) ? MakeSimulatedScans(context)
                                                  : MakeUrgScans(context);
}
std::unique_ptr<BaseDevice> MakeBaseDevice(ModuleContext& context) {
  return ModuleSimulated("robot", context.config) ? MakeSimulatedBase(context)
                                                  : MakeCreateBase(context);
}

}  // namespace idog::app
