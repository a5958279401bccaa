#include "nav_core/guide_controller.hpp"

#include <algorithm>
#include <cmath>

namespace idog::nav {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

Status ControlOptions::Validate() const {
  if (!(period_s > 0.005 && period_s <= 1.0)) {
    return Status::Error("control option 'period_s' must be between 0.005 and 1 s");
  }
  if (!(max_speed_mps > 0 && max_speed_mps <= 0.5)) {
    return Status::Error("control option 'max_speed_mps' must be more than 0 and at most 0.5");
  }
  if (!(set_speed_mps > 0 && set_speed_mps <= max_speed_mps)) {
    return Status::Error(
        "control option 'set_speed_mps' must be more than 0 and at most "
        "max_speed_mps");
  }
  if (!(accel_mps2 > 0 && accel_mps2 <= 2)) {
    return Status::Error("control option 'accel_mps2' must be more than 0 and at most 2");
  }
  if (!(camera_hfov_deg > 10 && camera_hfov_deg < 170)) {
    return Status::Error("control option 'camera_hfov_deg' must be between 10 and 170");
  }
  if (!(vision_weight >= 0 && vision_weight <= 1)) {
    return Status::Error("control option 'vision_weight' must be 0 to 1");
  }
  if (!(lookahead_m > 0.1)) return Status::Error("control option 'lookahead_m' must be > 0.1 m");
  if (!(max_curvature_per_m > 0)) {
    return Status::Error("control option 'max_curvature_per_m' must be more than 0");
  }
  if (!(spin_speed_mps > 0 && spin_speed_mps <= 0.5)) {
    return Status::Error("control option 'spin_speed_mps' must be more than 0 and at most 0.5");
  }
  if (!(max_resume_turn_deg > 0 && max_resume_turn_deg <= max_escape_turn_deg)) {
    return Status::Error(
        "control option 'max_resume_turn_deg' must be more than 0 and at most "
        "max_escape_turn_deg");
  }
  if (const Status s = pid.Validate(); !s.ok()) return s;
  return envelope.Validate();
}

const char* ToString(HeadingSource source) {
  switch (source) {
    case HeadingSource::kNone:
      return "none";
    case HeadingSource::kVision:
      return "vision";
    case HeadingSource::kWalls:
      return "walls";
    case HeadingSource::kFused:
      return "vision+walls";
  }
  return "?";
}

GuideController::GuideController(const ControlOptions& options)
    : options_(options), machine_(options.state), pid_([&] {
        PidOptions p = options.pid;
        p.output_min = -options.max_curvature_per_m;
        p.output_max = options.max_curvature_per_m;
        return p;
      }()) {}

ControlOutput GuideController::Update(std::chrono::nanoseconds now, const ControlInputs& in) {
  ControlOutput out;
  const double dt = last_
                        ? std::clamp(std::chrono::duration<double>(now - *last_).count(), 0.0, 1.0)
                        : options_.period_s;
  last_ = now;

  // The envelope at the speed it moves at; while avoiding (stopped), at the speed it would
  // resume at, so that it resumes only when it can go on, not to creep in and stop again.
  const double envelope_speed = machine_.state() == GuideState::kAvoiding
                                    ? std::min(options_.set_speed_mps, options_.max_speed_mps)
                                    : speed_mps_;
  out.envelope = EvaluateEnvelope(in.points_in_robot_frame, envelope_speed, options_.envelope);
  out.corridor = EstimateCorridor(in.points_in_robot_frame, options_.walls);

  // The corridor's direction relative to the robot (+ = to the left). A VP right of the
  // principal point (deviation > 128) means the corridor runs to the right.
  std::optional<double> vision;
  if (in.vision_deviation) {
    const double t = std::tan(options_.camera_hfov_deg * kPi / 360.0);
    vision = -std::atan((*in.vision_deviation - 127.5) / 127.5 * t);
  }
  const std::optional<double> walls = out.corridor.heading_rad;
  if (vision && walls) {
    out.source = HeadingSource::kFused;
    out.heading_error_rad =
        options_.vision_weight * *vision + (1 - options_.vision_weight) * *walls;
  } else if (vision) {
    out.source = HeadingSource::kVision;
    out.heading_error_rad = *vision;
  } else if (walls) {
    out.source = HeadingSource::kWalls;
    out.heading_error_rad = *walls;
  }
  double lateral = 0;
  if (out.corridor.centre_offset_m) {
    const double max_lateral = options_.max_lateral_deg * kPi / 180.0;
    lateral = std::clamp(
        std::atan(options_.centering_gain * *out.corridor.centre_offset_m / options_.lookahead_m),
        -max_lateral, max_lateral);
    const double align = options_.align_first_deg * kPi / 180.0;
    lateral *= std::clamp(1.0 - std::abs(out.heading_error_rad) / align, 0.0, 1.0);
  }
  out.error_rad = out.heading_error_rad + lateral;

  GuideEvents events = in.events;
  events.envelope_occupied = out.envelope.occupied;
  if (machine_.state() == GuideState::kAvoiding && avoid_start_yaw_ && in.odometry_yaw_rad) {
    const double turned =
        std::abs(std::remainder(*in.odometry_yaw_rad - *avoid_start_yaw_, 2 * kPi));
    events.escape_turn_exhausted = turned > options_.max_escape_turn_deg * kPi / 180.0;
    // Clear only when turned away from the line of travel: not a way on; keep turning.
    if (turned > options_.max_resume_turn_deg * kPi / 180.0) events.envelope_occupied = true;
  }
  events.heading_available = out.source != HeadingSource::kNone;
  out.transition = machine_.Update(now, events);
  out.state = machine_.state();
  if (out.transition && out.state == GuideState::kAvoiding &&
      out.envelope.centroid_in_robot_frame) {
    // Turn away from the obstacle: spin right when it is on the left.
    spin_left_ = out.envelope.centroid_in_robot_frame->y <= 0;
  }
  if (out.transition && out.state == GuideState::kAvoiding) avoid_start_yaw_ = in.odometry_yaw_rad;

  switch (out.state) {
    case GuideState::kGuiding: {
      out.curvature_per_m = pid_.Update(now, out.error_rad);
      const double slow =
          std::clamp(1.0 - 0.7 * std::abs(out.error_rad) / options_.slow_turn_error_rad, 0.3, 1.0);
      const double target = std::min(options_.set_speed_mps, options_.max_speed_mps) * slow;
      const double step = options_.accel_mps2 * dt;
      speed_mps_ = std::clamp(target, speed_mps_ - step, speed_mps_ + step);
      out.command = DriveFromCurvature(speed_mps_, out.curvature_per_m);
      break;
    }
    case GuideState::kAvoiding: {
      // Paper 3.4: the error is pushed to its bound, away from the centroid, and the forward
      // speed is bang-bang: zero while the envelope is occupied. The brake is at once and held
      // (issue 11: a ramp down from the guiding speed sent forward arcs into the obstacle for
      // half a second after the first stop); the robot spins in place until it clears.
      pid_.Reset();
      speed_mps_ = 0;
      out.curvature_per_m = (spin_left_ ? 1 : -1) * options_.max_curvature_per_m;
      out.error_rad = (spin_left_ ? 1 : -1) * kPi / 2;
      out.command = Spin(options_.spin_speed_mps, spin_left_);
      break;
    }
    case GuideState::kIdle:
    case GuideState::kPaused:
    case GuideState::kFault:
      // A stop is a stop: velocity 0 at once (DESIGN.md, safety rules).
      pid_.Reset();
      speed_mps_ = 0;
      out.command = DriveCommand::Stop();
      break;
  }
  out.speed_mps = speed_mps_;
  return out;
}

}  // namespace idog::nav
