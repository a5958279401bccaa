// Robot (paper 3.5) as a module: drive commands in to its BaseDevice (the Create or the
// simulated base, app/modules/devices.hpp), the base's sensors and pose out, and the base's own
// layer of the safety rules (DESIGN.md), decided by the supervisor's BaseGuard
// (nav_core/safety/supervisor.hpp): no drive command for the watchdog time stops it; a bumper, cliff or
// wheel drop stops it at once, before the controller has heard of it, and moving commands are
// refused while one is active.
#include "app/modules/robot_module.hpp"

namespace idog::app {

RobotModule::RobotModule(ModuleContext& context)
    : Module(context),
      messages_(Catalogue(context.config)),
      guard_(context.config.safety.base_watchdog_s),
      watchdog_timer_(context.io) {}

Status RobotModule::Start() {
  if (ctx_.scenario) {
    const devices::sim::RobotPose start =
        devices::sim::OdometryPose(*ctx_.scenario, ctx_.scenario->start);
    state_.x_m = start.x_m;
    state_.y_m = start.y_m;
    state_.yaw_rad = start.yaw_rad;
  }
  if (ctx_.scenario && ModuleSimulated("robot", ctx_.config)) {
    state_.world_known = true;
    state_.world_x_m = ctx_.scenario->start.x_m;
    state_.world_y_m = ctx_.scenario->start.y_m;
    state_.world_yaw_rad = ctx_.scenario->start.yaw_rad;
  }
  base_ = MakeBaseDevice(ctx_);
  state_.simulated = base_->simulated();
  BaseDevice::Callbacks callbacks;
  callbacks.on_reading = [this](const BaseReading& r) {
    state_.x_m = r.x_m;
    state_.y_m = r.y_m;
    state_.yaw_rad = r.yaw_rad;
    state_.bump = r.bump;
    state_.cliff = r.cliff;
    state_.wheel_drop = r.wheel_drop;
    state_.battery_percent = r.battery_percent;
    state_.sim_time_s = r.time_s;
    if (r.world) {
      state_.world_known = true;
      state_.world_x_m = r.world->x_m;
      state_.world_y_m = r.world->y_m;
      state_.world_yaw_rad = r.world->yaw_rad;
    }
    PublishState();
  };
  callbacks.on_ready = [this](bool ready) {
    state_.ready = ready;
    if (!ready) PublishState();
  };
  if (Status s = base_->Start(std::move(callbacks)); !s.ok()) {
    base_.reset();
    return s;
  }
  ctx_.bus.Subscribe<msg::Drive>([this](const msg::Drive& d) { OnDrive(d); });
  ctx_.bus.Subscribe<msg::User>([this](const msg::User& u) {
    if (u.kind == msg::User::Kind::kAction && u.action == access::UserAction::kRelease) {
      Apply(nav::DriveCommand::Stop());
      base_->Release();
      ctx_.Log("robot", "motors released (passive mode): the base can be pushed by hand");
    }
  });
  guard_.Reset(ctx_.Now());
  watchdog_timer_.expires_after(std::chrono::milliseconds(50));
  WatchdogTick();
  return Status::Ok();
}

void RobotModule::Stop() {
  Apply(nav::DriveCommand::Stop());
  if (base_) base_->Stop();
  watchdog_timer_.cancel();
}

void RobotModule::Apply(const nav::DriveCommand& c) {
  moving_ = !c.IsStop();
  if (base_) base_->Drive(c);
}

void RobotModule::OnDrive(const msg::Drive& d) {
  const nav::BaseGuard::Applied a = guard_.OnDrive(ctx_.Now(), d.command, hazard_);
  if (a.resumed) {
    ctx_.Log("robot", "drive commands are arriving again");
    if (announced_silence_) {
      announced_silence_ = false;
      ctx_.Say(
          {messages_.Format(access::MessageId::kDeviceBack,
                            {{"device", messages_.Text(access::MessageId::kDeviceController)}}),
           access::Priority::kNormal,
           "controller",
           "start",
           {}});
    }
  }
  if (a.refused && refused_++ == 0) {
    ctx_.Warn("robot", "refusing to move while a bumper, cliff or wheel-drop sensor is active");
  }
  Apply(a.command);
}

void RobotModule::PublishState() {
  const bool hazard = state_.bump || state_.cliff || state_.wheel_drop;
  if (hazard && !hazard_) {
    Apply(nav::DriveCommand::Stop());  // At once; the controller hears of it next.
    refused_ = 0;
    ctx_.Warn("robot", std::string(state_.bump    ? "bumper"
                                   : state_.cliff ? "cliff sensor"
                                                  : "wheel drop") +
                           ": stopped at once");
  }
  hazard_ = hazard;
  state_.t_us = msg::NowMicros();
  ctx_.bus.Publish(state_);
}

void RobotModule::WatchdogTick() {
  watchdog_timer_.async_wait([this](const boost::system::error_code& e) {
    if (e) return;
    watchdog_timer_.expires_at(watchdog_timer_.expiry() + std::chrono::milliseconds(50));
    double silent = 0;
    if (guard_.WatchdogExpired(ctx_.Now(), &silent)) {
      const bool was_moving = moving_;
      Apply(nav::DriveCommand::Stop());
      ctx_.Warn("robot", "no drive command for " + std::to_string(static_cast<int>(silent * 1000)) +
                             " ms: stopped the base");
      if (was_moving) {
        announced_silence_ = true;
        access::Announcement a{
            messages_.Format(access::MessageId::kDeviceLost,
                             {{"device", messages_.Text(access::MessageId::kDeviceController)}}),
            access::Priority::kUrgent,
            "controller",
            "fault",
            {}};
        ctx_.Say(a);
      }
    }
    WatchdogTick();
  });
}

}  // namespace idog::app
