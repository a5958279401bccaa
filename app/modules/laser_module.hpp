// The laser module (paper 3.3).
#pragma once

#include <utility>

#include <cstdint>
#include <memory>

#include "app/modules/devices.hpp"
#include "app/modules/module.hpp"
#include "nav_core/laser/laser_scan.hpp"

namespace idog::app {

// Laser (paper 3.3): the URG-04LX (or the simulated scanner, app/modules/devices.hpp) at 10 Hz, the
// spatial median filter, and per scan a msg::Scan (raw) and a msg::Obstacles (filtered, robot
// frame).
class LaserModule : public Module {
 public:
  explicit LaserModule(ModuleContext& context);
  const char* name() const override { return "laser"; }
  Status Start() override;
  void Stop() override;

 private:
  void Publish(const nav::LaserScan& scan, AppClock::time_point taken);

  std::unique_ptr<ScanSource> source_;
  std::int64_t seq_ = 0;
};

}  // namespace idog::app
