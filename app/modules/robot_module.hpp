// The robot module (paper 3.5).
#pragma once

#include <utility>

#include <memory>

#include "app/modules/devices.hpp"
#include "app/modules/module.hpp"
#include "nav_core/safety/supervisor.hpp"

namespace idog::app {

// Robot (paper 3.5): drive commands to the Create (or the simulated base), its sensors and
// pose out. Its own safety layer: no drive command for the watchdog time stops the base; while
// a bumper, cliff or wheel-drop sensor is active, commands that move the base are refused.
class RobotModule : public Module {
 public:
  explicit RobotModule(ModuleContext& context);
  const char* name() const override { return "robot"; }
  Status Start() override;
  void Stop() override;

 private:
  void OnDrive(const msg::Drive& d);
  void WatchdogTick();
  void PublishState();
  void Apply(const nav::DriveCommand& c);

  access::MessageCatalogue messages_;
  std::unique_ptr<BaseDevice> base_;
  nav::BaseGuard guard_;
  Timer watchdog_timer_;
  msg::Base state_;
  bool hazard_ = false, moving_ = false, announced_silence_ = false;
  long refused_ = 0;
};

}  // namespace idog::app
