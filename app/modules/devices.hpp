// The devices the modules drive, each behind one interface with a real and a simulated
// implementation (issue 11, item 3), so that the vision, laser and robot modules never ask which
// they have. Which one a config names is decided in one place, the Make* functions below: a
// camera source of "sim", a laser or base port of "sim" (ModuleSimulated says the same).
//
// Real: the camera through devices/camera, the URG-04LX through its SCIP 2.0 driver, the Create
// through its Open Interface driver. Simulated: the scenario's world rendered, scanned and
// driven from devices/sim, paced by the app's clock (virtual in `idog sim`, real in `idog run`).
#pragma once

#include <utility>

#include <functional>
#include <memory>
#include <optional>

#include <opencv2/core/mat.hpp>

#include "app/clock.hpp"
#include "app/modules/module.hpp"
#include "nav_core/common/drive_command.hpp"
#include "nav_core/laser/laser_scan.hpp"
#include "nav_core/common/status.hpp"

namespace idog::app {

// Camera frames for the vision module (paper 3.2). Frames are handed over on the source's own
// thread, one at a time: the handler runs the estimator there, and no other frame is taken until
// it returns (a real camera's frames meanwhile are dropped by the driver; a simulated frame that
// comes due meanwhile is skipped, as a slow computer would skip it).
class FrameSource {
 public:
  // `taken`: when the frame was captured (or, simulated, rendered), on the app's clock: the
  // sensor's time, which staleness is judged by, not when the result arrives.
  using Handler = std::function<void(const cv::Mat& frame, AppClock::time_point taken)>;
  virtual ~FrameSource() = default;
  // Starts the source's thread; an error means nothing started.
  virtual Status Start(Handler on_frame) = 0;
  // Ends the thread; no handler call after it returns. Idempotent.
  virtual void Stop() = 0;
  // A frame is being made or handled.
  virtual bool Busy() = 0;
  // Waits until no frame is in hand. In virtual time a simulated frame is made and handled only
  // here, while the io_context's thread waits, so that its result is always posted at the same
  // point of a run, never in the middle of a poll (see VisionModule::WaitIdle). True when a
  // frame was in hand (its result may wait on the io_context).
  virtual bool WaitIdle() = 0;
};

// Laser scans for the laser module (paper 3.3), on the io_context's thread. Where the scanner is
// on the robot is the config's ([lidar] mount_*), for the simulated one as for the real.
class ScanSource {
 public:
  // `taken`: when the scan was taken, on the app's clock.
  using Handler = std::function<void(const nav::LaserScan& scan, AppClock::time_point taken)>;
  virtual ~ScanSource() = default;
  virtual Status Start(Handler on_scan) = 0;
  // Stops scanning (the URG: QT, the laser off). Idempotent.
  virtual void Stop() = 0;
};

// What the base reports: its odometry pose (a simulated base's with the scenario's errors, its
// true pose beside it; a real one's integrated from the scenario's start, or from 0) and its
// sensors.
struct BaseReading {
  double x_m = 0, y_m = 0, yaw_rad = 0;
  // A simulated base's true pose in the simulated world (msg::Base's world_*).
  std::optional<devices::sim::RobotPose> world;
  bool bump = false, cliff = false, wheel_drop = false;
  std::optional<int> battery_percent;  // Unknown until the base says.
  // The time the reading is for: the world's time when simulated, the clock's otherwise.
  double time_s = 0;
};

// The mobile base for the robot module (paper 3.5). Callbacks on the io_context's thread.
class BaseDevice {
 public:
  struct Callbacks {
    std::function<void(const BaseReading&)> on_reading;
    // Ready to take drive commands, or no longer (lost, stale, not opened).
    std::function<void(bool ready)> on_ready;
  };
  virtual ~BaseDevice() = default;
  virtual Status Start(Callbacks callbacks) = 0;
  virtual void Drive(const nav::DriveCommand& command) = 0;
  // Stopped, and the motors let go so that the base can be pushed by hand (a real Create's
  // Passive mode; a simulated base just stops).
  virtual void Release() = 0;
  // Stops the wheels synchronously and ends the device. Idempotent.
  virtual void Stop() = 0;
  virtual bool simulated() const = 0;
};

// The one place a config's "sim" is read for the devices.
std::unique_ptr<FrameSource> MakeFrameSource(ModuleContext& context);
std::unique_ptr<ScanSource> MakeScanSource(ModuleContext& context);
std::unique_ptr<BaseDevice> MakeBaseDevice(ModuleContext& context);

// The implementations (app/modules/real_devices.cpp, app/modules/sim_devices.cpp).
std::unique_ptr<FrameSource> MakeCameraFrames(ModuleContext& context);
std::unique_ptr<FrameSource> MakeRenderedFrames(ModuleContext& context);
std::unique_ptr<ScanSource> MakeUrgScans(ModuleContext& context);
std::unique_ptr<ScanSource> MakeSimulatedScans(ModuleContext& context);
std::unique_ptr<BaseDevice> MakeCreateBase(ModuleContext& context);
std::unique_ptr<BaseDevice> MakeSimulatedBase(ModuleContext& context);

// Where a simulated camera or laser looks from: the base's true pose when it is simulated, else
// its odometry placed in the scenario's world.
devices::sim::RobotPose WorldPoseOf(const devices::sim::Scenario& s, const msg::Base& b);

}  // namespace idog::app
