#include "nav_core/safety/supervisor.hpp"

namespace idog::nav {

const char* ToString(Stream stream) {
  switch (stream) {
    case Stream::kCamera:
      return "camera";
    case Stream::kLaser:
      return "laser";
    case Stream::kBase:
      return "robot base";
    case Stream::kHandle:
      return "handle";
  }
  return "?";
}

const char* ToString(Veto veto) {
  switch (veto) {
    case Veto::kNone:
      return "none";
    case Veto::kHazard:
      return "a bumper, cliff or wheel-drop sensor is active";
    case Veto::kStale:
      return "a sensor has stopped reporting";
    case Veto::kEnvelope:
      return "something is inside the safety envelope";
    case Veto::kBlind:
      return "no laser scan yet";
    case Veto::kGuiding:
      return "guiding: stop first";
    case Veto::kTooClose:
      return "something is too close ahead";
    case Veto::kNotHeld:
      return "the key was released";
  }
  return "?";
}

Status SupervisorOptions::Validate() const {
  auto in = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  if (!in(camera_stale_s, 0.1, 5)) return Status::Error("'camera_stale_s' must be 0.1 to 5 s");
  if (!in(lidar_stale_s, 0.1, 5)) return Status::Error("'lidar_stale_s' must be 0.1 to 5 s");
  if (!in(base_stale_s, 0.05, 5)) return Status::Error("'base_stale_s' must be 0.05 to 5 s");
  if (!in(handle_stale_s, 0.3, 10)) return Status::Error("'handle_stale_s' must be 0.3 to 10 s");
  if (!(battery_low_percent >= 1 && battery_low_percent <= 50 &&
        battery_ok_percent > battery_low_percent && battery_ok_percent <= 100)) {
    return Status::Error("battery thresholds must be 1 <= low <= 50 < ok <= 100");
  }
  if (!in(manual.forward_mps, 0.05, 0.3) || !in(manual.back_mps, 0.05, 0.3) ||
      !in(manual.spin_mps, 0.05, 0.3) || !in(manual.hold_s, 0.1, 2) || !(manual.clear_m >= 0.2)) {
    return Status::Error("the arrow-key override's speeds must be 0.05 to 0.3 m/s");
  }
  return envelope.Validate();
}

bool Supervisor::Stale(Stream s, double now_s, const SupervisorInputs& in) const {
  switch (s) {
    case Stream::kCamera:
      return in.camera_s && now_s - *in.camera_s > options_.camera_stale_s;
    case Stream::kLaser:
      return in.laser_s && now_s - *in.laser_s > options_.lidar_stale_s;
    case Stream::kBase:
      // Once ready, a base that says it is not (its link lost or silent) is as stale as one
      // that has stopped reporting.
      return in.base_s &&
             (now_s - *in.base_s > options_.base_stale_s || (ready_ && !in.base_ready));
    case Stream::kHandle:
      return in.handle_s && now_s - *in.handle_s > options_.handle_stale_s;
  }
  return false;
}

SupervisorReport Supervisor::Update(double now_s, const SupervisorInputs& in) {
  SupervisorReport r;
  for (std::size_t i = 0; i < kStreams.size(); ++i) {
    const bool stale = Stale(kStreams[i], now_s, in);
    if (stale && !stale_[i]) r.lost.push_back(kStreams[i]);
    if (!stale && stale_[i]) r.back.push_back(kStreams[i]);
    stale_[i] = r.stale[i] = stale;
  }
  // The handle is the user's way to stop: once it has been heard, its silence stops guiding as
  // if the user had pressed stop.
  const bool handle_stale = r.stale[static_cast<std::size_t>(Stream::kHandle)];
  r.handle_stop = handle_stale && !handle_silent_;
  handle_silent_ = handle_stale;

  const bool all = in.camera_s && in.laser_s && in.base_s && in.base_ready;
  r.became_ready = all && !ready_;
  if (all) ready_ = true;
  r.ready = ready_;
  r.autostart = r.became_ready && options_.autostart;

  if (in.battery_percent) {
    if (*in.battery_percent <= options_.battery_low_percent && !battery_low_said_) {
      battery_low_said_ = true;
      r.battery_low = true;
    }
    if (*in.battery_percent >= options_.battery_ok_percent) battery_low_said_ = false;
  }

  r.events.bumper = in.bump;
  r.events.cliff = in.cliff;
  r.events.wheel_drop = in.wheel_drop;
  r.events.camera_stale = r.stale[static_cast<std::size_t>(Stream::kCamera)];
  r.events.lidar_stale = r.stale[static_cast<std::size_t>(Stream::kLaser)];
  r.events.base_stale = r.stale[static_cast<std::size_t>(Stream::kBase)];
  return r;
}

GateDecision Supervisor::Gate(double now_s, const SupervisorInputs& in,
                              const DriveCommand& proposed, bool manual) const {
  if (proposed.IsStop()) return {proposed, Veto::kNone};  // A stop is always safe.
  if (in.hazard()) return {DriveCommand::Stop(), Veto::kHazard};
  for (const Stream s : kStreams) {
    if (manual && (s == Stream::kCamera || s == Stream::kLaser)) continue;
    if (Stale(s, now_s, in)) return {DriveCommand::Stop(), Veto::kStale};
  }
  const double forward = ToBodyVelocity(proposed).forward_mps;
  if (forward > 0.005) {
    if (!in.laser_s || Stale(Stream::kLaser, now_s, in)) {
      return {DriveCommand::Stop(), Veto::kBlind};
    }
    // The brake (paper 3.3): the envelope at the speed asked for. Held for as long as anything
    // is inside: every command passes here, the guide's next period included.
    if (EvaluateEnvelope(in.points_in_robot_frame, forward, options_.envelope).occupied) {
      return {DriveCommand::Stop(), Veto::kEnvelope};
    }
  }
  return {proposed, Veto::kNone};
}

GateDecision Supervisor::Manual(double now_s, const SupervisorInputs& in, Direction direction,
                                double held_until_s, bool guiding) const {
  if (guiding) return {DriveCommand::Stop(), Veto::kGuiding};
  if (now_s > held_until_s) return {DriveCommand::Stop(), Veto::kNotHeld};
  if (in.hazard()) return {DriveCommand::Stop(), Veto::kHazard};
  const ManualOptions& m = options_.manual;
  DriveCommand c;
  switch (direction) {
    case Direction::kForward:
      // Never blind: without a fresh scan there is no way to know what is ahead.
      if (!in.laser_s || now_s - *in.laser_s > options_.lidar_stale_s) {
        return {DriveCommand::Stop(), Veto::kBlind};
      }
      if (EvaluateEnvelope(in.points_in_robot_frame, m.forward_mps, options_.envelope).nearest_m <
          m.clear_m) {
        return {DriveCommand::Stop(), Veto::kTooClose};
      }
      c = DriveFromCurvature(m.forward_mps, 0);
      break;
    case Direction::kBack:
      c = DriveFromCurvature(-m.back_mps, 0);
      break;
    case Direction::kLeft:
      c = Spin(m.spin_mps, true);
      break;
    case Direction::kRight:
      c = Spin(m.spin_mps, false);
      break;
  }
  return Gate(now_s, in, c, true);
}

BaseGuard::Applied BaseGuard::OnDrive(double now_s, const DriveCommand& command, bool hazard) {
  Applied a;
  last_drive_s_ = now_s;
  a.resumed = stopped_;
  stopped_ = false;
  if (hazard && !command.IsStop()) {
    a.command = DriveCommand::Stop();
    a.refused = true;
    return a;
  }
  a.command = command;
  return a;
}

bool BaseGuard::WatchdogExpired(double now_s, double* silent_s) {
  const double silent = now_s - last_drive_s_;
  if (silent_s) *silent_s = silent;
  if (stopped_ || silent <= watchdog_s_) return false;
  stopped_ = true;
  return true;
}

}  // namespace idog::nav
