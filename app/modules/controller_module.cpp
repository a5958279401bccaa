// Controller (paper 3.4) as a module. Every control period it gathers the latest messages into
// nav::ControlInputs, lets the guide controller decide, and publishes the drive command and the
// status; transitions become speech and vibration (accessibility/guide_voice). What may be sent
// is the supervisor's to say (nav_core/safety/supervisor.hpp): every command, the guide's and the
// arrow keys', passes its Gate(), at every period, on every scan and at every stream's
// deadline, so that a stop is at once and held for as long as its cause lasts. This file only
// gathers the facts, arms the timers and says what the supervisor reports.
#include "app/modules/controller_module.hpp"
#include "app/bus/json.hpp"
#include "app/tunables.hpp"
#include "nav_core/safety/safety_envelope.hpp"

namespace idog::app {
namespace {

nav::SupervisorOptions SupervisorOptionsFrom(const Config& c) {
  nav::SupervisorOptions o;
  o.camera_stale_s = c.safety.camera_stale_s;
  o.lidar_stale_s = c.safety.lidar_stale_s;
  o.base_stale_s = c.safety.base_stale_s;
  o.handle_stale_s = c.safety.handle_stale_s;
  o.autostart = c.guide.autostart;
  o.envelope = c.control.envelope;
  return o;
}

nav::Supervisor::Direction ToDirection(msg::User::Direction d) {
  using D = msg::User::Direction;
  using S = nav::Supervisor::Direction;
  switch (d) {
    case D::kForward:
      return S::kForward;
    case D::kBack:
      return S::kBack;
    case D::kLeft:
      return S::kLeft;
    case D::kRight:
      return S::kRight;
  }
  return S::kForward;
}

// Deadlines fire a millisecond after the limit, so that the supervisor, which counts a stream
// stale strictly after it, finds it so.
constexpr double kDeadlineSlackS = 0.001;

// A stream's time after a message of time `t`: the newer of the two (one that arrives late,
// after a newer one, makes it no older).
double Latest(const std::optional<double>& known, double t) {
  return known ? std::max(*known, t) : t;
}

}  // namespace

ControllerModule::ControllerModule(ModuleContext& context)
    : Module(context),
      controller_(context.config.control),
      supervisor_(SupervisorOptionsFrom(context.config)),
      messages_(Catalogue(context.config)),
      timer_(context.io),
      camera_deadline_(context.io),
      lidar_deadline_(context.io),
      base_deadline_(context.io),
      handle_deadline_(context.io) {}

Status ControllerModule::Start() {
  speed_.emplace(ctx_.config.control.set_speed_mps, 0.1, ctx_.config.control.max_speed_mps);
  const SafetyConfig& safety = ctx_.config.safety;
  // Each stream's facts are as old as its sensor's stamp says (a frame that waited in a queue,
  // or crossed the network, is that much older), and its deadline falls that much sooner.
  ctx_.bus.Subscribe<msg::Vision>([this, &safety](const msg::Vision& v) {
    deviation_ = v.deviation;
    const double age = msg::AgeS(v.t_us);
    facts_.camera_s = Latest(facts_.camera_s, ctx_.Now() - age);
    Arm(camera_deadline_, safety.camera_stale_s - age);
  });
  ctx_.bus.Subscribe<msg::Obstacles>([this, &safety](const msg::Obstacles& o) {
    facts_.points_in_robot_frame = o.points;
    ++scans_;
    // Where the base was when this scan came: its returns are placed by that pose, not by
    // the pose at the next control period (turning, the difference is tens of centimetres
    // at a few metres).
    if (facts_.base_s) scan_pose_ = nav::Pose2d{base_.x_m, base_.y_m, base_.yaw_rad};
    const double age = msg::AgeS(o.t_us);
    facts_.laser_s = Latest(facts_.laser_s, ctx_.Now() - age);
    Arm(lidar_deadline_, safety.lidar_stale_s - age);
    // The brake on the very scan that fills the envelope, not at the next period (paper 3.3);
    // the next period decides where to turn, and its command passes the same gate.
    Enforce();
  });
  ctx_.bus.Subscribe<msg::Base>([this](const msg::Base& b) { OnBase(b); });
  ctx_.bus.Subscribe<msg::User>([this](const msg::User& u) { OnUser(u); });
  ctx_.bus.Subscribe<msg::Tune>([this](const msg::Tune& t) { OnTune(t); });
  ctx_.bus.Subscribe<msg::Handle>([this, &safety](const msg::Handle& h) {
    const double age = msg::AgeS(h.t_us);
    facts_.handle_s = Latest(facts_.handle_s, ctx_.Now() - age);
    handle_connected_ = h.connected;
    Arm(handle_deadline_, safety.handle_stale_s - age);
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

void ControllerModule::Arm(Timer& deadline, double seconds) {
  deadline.expires_after(Seconds(std::max(0.0, seconds) + kDeadlineSlackS));
  deadline.async_wait([this](const boost::system::error_code& e) {
    if (e || stopped_) return;
    Report(supervisor_.Update(ctx_.Now(), facts_));
    Enforce();
  });
}

nav::Veto ControllerModule::Enforce() {
  if (!Moving()) return nav::Veto::kNone;
  const double now = ctx_.Now();
  const nav::GateDecision d = supervisor_.Gate(now, facts_, last_sent_, last_manual_);
  if (d.veto == nav::Veto::kStale) {
    for (const nav::Stream s : nav::kStreams) {
      if (supervisor_.Stale(s, now, facts_)) LogStaleStop(s);
    }
  }
  if (d.veto != nav::Veto::kNone) Send(d.command, last_manual_);
  return d.veto;
}

void ControllerModule::LogStaleStop(nav::Stream s) {
  // Said once per silence, by whichever sees it first: a scan, the deadline or the period.
  bool& said = stale_logged_[static_cast<std::size_t>(s)];
  if (said || s == nav::Stream::kHandle) return;
  said = true;
  ctx_.Warn("controller",
            std::string("no data from the ") + nav::ToString(s) + ": stopped the base");
}

void ControllerModule::Report(const nav::SupervisorReport& r) {
  // Which device is lost and back is said by the device voice (SayDevices); here the log and
  // what the loss does.
  for (const nav::Stream s : r.lost) {
    if (s == nav::Stream::kHandle) {
      // The handle is the user's way to stop: its silence (a dead process, a lost link) stops
      // guiding as if the user had pressed stop.
      ctx_.Warn("controller", "the handle module went silent: stopping");
    } else if (Moving()) {
      LogStaleStop(s);
    }
  }
  for (const nav::Stream s : r.back) {
    stale_logged_[static_cast<std::size_t>(s)] = false;
    if (s == nav::Stream::kHandle) ctx_.Log("controller", "the handle module is back");
  }
  if (r.handle_stop) {
    pending_ = nav::UserCommand::kStop;
    manual_.reset();
  }
  if (r.battery_low && facts_.battery_percent) {
    Say({messages_.Format(access::MessageId::kBatteryLow,
                          {{"percent", std::to_string(*facts_.battery_percent)}}),
         access::Priority::kNormal,
         "battery",
         "battery_low",
         {}});
  }
}

void ControllerModule::SayDevices(double now, const nav::SupervisorReport& r) {
  using nav::Stream;
  const auto fresh = [&](const std::optional<double>& t, Stream s) {
    return t.has_value() && !r.stale[static_cast<std::size_t>(s)];
  };
  const std::string& handle = ctx_.config.handle.device;
  const bool handle_device = handle != "none" && handle != "keyboard";
  access::DeviceVoice::Seen seen;
  // A handle device is expected from the start; the keyboard's module (which has no device to
  // miss) once it has been heard, so that its silence is said.
  seen.expected = {true, true, true, handle_device || facts_.handle_s.has_value()};
  seen.working = {fresh(facts_.camera_s, Stream::kCamera), fresh(facts_.laser_s, Stream::kLaser),
                  fresh(facts_.base_s, Stream::kBase) && facts_.base_ready,
                  fresh(facts_.handle_s, Stream::kHandle) && (handle_connected_ || !handle_device)};
  devices_seen_ = seen;
  for (const access::Announcement& a : device_voice_.Update(now, seen, messages_)) {
    ctx_.Log("controller", "said: " + a.text);
    Say(a);
  }
}

std::optional<nav::WayEvent> ControllerModule::WaitingFor() const {
  if (controller_.way() != nav::WayState::kWaiting) return std::nullopt;
  return controller_.waiting_for_person() ? nav::WayEvent::kWaitingForPerson
                                          : nav::WayEvent::kWaitingNoRoom;
}

bool ControllerModule::Moving() const { return !last_sent_.IsStop(); }

void ControllerModule::Send(const nav::DriveCommand& c, bool manual) {
  last_sent_ = c;
  last_manual_ = manual;
  ctx_.bus.Publish(msg::Drive{msg::NowMicros(), c, manual});
}

void ControllerModule::Say(const access::Announcement& a) { ctx_.Say(a); }

void ControllerModule::OnBase(const msg::Base& b) {
  base_ = b;
  const double age = msg::AgeS(b.t_us);
  // Only a base that is there delivers: a report that it is not (its port will not open, its
  // link is lost) keeps the stream as old as it was, so that each failed reconnect is not taken
  // for the base coming back.
  if (b.ready) facts_.base_s = Latest(facts_.base_s, ctx_.Now() - age);
  facts_.base_ready = b.ready;
  facts_.bump = b.bump;
  facts_.cliff = b.cliff;
  facts_.wheel_drop = b.wheel_drop;
  facts_.battery_percent = b.battery_percent;
  if (b.ready) Arm(base_deadline_, ctx_.config.safety.base_stale_s - age);
  // A hazard stops at once, not at the next period (the robot module has already stopped the
  // wheels; this keeps the controller's own command a stop too).
  Enforce();
}

void ControllerModule::OnTune(const msg::Tune& t) {
  // From the bus: checked again here, whoever sent it.
  const Tunable* tunable = FindTunable(t.name);
  if (!tunable) {
    ctx_.Warn("controller",
              "tuning refused: there is no live setting called \"" + t.name.substr(0, 40) + "\"");
    return;
  }
  if (const std::string why = TunableRefusal(*tunable, t.value); !why.empty()) {
    ctx_.Warn("controller", "tuning refused: " + why);
    return;
  }
  nav::ControlOptions o = controller_.options();
  tunable->set(o, t.value);
  if (const Status s = controller_.Retune(o); !s.ok()) {
    ctx_.Warn("controller", "tuning refused: " + s.message());
    return;
  }
  supervisor_.set_envelope(controller_.options().envelope);
  ctx_.Log("controller", "tuned " + tunable->name() + " (from the " + t.source.substr(0, 40) +
                             "); in the config file: [" + tunable->section + "] " +
                             TunableLine(*tunable, t.value));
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
    manual_until_s_ = ctx_.Now() + supervisor_.options().manual.hold_s;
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
      Say(access::WhyAnswer(controller_.state(), controller_.reason(), messages_, WaitingFor()));
      break;
    case UserAction::kStatus: {
      // What it is doing and why, the speed it is set to, the battery.
      const nav::GuideState st = controller_.state();
      const std::string state = st == nav::GuideState::kGuiding || st == nav::GuideState::kAvoiding
                                    ? messages_.Text(access::MessageId::kGuiding)
                                    : access::WhyAnswer(st, controller_.reason(), messages_,
                                                        WaitingFor())
                                          .text;
      const std::string battery =
          base_.battery_percent
              ? messages_.Format(access::MessageId::kBattery,
                                 {{"percent", std::to_string(*base_.battery_percent)}})
              : messages_.Text(access::MessageId::kBatteryUnknown);
      Say({messages_.Format(access::MessageId::kStatus,
                            {{"state", state},
                             {"speed", access::SpeedSetting::Words(speed_->value_mps(), messages_)},
                             {"battery", battery}}),
           access::Priority::kChatty,
           "status",
           "",
           {}});
      break;
    }
    case UserAction::kCheck:
      Say(device_voice_.Check(devices_seen_, messages_));
      break;
    case UserAction::kMute:  // The speech module's.
      break;
    case UserAction::kNextPlace:  // The route module's.
    case UserAction::kGoToPlace:
    case UserAction::kWhereAmI:
    case UserAction::kLouder:  // The speech module's.
    case UserAction::kQuieter:
      break;
    case UserAction::kTurnLeft:
    case UserAction::kTurnRight:
    case UserAction::kTurnAround: {
      // Issue 13. Stopped at the corridor's end, waiting to be told the way on, the answer is
      // also the start (unless only the dead-man switch may start it).
      const bool at_end = !moving && controller_.reason() == nav::GuideReason::kCorridorEnds;
      nav::TurnEvent e = nav::TurnEvent::kTurningAround;
      if (u.action == UserAction::kTurnAround) {
        controller_.RequestTurnAround();
      } else {
        e = controller_.RequestTurn(u.action == UserAction::kTurnLeft ? nav::Side::kLeft
                                                                      : nav::Side::kRight);
      }
      ctx_.Log("controller", nav::ToString(e));
      const access::Feedback f = access::ForTurnEvent(e, messages_);
      if (f.speech) Say(*f.speech);
      if (f.haptic) ctx_.bus.Publish(msg::Haptic{msg::NowMicros(), *f.haptic});
      if (at_end && e != nav::TurnEvent::kCancelled && !ctx_.config.handle.deadman) {
        pending_ = nav::UserCommand::kStart;
      }
      break;
    }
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
  return supervisor_.Manual(now, facts_, ToDirection(*manual_), manual_until_s_, false).command;
}

void ControllerModule::Tick() {
  timer_.async_wait([this](const boost::system::error_code& e) {
    if (e || stopped_) return;
    timer_.expires_at(timer_.expiry() + Seconds(ctx_.config.control.period_s));
    const double now = ctx_.Now();
    const nav::SupervisorReport report = supervisor_.Update(now, facts_);
    Report(report);
    SayDevices(now, report);
    nav::ControlInputs in;
    in.vision_deviation = deviation_;
    in.points_in_robot_frame = facts_.points_in_robot_frame;
    in.scan_count = scans_;
    in.scan_pose = scan_pose_;
    in.events = report.events;
    if (facts_.base_s) {
      in.odometry_yaw_rad = base_.yaw_rad;
      in.odometry_xy_m = cv::Point2d(base_.x_m, base_.y_m);
    }
    if (report.ready && !report.became_ready) {
      in.events.command = pending_;
      pending_ = nav::UserCommand::kNone;
    }
    if (report.became_ready) {
      Say({messages_.Text(access::MessageId::kReady), access::Priority::kNormal, "ready", "", {}});
      ctx_.Log("controller", "ready");
    }
    if (report.autostart) in.events.command = nav::UserCommand::kStart;
    const nav::ControlOutput out = controller_.Update(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(now)),
        in);
    const bool moving =
        out.state == nav::GuideState::kGuiding || out.state == nav::GuideState::kAvoiding;
    const auto manual = moving ? std::nullopt : ManualCommand(now);
    if (!manual && manual_ && now > manual_until_s_) manual_.reset();
    // Whatever is proposed, the supervisor has the last word.
    const nav::GateDecision d =
        supervisor_.Gate(now, facts_, manual ? *manual : out.command, manual.has_value());
    Send(d.command, manual.has_value());

    msg::Status s;
    s.t_us = msg::NowMicros();
    s.state = out.state;
    s.reason = controller_.reason();
    s.set_speed_mps = speed_->value_mps();
    s.speed_mps = out.speed_mps;
    s.heading_error_rad = out.heading_error_rad;
    s.curvature_per_m = out.curvature_per_m;
    s.envelope_points = out.envelope.points_inside;
    s.single_file = out.single_file;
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
    if (out.turn_event) {
      // Logged by name: the simulator's report counts the turns from these lines.
      ctx_.Log("controller", nav::ToString(*out.turn_event));
      const access::Feedback f = access::ForTurnEvent(*out.turn_event, messages_);
      if (f.speech) Say(*f.speech);
      if (f.haptic) ctx_.bus.Publish(msg::Haptic{msg::NowMicros(), *f.haptic});
    }
    if (out.way_event) {
      ctx_.Log("controller", nav::ToString(*out.way_event));
      const access::Feedback f = access::ForWayEvent(*out.way_event, messages_);
      if (f.speech) Say(*f.speech);
      if (f.haptic) ctx_.bus.Publish(msg::Haptic{msg::NowMicros(), *f.haptic});
    }
    ctx_.bus.Publish(std::move(s));
    Tick();
  });
}

}  // namespace idog::app
