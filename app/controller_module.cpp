// Controller (paper 3.4) as a module. Every control period it gathers the latest messages into
// nav::ControlInputs, lets the guide controller decide, and publishes the drive command and the
// status; transitions become speech and vibration (accessibility/guide_voice). Each input
// stream has a deadline (DESIGN.md, safety rules): once a stream has delivered, its silence for
// longer than the deadline is a fault that stops the base; before the first data the robot
// waits in idle and says nothing.
#include "app/bus/json.hpp"
#include "app/modules.hpp"
#include "nav_core/safety_envelope.hpp"

namespace idog::app {
namespace {

std::chrono::steady_clock::duration Seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}

// The arrow-key override (paper 3.5), deliberately slow: it is for moving the robot by hand
// while debugging, not for guiding.
constexpr double kManualForwardMps = 0.15, kManualBackMps = 0.10, kManualSpinMps = 0.10;
constexpr double kManualHoldS = 0.4;    // A key's autorepeat (~30 Hz) keeps it going.
constexpr double kManualClearM = 0.40;  // Forward is refused with a return closer than this.

}  // namespace

ControllerModule::ControllerModule(ModuleContext& context)
    : Module(context),
      controller_(context.config.control),
      messages_(Catalogue(context.config)),
      timer_(context.io),
      camera_deadline_(context.io),
      lidar_deadline_(context.io),
      base_deadline_(context.io),
      handle_deadline_(context.io) {}

Status ControllerModule::Start() {
  speed_.emplace(ctx_.config.control.set_speed_mps, 0.1, ctx_.config.control.max_speed_mps);
  ctx_.bus.Subscribe<msg::Vision>([this](const msg::Vision& v) {
    deviation_ = v.deviation;
    last_vision_s_ = ctx_.Now();
    Arm(camera_deadline_, ctx_.config.safety.camera_stale_s, "camera");
  });
  ctx_.bus.Subscribe<msg::Obstacles>([this](const msg::Obstacles& o) {
    points_ = o.points;
    last_scan_s_ = ctx_.Now();
    Arm(lidar_deadline_, ctx_.config.safety.lidar_stale_s, "laser");
    // Something has come into the envelope while driving forward: brake now, one scan after
    // it appeared; the next period decides where to turn (paper 3.4). A spin is left alone.
    const double forward = nav::ToBodyVelocity(last_sent_).forward_mps;
    if (forward > 0.01 &&
        nav::EvaluateEnvelope(points_, forward, ctx_.config.control.envelope).occupied) {
      Send(nav::DriveCommand::Stop());
    }
  });
  ctx_.bus.Subscribe<msg::Base>([this](const msg::Base& b) { OnBase(b); });
  ctx_.bus.Subscribe<msg::User>([this](const msg::User& u) { OnUser(u); });
  // The handle is the user's way to stop: once a handle module has been heard, its silence
  // (a dead process, a lost link) stops guiding as if the user had pressed stop.
  ctx_.bus.Subscribe<msg::Handle>([this](const msg::Handle&) {
    if (handle_silent_) {
      handle_silent_ = false;
      ctx_.Log("controller", "the handle module is back");
      Say({messages_.Format(access::MessageId::kDeviceBack, {{"device", "handle"}}),
           access::Priority::kNormal,
           "handle",
           "start",
           {}});
    }
    handle_deadline_.expires_after(Seconds(ctx_.config.safety.handle_stale_s));
    handle_deadline_.async_wait([this](const boost::system::error_code& e) {
      if (e || stopped_) return;
      handle_silent_ = true;
      ctx_.Log("controller", "the handle module went silent: stopping");
      pending_ = nav::UserCommand::kStop;
      manual_.reset();
      if (Moving()) Send(nav::DriveCommand::Stop());
      Say({messages_.Format(access::MessageId::kDeviceLost, {{"device", "handle"}}),
           access::Priority::kUrgent,
           "handle",
           "fault",
           {}});
    });
  });
  timer_.expires_after(Seconds(ctx_.config.control.period_s));
  Tick();
  return Status::Ok();
}

void ControllerModule::Stop() {
  stopped_ = true;
  for (auto* t : {&timer_, &camera_deadline_, &lidar_deadline_, &base_deadline_, &handle_deadline_})
    t->cancel();
  Send(nav::DriveCommand::Stop());
}

void ControllerModule::Arm(boost::asio::steady_timer& deadline, double seconds,
                           const char* stream) {
  deadline.expires_after(Seconds(seconds));
  deadline.async_wait([this, stream](const boost::system::error_code& e) {
    if (e || stopped_) return;
    if (Moving()) {
      ctx_.Log("controller", std::string("no data from the ") + stream + ": stopped the base");
      Send(nav::DriveCommand::Stop());
    }
  });
}

bool ControllerModule::Moving() const { return !last_sent_.IsStop(); }

void ControllerModule::Send(const nav::DriveCommand& c, bool manual) {
  last_sent_ = c;
  ctx_.bus.Publish(msg::Drive{msg::NowMicros(), c, manual});
}

void ControllerModule::Say(const access::Announcement& a) { ctx_.Say(a); }

void ControllerModule::OnBase(const msg::Base& b) {
  const bool hazard_before = base_.bump || base_.cliff || base_.wheel_drop;
  base_ = b;
  last_base_s_ = ctx_.Now();
  Arm(base_deadline_, ctx_.config.safety.base_stale_s, "robot base");
  // A hazard stops at once, not at the next period (the robot module has already stopped the
  // wheels; this keeps the controller's own command a stop too).
  if (!hazard_before && (b.bump || b.cliff || b.wheel_drop)) Send(nav::DriveCommand::Stop());
  if (b.battery_percent && *b.battery_percent <= 15 && !battery_low_said_) {
    battery_low_said_ = true;
    Say({messages_.Format(access::MessageId::kBatteryLow,
                          {{"percent", std::to_string(*b.battery_percent)}}),
         access::Priority::kNormal,
         "battery",
         "battery_low",
         {}});
  }
  if (b.battery_percent && *b.battery_percent >= 25) battery_low_said_ = false;
}

void ControllerModule::OnUser(const msg::User& u) {
  using access::UserAction;
  const bool moving = controller_.state() == nav::GuideState::kGuiding ||
                      controller_.state() == nav::GuideState::kAvoiding;
  if (u.kind == msg::User::Kind::kManual) {
    if (moving) {
      if (!manual_refused_said_)
        ctx_.Log("controller", "arrow keys: stop guiding first (space), then steer by hand");
      manual_refused_said_ = true;
      return;
    }
    manual_refused_said_ = false;
    if (manual_ != u.direction || ctx_.Now() > manual_until_s_)
      ctx_.Log("controller",
               std::string("arrow keys: moving by hand, ") + msg::ToString(u.direction));
    manual_ = u.direction;
    manual_until_s_ = ctx_.Now() + kManualHoldS;
    if (const auto c = ManualCommand(ctx_.Now())) Send(*c, true);
    return;
  }
  switch (u.action) {
    case UserAction::kStart:
      pending_ = nav::UserCommand::kStart;
      break;
    case UserAction::kStop:
    case UserAction::kRelease:
      pending_ = nav::UserCommand::kStop;
      manual_.reset();
      Send(nav::DriveCommand::Stop());  // At once, before the next control period.
      break;
    case UserAction::kFaster:
    case UserAction::kSlower: {
      const access::Announcement a =
          u.action == UserAction::kFaster ? speed_->Faster(messages_) : speed_->Slower(messages_);
      controller_.set_speed_mps(speed_->value_mps());
      Say(a);
      break;
    }
    case UserAction::kWhy:
      Say(access::WhyAnswer(controller_.state(), controller_.reason(), messages_));
      break;
    case UserAction::kStatus: {
      const std::string pct =
          base_.battery_percent ? std::to_string(*base_.battery_percent) : "unknown";
      Say({messages_.Format(
               access::MessageId::kStatus,
               {{"speed", access::SpeedSetting::Words(speed_->value_mps())}, {"percent", pct}}),
           access::Priority::kChatty,
           "status",
           "",
           {}});
      break;
    }
    case UserAction::kMute:  // The speech module's.
      break;
  }
  if (u.action == UserAction::kRelease) {
    Say({messages_.Text(access::MessageId::kMotorsReleased),
         access::Priority::kUrgent,
         "state",
         "stop",
         {}});
  }
}

std::optional<nav::DriveCommand> ControllerModule::ManualCommand(double now) const {
  if (!manual_ || now > manual_until_s_) return std::nullopt;
  if (base_.bump || base_.cliff || base_.wheel_drop) return nav::DriveCommand::Stop();
  using D = msg::User::Direction;
  switch (*manual_) {
    case D::kForward:
      // Never blind: without a fresh scan there is no way to know what is ahead.
      if (last_scan_s_ < 0 || now - last_scan_s_ > ctx_.config.safety.lidar_stale_s)
        return nav::DriveCommand::Stop();
      // From the latest scan, not the last period's envelope: a key may come between them.
      if (nav::EvaluateEnvelope(points_, kManualForwardMps, ctx_.config.control.envelope)
              .nearest_m < kManualClearM)
        return nav::DriveCommand::Stop();
      return nav::DriveFromCurvature(kManualForwardMps, 0);
    case D::kBack:
      return nav::DriveFromCurvature(-kManualBackMps, 0);
    case D::kLeft:
      return nav::Spin(kManualSpinMps, true);
    case D::kRight:
      return nav::Spin(kManualSpinMps, false);
  }
  return nav::DriveCommand::Stop();
}

void ControllerModule::Tick() {
  timer_.async_wait([this](const boost::system::error_code& e) {
    if (e || stopped_) return;
    timer_.expires_at(timer_.expiry() + Seconds(ctx_.config.control.period_s));
    const double now = ctx_.Now();
    const auto& safety = ctx_.config.safety;
    const bool have_all =
        last_vision_s_ >= 0 && last_scan_s_ >= 0 && last_base_s_ >= 0 && base_.ready;
    nav::ControlInputs in;
    in.vision_deviation = deviation_;
    in.points_in_robot_frame = points_;
    in.events.bumper = base_.bump;
    in.events.cliff = base_.cliff;
    in.events.wheel_drop = base_.wheel_drop;
    in.events.camera_stale = last_vision_s_ >= 0 && now - last_vision_s_ > safety.camera_stale_s;
    in.events.lidar_stale = last_scan_s_ >= 0 && now - last_scan_s_ > safety.lidar_stale_s;
    in.events.base_stale =
        ready_said_ && (!base_.ready || now - last_base_s_ > safety.base_stale_s);
    in.odometry_yaw_rad = base_.yaw_rad;
    if (ready_said_) {
      in.events.command = pending_;
      pending_ = nav::UserCommand::kNone;
    }
    if (have_all && !ready_said_) {
      ready_said_ = true;
      Say({messages_.Text(access::MessageId::kReady), access::Priority::kNormal, "ready", "", {}});
      ctx_.Log("controller", "ready");
      if (ctx_.config.guide.autostart) in.events.command = nav::UserCommand::kStart;
    }
    const nav::ControlOutput out = controller_.Update(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(now)),
        in);
    const bool moving =
        out.state == nav::GuideState::kGuiding || out.state == nav::GuideState::kAvoiding;
    const auto manual = moving ? std::nullopt : ManualCommand(now);
    if (manual) {
      Send(*manual, true);
    } else {
      if (manual_ && now > manual_until_s_) manual_.reset();
      Send(out.command);
    }

    msg::Status s;
    s.t_us = msg::NowMicros();
    s.state = out.state;
    s.reason = controller_.reason();
    s.set_speed_mps = speed_->value_mps();
    s.speed_mps = out.speed_mps;
    s.heading_error_rad = out.heading_error_rad;
    s.curvature_per_m = out.curvature_per_m;
    s.envelope_points = out.envelope.points_inside;
    if (out.transition) {
      nav::GuideTransition t = *out.transition;
      if (t.reason == nav::GuideReason::kUserStart &&
          in.events.command == nav::UserCommand::kStart && ctx_.config.guide.autostart &&
          t.from == nav::GuideState::kIdle) {
        t.reason = nav::GuideReason::kAutostart;
      }
      s.transition = t;
      std::optional<double> y;
      if (out.envelope.centroid_in_robot_frame) y = out.envelope.centroid_in_robot_frame->y;
      const access::Feedback f = access::ForTransition(t, messages_, y);
      if (f.speech) Say(*f.speech);
      if (f.haptic) ctx_.bus.Publish(msg::Haptic{msg::NowMicros(), *f.haptic});
    }
    ctx_.bus.Publish(std::move(s));
    Tick();
  });
}

}  // namespace idog::app
