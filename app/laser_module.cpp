// Laser (paper 3.3) as a module: the URG-04LX driver or the simulated scanner, the spatial
// median filter, the returns in the robot's frame.
#include "app/modules.hpp"
#include "nav_core/scan_filters.hpp"

namespace idog::app {

LaserModule::LaserModule(ModuleContext& context) : Module(context), timer_(context.io) {}

Status LaserModule::Start() {
  if (ModuleSimulated("laser", ctx_.config)) {
    if (!ctx_.scenario) return Status::Error("the simulated laser needs a scenario");
    sim_ = std::make_unique<devices::sim::SimLidar>(devices::sim::LidarModel{},
                                                    ctx_.scenario->world.texture_seed + 11);
    pose_ = ctx_.scenario->start;
    ctx_.bus.Subscribe<msg::Base>([this](const msg::Base& b) {
      pose_ = {b.x_m, b.y_m, b.yaw_rad};
      sim_t_ = b.sim_time_s;
    });
    timer_.expires_after(std::chrono::milliseconds(100));
    SimTick();
    return Status::Ok();
  }
  devices::hokuyo::UrgOptions u;
  u.port = ctx_.config.lidar.port;
  u.baud = ctx_.config.lidar.baud;
  u.stall_timeout =
      std::chrono::milliseconds(static_cast<int>(ctx_.config.safety.lidar_stale_s * 1000));
  urg_ = std::make_unique<devices::hokuyo::UrgDriver>(
      ctx_.io.get_executor(), u, [this](const nav::LaserScan& s) { Publish(s, nav::LaserMount{}); },
      [this](const devices::hokuyo::UrgDriver::Event& e) {
        ctx_.Log("laser", std::string("laser scanner: ") + devices::hokuyo::ToString(e.kind) +
                              ": " + e.message);
      });
  urg_->Start();
  return Status::Ok();
}

void LaserModule::Stop() {
  timer_.cancel();
  if (urg_) urg_->Stop();  // QT: the laser goes off.
}

void LaserModule::SimTick() {
  timer_.async_wait([this](const boost::system::error_code& e) {
    if (e) return;
    timer_.expires_at(timer_.expiry() + std::chrono::milliseconds(100));
    Publish(sim_->Scan(ctx_.scenario->world, pose_, sim_t_), sim_->model().mount);
    SimTick();
  });
}

void LaserModule::Publish(const nav::LaserScan& scan, const nav::LaserMount& mount) {
  const std::int64_t t_us = msg::NowMicros();
  msg::Scan raw;
  raw.t_us = t_us;
  raw.seq = seq_;
  raw.first_step = scan.geometry.first_step;
  raw.front_step = scan.geometry.front_step;
  raw.steps_per_revolution = scan.geometry.steps_per_revolution;
  raw.min_range_mm = scan.geometry.min_range_mm;
  raw.max_range_mm = scan.geometry.max_range_mm;
  raw.ranges_mm = scan.ranges_mm;
  ctx_.bus.Publish(std::move(raw));
  msg::Obstacles o;
  o.t_us = t_us;
  o.seq = seq_++;
  const auto& cfg = ctx_.config.lidar;
  const nav::LaserScan filtered =
      cfg.filter == "median"    ? nav::MovingMedian(scan, cfg.filter_window)
      : cfg.filter == "average" ? nav::MovingAverage(scan, cfg.filter_window)
                                : scan;
  o.points = nav::ScanToPoints(filtered, mount);
  ctx_.bus.Publish(std::move(o));
}

}  // namespace idog::app
