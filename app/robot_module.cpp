// Robot (paper 3.5) as a module: drive commands in, the Create's (or the simulated base's)
// sensors and pose out, and the base's own layer of the safety rules (DESIGN.md), decided by
// the supervisor's BaseGuard (nav_core/supervisor.hpp): no drive command for the watchdog time
// stops it; a bumper, cliff or wheel drop stops it at once, before the controller has heard of
// it, and moving commands are refused while one is active.
#include <cmath>

#include "app/modules.hpp"

namespace idog::app {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

RobotModule::RobotModule(ModuleContext& context)
    : Module(context),
      messages_(Catalogue(context.config)),
      guard_(context.config.safety.base_watchdog_s),
      physics_timer_(context.io),
      watchdog_timer_(context.io) {}

Status RobotModule::Start() {
  if (ctx_.scenario) {
    state_.x_m = ctx_.scenario->start.x_m;
    state_.y_m = ctx_.scenario->start.y_m;
    state_.yaw_rad = ctx_.scenario->start.yaw_rad;
  }
  if (ModuleSimulated("robot", ctx_.config)) {
    if (!ctx_.scenario) return Status::Error("the simulated base needs a scenario");
    sim_ = std::make_unique<devices::sim::SimBase>(devices::sim::BaseModel{}, ctx_.scenario->start);
    state_.simulated = true;
    state_.ready = true;
    state_.battery_percent = 100;
    physics_timer_.expires_after(std::chrono::milliseconds(10));
    PhysicsTick();
  } else {
    devices::create::CreateOptions c;
    c.port = ctx_.config.robot.port;
    c.full_mode = ctx_.config.robot.full_mode;
    c.watchdog =
        std::chrono::milliseconds(static_cast<int>(ctx_.config.safety.base_watchdog_s * 1000));
    create_ = std::make_unique<devices::create::CreateDriver>(
        ctx_.io.get_executor(), c,
        [this](const devices::create::SensorState& s) {
          // Odometry: the distance and angle since the last frame, at the midpoint heading.
          // The Create 1 rounds its angle badly (../shared/specs/create_oi.md, section 7), so
          // this heading drifts on a real base: the guide steers by vision and the walls, and
          // uses it only to limit an escape turn and to place a simulated camera and laser.
          const double d = s.distance_mm / 1000.0, a = s.angle_deg * kPi / 180.0;
          state_.x_m += d * std::cos(state_.yaw_rad + a / 2);
          state_.y_m += d * std::sin(state_.yaw_rad + a / 2);
          state_.yaw_rad += a;
          state_.bump = s.AnyBump();
          state_.cliff = s.AnyCliff();
          state_.wheel_drop = s.AnyWheelDrop();
          state_.battery_percent = s.BatteryPercent();
          PublishState();
        },
        [this](const devices::create::CreateDriver::Event& e) {
          using K = devices::create::CreateDriver::EventKind;
          ctx_.Log("robot", std::string("robot base: ") + devices::create::ToString(e.kind) + ": " +
                                e.message);
          if (e.kind == K::kReady) state_.ready = true;
          if (e.kind == K::kLost || e.kind == K::kStale || e.kind == K::kOpenFailed) {
            state_.ready = false;
            PublishState();
          }
        });
    create_->Start();
  }
  ctx_.bus.Subscribe<msg::Drive>([this](const msg::Drive& d) { OnDrive(d); });
  ctx_.bus.Subscribe<msg::User>([this](const msg::User& u) {
    if (u.kind == msg::User::Kind::kAction && u.action == access::UserAction::kRelease) {
      Apply(nav::DriveCommand::Stop());
      if (create_) create_->ReleaseMotors();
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
  if (create_) create_->Stop();  // Stop bytes written synchronously.
  physics_timer_.cancel();
  watchdog_timer_.cancel();
}

void RobotModule::Apply(const nav::DriveCommand& c) {
  moving_ = !c.IsStop();
  if (sim_) sim_->Command(c);
  if (create_) create_->Drive(c);
}

void RobotModule::OnDrive(const msg::Drive& d) {
  const nav::BaseGuard::Applied a = guard_.OnDrive(ctx_.Now(), d.command, hazard_);
  if (a.resumed) {
    ctx_.Log("robot", "drive commands are arriving again");
    if (announced_silence_) {
      announced_silence_ = false;
      ctx_.Say({messages_.Format(access::MessageId::kDeviceBack, {{"device", "guide controller"}}),
                access::Priority::kNormal,
                "controller",
                "start",
                {}});
    }
  }
  if (a.refused && refused_++ == 0) {
    ctx_.Log("robot", "refusing to move while a bumper, cliff or wheel-drop sensor is active");
  }
  Apply(a.command);
}

void RobotModule::PhysicsTick() {
  physics_timer_.async_wait([this](const boost::system::error_code& e) {
    if (e) return;
    physics_timer_.expires_at(physics_timer_.expiry() + std::chrono::milliseconds(10));
    sim_->Step(ctx_.scenario->world, sim_t_, 0.01);
    sim_t_ += 0.01;
    state_.x_m = sim_->pose().x_m;
    state_.y_m = sim_->pose().y_m;
    state_.yaw_rad = sim_->pose().yaw_rad;
    state_.bump = sim_->bumper();
    PublishState();
    PhysicsTick();
  });
}

void RobotModule::PublishState() {
  const bool hazard = state_.bump || state_.cliff || state_.wheel_drop;
  if (hazard && !hazard_) {
    Apply(nav::DriveCommand::Stop());  // At once; the controller hears of it next.
    refused_ = 0;
    ctx_.Log("robot", std::string(state_.bump    ? "bumper"
                                  : state_.cliff ? "cliff sensor"
                                                 : "wheel drop") +
                          ": stopped at once");
  }
  hazard_ = hazard;
  state_.t_us = msg::NowMicros();
  state_.sim_time_s = sim_ ? sim_t_ : ctx_.Now();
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
      ctx_.Log("robot", "no drive command for " + std::to_string(static_cast<int>(silent * 1000)) +
                            " ms: stopped the base");
      if (was_moving) {
        announced_silence_ = true;
        access::Announcement a{
            messages_.Format(access::MessageId::kDeviceLost, {{"device", "guide controller"}}),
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
