// Laser (paper 3.3) as a module: scans from its ScanSource (the URG-04LX or the simulated
// scanner), the spatial median filter, the returns in the robot's frame.
#include "app/modules/laser_module.hpp"
#include "nav_core/laser/scan_filters.hpp"

namespace idog::app {

LaserModule::LaserModule(ModuleContext& context) : Module(context) {}

Status LaserModule::Start() {
  source_ = MakeScanSource(ctx_);
  if (Status s = source_->Start([this](const nav::LaserScan& scan, AppClock::time_point taken) {
        Publish(scan, taken);
      });
      !s.ok()) {
    source_.reset();
    return s;
  }
  return Status::Ok();
}

void LaserModule::Stop() {
  if (source_) source_->Stop();
}

void LaserModule::Publish(const nav::LaserScan& scan, AppClock::time_point taken) {
  const std::int64_t t_us = msg::MicrosAt(taken);  // The scan's time.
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
  o.points = nav::ScanToPoints(filtered, cfg.Mount());
  ctx_.bus.Publish(std::move(o));
}

}  // namespace idog::app
