#include "nav_core/guide/guide_controller.hpp"
#include "nav_core/common/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace idog::nav {
namespace {
// Passing steers for its target across the corridor over this distance ahead.
// Kept between the envelope's corner and a wall when turning toward it while passing.
constexpr double kWallAngleMarginM = 0.10;
constexpr double kDodgeLookaheadM = 0.4;  // Getting out of someone's way: sooner.
// People walking are kept out of the plans in the free space where they will be this long.
constexpr double kSweepHorizonS = 2.0;
// After a look in the free space that found no way, the next one once this long has passed
// or the robot has moved this far.
constexpr double kFreeSpaceLookAgainS = 0.5;
constexpr double kFreeSpaceLookAgainM = 0.1;
// Passing begins when the way past lies this far from the line, and ends back within the
// second of it; no room for this long is waiting (debounced, so that nothing is said twice).
constexpr double kPassBeginM = 0.15;
constexpr double kPassEndM = 0.08;
constexpr double kNoGapWaitS = 0.3;
// A way past on a new side is said when it has been the choice this long.
constexpr double kAnnounceHoldS = 0.6;
// A pass on the side last said, begun again within this distance along of where that was said,
// is the same thing: not said again.
constexpr double kPassSaidAgainM = 1.5;
// Held below this speed and turned more than kAlignRad from the way to go: turn on the spot.
constexpr double kCreepMps = 0.02;
// Held short: slower than this, or within kHeldNearM of where it would stop.
constexpr double kHeldMps = 0.05;
constexpr double kHeldNearM = 0.3;
constexpr double kAlignRad = DegToRad(10.0);
// A wall not fitted for a moment is remembered this long.
constexpr double kWallMemoryS = 5.0;
// A wall fit is the corridor's only when it runs within this of the corridor's direction.
constexpr double kWallAgreeRad = DegToRad(6.0);
// Vision and the walls correct the held corridor direction only while the robot is turned
// less than this from it.
constexpr double kSureHeadingRad = DegToRad(15.0);
// The held corridor direction moves this share of the way to what is seen each period, on the
// line (and at a bend while passing).
constexpr double kFollowGain = 0.2;
// Single file ends once a way with room for the user beside has held this far: the user behind
// is past the narrow place too (it follows about 0.75 m back), with a step to spare.
constexpr double kBesideAgainM = 1.5;
// Told to follow behind, the user takes a moment to do so: the robot creeps meanwhile (not
// standing, which would turn it on the spot toward its way and swing the user round).
constexpr double kFallInS = 1.5;
constexpr double kFallInMps = 0.05;
// The user's room beside the robot is looked at along its next stretch: as far as the robot goes
// at the set speed while the user hears and falls in behind, and a step more.
constexpr double kUserLookStepM = 0.2;
// The grid's nearest mark of a wall lies in front of its face by the laser's noise (the
// nearest of many returns at the URG-04LX's 10 mm) and up to a cell: the user's room is taken
// for too little only this much short of the least, and for enough again at the least (so
// that a jamb passed at the limit does not send the user back and forth either).
constexpr double kUserRoomSlackM = 0.03;
// After single file, the user is taken to be behind the robot or on their way beside it for
// this long: they hear "beside me again" and walk round (about 1 s to act, 2 s to step).
constexpr std::chrono::nanoseconds kUserBackBeside = std::chrono::seconds(4);

double Seconds(std::chrono::nanoseconds d) { return std::chrono::duration<double>(d).count(); }

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
}  // namespace

Status ControlOptions::Validate() const {
  if (!(period_s >= kPeriodRangeS.min && period_s <= kPeriodRangeS.max)) {
    return Status::Error("control option 'period_s' must be from " + Num(kPeriodRangeS.min) +
                         " to " + Num(kPeriodRangeS.max) + " s");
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
  if (!(camera_hfov_deg >= kCameraHfovRangeDeg.min && camera_hfov_deg <= kCameraHfovRangeDeg.max)) {
    return Status::Error("control option 'camera_hfov_deg' must be from " +
                         Num(kCameraHfovRangeDeg.min) + " to " + Num(kCameraHfovRangeDeg.max));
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
  const JunctionOptions& j = junctions;
  if (!(j.min_turn_width_m >= 0.6 && j.min_turn_width_m <= 5)) {
    return Status::Error("guide option 'min_turn_width_m' must be 0.6 to 5 m");
  }
  if (!(j.min_turn_depth_m >= 0.3 && j.min_turn_depth_m <= 5)) {
    return Status::Error("guide option 'min_turn_depth_m' must be 0.3 to 5 m");
  }
  if (!(j.announce_every_s >= 0 && j.announce_every_s <= 60)) {
    return Status::Error("guide option 'announce_every_s' must be 0 to 60 s");
  }
  if (!(j.turn_lead_m >= -1 && j.turn_lead_m <= 2) || !(j.end_stop_m >= 0.6 && j.end_stop_m <= 4) ||
      !(j.turned_deg > 1 && j.turned_deg <= 45)) {
    return Status::Error(
        "guide options: turn_lead_m must be -1 to 2 m, end_stop_m 0.6 to 4 m, turned_deg 1 to 45");
  }
  if (const Status s = pid.Validate(); !s.ok()) return s;
  if (const Status s = passing.Validate(); !s.ok()) return s;
  if (const Status s = grid.Validate(); !s.ok()) return s;
  if (const Status s = free_space.Validate(); !s.ok()) return s;
  if (const Status s = turn_round.Validate(); !s.ok()) return s;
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
      }()),
      grid_(options.grid) {}

Status GuideController::Retune(const ControlOptions& o) {
  ControlOptions next = options_;
  next.pid.kp = o.pid.kp;
  next.pid.ki = o.pid.ki;
  next.pid.kd = o.pid.kd;
  next.centering_gain = o.centering_gain;
  next.envelope = o.envelope;
  if (Status s = next.Validate(); !s.ok()) return s;
  options_ = next;
  pid_.set_gains(next.pid.kp, next.pid.ki, next.pid.kd);
  return Status::Ok();
}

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
  // What the guide sees of the world: every return but the user's own body (user_returns.hpp),
  // where the handle holds them, and anywhere behind while they follow or come back beside.
  // The envelope above takes everything: the user ahead of the robot brakes it too.
  if (single_file_) user_behind_until_ = now + kUserBackBeside;
  const UserZone zone = ZoneOfUser(options_.passing, ShapeOf(options_.envelope).radius_m,
                                   single_file_ || now < user_behind_until_);
  const std::vector<bool> users = UserReturns(in.points_in_robot_frame, zone);
  seen_.clear();
  user_seen_.clear();
  for (std::size_t i = 0; i < users.size(); ++i) {
    (users[i] ? user_seen_ : seen_).push_back(in.points_in_robot_frame[i]);
  }
  out.user_returns = static_cast<int>(user_seen_.size());
  out.corridor = EstimateCorridor(seen_, options_.walls);

  // The corridor's direction relative to the robot (+ = to the left). A VP right of the
  // principal point (deviation > 128) means the corridor runs to the right.
  std::optional<double> vision;
  if (in.vision_deviation) {
    const double t = std::tan(options_.camera_hfov_deg * std::numbers::pi / 360.0);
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
    // Toward the line of travel: the middle, or off it where the user needs the room.
    const double to_line = *out.corridor.centre_offset_m + LineShift(out.corridor);
    const double max_lateral = DegToRad(options_.max_lateral_deg);
    lateral = std::clamp(std::atan(options_.centering_gain * to_line / options_.lookahead_m),
                         -max_lateral, max_lateral);
    const double align = DegToRad(options_.align_first_deg);
    lateral *= std::clamp(1.0 - std::abs(out.heading_error_rad) / align, 0.0, 1.0);
  }
  out.error_rad = out.heading_error_rad + lateral;

  GuideEvents events = in.events;
  events.envelope_occupied = out.envelope.occupied;
  UpdateWay(now, in, dt, out, events);
  UpdateJunctions(now, out, events);
  UpdateTurnRound(now, out, events);
  // Said in the first period with nothing else to say about the way.
  if (single_file_event_ && !out.way_event) {
    out.way_event = single_file_event_;
    single_file_event_.reset();
  }
  if (round_move_ && turn_target_yaw_) {
    // All the way round: on the spot the round base turns within its own footprint and
    // nothing moves forward, so what the envelope holds ahead is not in the turn's way; round
    // the user, the turn stands while the envelope holds something (UpdateTurnRound). Avoiding
    // it would spin away, back against the turn, again and again (something a metre or so off
    // to one side ahead would make it give up as blocked), and swing the user with it. The gate
    // still refuses any forward command into it, and what stands ahead once it faces the new
    // way is met as ever.
    events.envelope_occupied = false;
  }
  if (way_ != WayState::kOnLine) {
    // Passing (or holding its lane while waiting): steer for the chosen place across the corridor,
    // at up to max_pass_deg to the corridor's direction, which stays the reference (the line of
    // travel is kept).
    const double max_pass =
        (out.pass.steep ? options_.passing.max_dodge_deg : options_.passing.max_pass_deg) *
        std::numbers::pi / 180.0;
    // Never pointing the envelope into a wall: toward a wall d away, at most the angle at
    // which the envelope's far corner (its length L at this speed, its half width w) stays
    // inside it, L sin(a) + w <= d - margin; parallel when there is no room at all (a random
    // world had it turn into a narrow gap so steeply that the envelope met the wall and it
    // spun there).
    const double reach = options_.envelope.LengthM(speed_mps_);
    const double half = options_.envelope.HalfWidthM();
    auto toward_wall = [&](const std::optional<double>& wall) {
      if (!wall) return max_pass;
      const double room = (std::abs(*wall) - half - kWallAngleMarginM) / reach;
      return std::clamp(std::asin(std::clamp(room, 0.0, 1.0)), 0.0, max_pass);
    };
    lateral = std::clamp(
        std::atan(out.pass.target_m / (out.pass.oncoming ? kDodgeLookaheadM : kPassSteerLookaheadM)),
        -toward_wall(out.pass.right_wall_m), toward_wall(out.pass.left_wall_m));
    out.error_rad = out.pass_heading_rad + lateral;
  }
  if (turn_target_yaw_) {
    // Turning: toward the new corridor's direction by odometry, nothing else.
    out.error_rad = WrapAngle(*turn_target_yaw_ - pose_.yaw_rad);
  }
  if (machine_.state() == GuideState::kAvoiding && avoid_start_yaw_ && in.odometry_yaw_rad) {
    const double turned = std::abs(WrapAngle(*in.odometry_yaw_rad - *avoid_start_yaw_));
    events.escape_turn_exhausted = turned > DegToRad(options_.max_escape_turn_deg);
    // Clear only when turned away from the line of travel: not a way on; keep turning.
    if (turned > DegToRad(options_.max_resume_turn_deg)) events.envelope_occupied = true;
  }
  // Near the corridor's end with the way on asked for and found, the end wall fills
  // the camera's view before the turn is due: odometry holds the corridor's direction for the
  // last metre or two, the laser watches the way, and the opening's middle or the end stop
  // makes the turn (at a sideways step in a corridor it would otherwise pause at "The corridor
  // ends" just before the turn asked for is due).
  const bool to_the_turn = out.source == HeadingSource::kNone && !turn_target_yaw_ &&
                           pending_turn_ && turn_at_ && corridor_yaw_ && events.corridor_end_near;
  if (to_the_turn && way_ == WayState::kOnLine) out.error_rad = out.pass_heading_rad;
  // Turning, the heading is odometry's toward the new corridor: the old one's vision and walls
  // are gone from view, the new one's not yet in it. Asked to turn round, the way on is the
  // corridor behind, by odometry (the end wall ahead may have filled the view).
  events.heading_available = out.source != HeadingSource::kNone || turn_target_yaw_.has_value() ||
                             to_the_turn || round_asked_;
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
      // Slower while turning onto the corridor's line; not while passing, whose turns are
      // chosen and bounded (max_pass_deg, max_curvature_per_m), and must be quick to get out
      // of someone's way.
      const double slow =
          way_ == WayState::kPassing
              ? 1.0
              : std::clamp(1.0 - 0.7 * std::abs(out.error_rad) / options_.slow_turn_error_rad, 0.3,
                           1.0);
      double target = std::min(std::min(options_.set_speed_mps, options_.max_speed_mps) * slow,
                               out.speed_limit_mps);
      if (round_asked_) target = std::min(target, options_.turn_round.look_speed_mps);
      const double step = options_.accel_mps2 * dt;
      speed_mps_ = std::clamp(target, speed_mps_ - step, speed_mps_ + step);
      out.command = DriveFromCurvature(speed_mps_, out.curvature_per_m);
      if (hold_for_user_ || round_held_) {
        // The user is stepping behind with something at their shoulder, or coming beside for
        // the turn round, or the turn round's rest has no room: no motion at all.
        speed_mps_ = 0;
        out.command = DriveCommand::Stop();
      } else if (round_move_) {
        // All the way round, the way chosen for the user's room (turn_round.hpp): round them,
        // or on the spot.
        if (round_move_->centre_m == 0) {
          speed_mps_ = 0;
          out.command = Spin(options_.spin_speed_mps, round_move_->left);
        } else {
          // At the turn's own speed: its room was looked at along the circle (turn_round.hpp);
          // the way past's limit is for what stands ahead along the corridor.
          const double v = options_.turn_round.speed_mps;
          speed_mps_ = std::clamp(v, speed_mps_ - step, speed_mps_ + step);
          out.curvature_per_m = 1.0 / round_move_->centre_m;
          out.command = DriveFromCurvature(speed_mps_, out.curvature_per_m);
        }
      } else if (round_asked_ && round_approach_) {
        // Asked to turn round, no room here: along the short arc to where there is.
        speed_mps_ = std::clamp(target, speed_mps_ - step, speed_mps_ + step);
        out.curvature_per_m = round_approach_->curvature_per_m;
        out.command = DriveFromCurvature(speed_mps_, out.curvature_per_m);
      } else if (speed_mps_ < kCreepMps && target < kCreepMps &&
                 std::abs(out.error_rad) > kAlignRad) {
        // Held short by what is ahead while turned from the way it must go: turn on the
        // spot (no forward motion) to face it, rather than stand turned forever.
        speed_mps_ = 0;
        out.command = Spin(options_.spin_speed_mps, out.error_rad > 0);
      }
      break;
    }
    case GuideState::kAvoiding: {
      // Paper 3.4: the error is pushed to its bound, away from the centroid, and the forward
      // speed is bang-bang: zero while the envelope is occupied. The brake is at once and held
      // (a ramp down from the guiding speed sent forward arcs into the obstacle for
      // half a second after the first stop); the robot spins in place until it clears.
      pid_.Reset();
      speed_mps_ = 0;
      out.curvature_per_m = (spin_left_ ? 1 : -1) * options_.max_curvature_per_m;
      out.error_rad = (spin_left_ ? 1 : -1) * std::numbers::pi / 2;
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
  last_curvature_per_m_ = out.command.IsStop() ? 0 : out.curvature_per_m;
  return out;
}

double GuideController::LineShift(const CorridorEstimate& corridor) const {
  if (!corridor.left || !corridor.right) return 0;
  const RobotShape shape = ShapeOf(options_.envelope);
  return UserRoomShift(corridor.left->offset_m - corridor.right->offset_m, shape, options_.passing);
}

void GuideController::UpdateSingleFile(std::chrono::nanoseconds now, bool guiding,
                                       ControlOutput& out) {
  // Single file from the first way past with no room for the user beside, said once; beside
  // again once ways with room have held for kBesideAgainM. Slowly meanwhile (the user follows
  // a step behind, where they cannot see what the robot passes), but for getting out of the way
  // of someone coming: slower, it would cross their path later.
  if (round_move_ || now < round_calling_until_) {
    // Turning round, or calling the user beside for it: the way round was chosen for their room
    // beside all the way (turn_round.hpp); the way ahead is not where they go.
    falling_in_ = hold_for_user_ = false;
    out.single_file = single_file_;
    return;
  }
  const double travelled = std::hypot(pose_.x_m - beside_from_.x, pose_.y_m - beside_from_.y);
  // The user's own room, from what stands still beside their way (jambs, pillars, an irregular
  // wall the fit smooths over): too little ahead, and they are asked behind before they get there.
  // Only as far as the robot can go: short of what stands across its own lane it stops anyway
  // (and the user behind the handle with it).
  const double stop_at = StopShortM(ShapeOf(options_.envelope), options_.passing);
  const double can_go = std::max(0.0, out.pass.free_ahead_m - stop_at);
  const double look =
      std::min(kUserLookStepM + std::max(speed_mps_, options_.set_speed_mps) * kFallInS, can_go);
  out.user_room = guiding ? LookAtUserRoom(look) : UserRoom{};
  const double least = options_.passing.min_clearance_m;
  const bool user_tight = out.user_room.clearance_m < least - kUserRoomSlackM;
  const bool user_roomy = out.user_room.clearance_m >= least;
  if (guiding && ((out.pass.gap && out.pass.single_file) || user_tight)) {
    if (!single_file_) {
      single_file_event_ = WayEvent::kSingleFile;
      single_file_since_ = now;
    }
    single_file_ = true;
    beside_ok_ = false;
  } else if (single_file_ && guiding && out.pass.gap && !out.pass.single_file && !user_roomy) {
    beside_ok_ = false;  // The way has room, the user's place beside it not yet.
  } else if (single_file_ && guiding && out.pass.gap && !out.pass.single_file) {
    if (!beside_ok_) {
      beside_ok_ = true;
      beside_from_ = Here();
    } else if (travelled >= kBesideAgainM) {
      single_file_ = false;
      beside_ok_ = false;
      single_file_event_ = WayEvent::kBesideAgain;
    }
  }
  falling_in_ = single_file_ && !out.pass.oncoming && Seconds(now - single_file_since_) < kFallInS;
  // Where even the creep would bring the user too near (a jamb at their shoulder), the robot
  // stands still, not turning either, until they are behind it.
  hold_for_user_ = guiding && falling_in_ &&
                   LookAtUserRoom(std::min(kFallInMps * kFallInS + kUserLookStepM / 4, can_go))
                           .clearance_m < least;
  if (single_file_ && !out.pass.oncoming) {
    out.speed_limit_mps =
        std::min(out.speed_limit_mps, falling_in_ ? kFallInMps : options_.passing.narrow_speed_mps);
  }
  out.single_file = single_file_;
}

UserRoom GuideController::LookAtUserRoom(double ahead) const {
  // Along the way the robot is steering and straight on (the next periods may steer either).
  const double within = options_.passing.min_clearance_m + kUserRoomSlackM;
  const UserRoom steered = UserRoomAlong(grid_, pose_, last_curvature_per_m_, ahead,
                                         options_.passing, within);
  const UserRoom straight = UserRoomAlong(grid_, pose_, 0, ahead, options_.passing, within);
  return steered.clearance_m <= straight.clearance_m ? steered : straight;
}

void GuideController::ResetWay() {
  way_ = WayState::kOnLine;
  pass_side_ = PassSide::kNone;
  pending_side_ = PassSide::kNone;
  last_said_side_ = PassSide::kNone;
  no_gap_since_.reset();
  waiting_for_person_ = false;
  said_waiting_ = false;
  said_narrow_ = false;
  one_at_a_time_going_ = false;
  narrow_going_ = false;
  free_space_going_ = false;
  last_target_from_line_m_.reset();
  from_line_m_ = 0;
  corridor_yaw_.reset();
  seen_steady_.Clear();
  wall_at_[0].reset();
  wall_at_[1].reset();
}

void GuideController::UpdateWay(std::chrono::nanoseconds now, const ControlInputs& in, double dt,
                                ControlOutput& out, GuideEvents& events) {
  // Where the robot is: the base's odometry, or dead reckoning from what was commanded.
  if (in.odometry_yaw_rad) {
    pose_.yaw_rad = *in.odometry_yaw_rad;
  } else {
    pose_.yaw_rad += speed_mps_ * last_curvature_per_m_ * dt;
  }
  if (in.odometry_xy_m) {
    pose_.x_m = in.odometry_xy_m->x;
    pose_.y_m = in.odometry_xy_m->y;
  } else {
    pose_.x_m += speed_mps_ * std::cos(pose_.yaw_rad) * dt;
    pose_.y_m += speed_mps_ * std::sin(pose_.yaw_rad) * dt;
  }
  // The corridor's direction in the odometry frame: followed while on the line, held (only
  // slowly corrected) while passing, so that the way past is planned and steered by odometry,
  // which has no lag, against a reference that turning does not disturb.
  const bool measured = out.source != HeadingSource::kNone;
  if (measured && !turn_target_yaw_) {
    const double seen = pose_.yaw_rad + out.heading_error_rad;
    if (!corridor_yaw_) {
      corridor_yaw_ = seen;
    } else {
      // Turned far from the corridor (passing), vision and the wall fits are least sure.
      const double off = std::abs(WrapAngle(*corridor_yaw_ - pose_.yaw_rad));
      const double gain = way_ == WayState::kOnLine ? kFollowGain
                          : off < kSureHeadingRad   ? 0.02
                                                    : 0.0;
      *corridor_yaw_ += gain * WrapAngle(seen - *corridor_yaw_);
      // But where what is seen holds still while the robot goes round things, the corridor has
      // bent, and the held direction follows it (steady_bearing.hpp: crossing a bend while
      // going round furniture, the direction from before the bend would lead on past it).
      seen_steady_.Add(Seconds(now), seen);
      if (way_ != WayState::kOnLine) {
        if (const std::optional<double> steady = seen_steady_.Steady(Seconds(now))) {
          const double bent = WrapAngle(*steady - *corridor_yaw_);
          if (std::abs(bent) > kSureHeadingRad) *corridor_yaw_ += kFollowGain * bent;
        }
      }
      // Except where both walls are fitted and run together, away from the held direction:
      // that is the corridor bending, not a short piece of wall seen askew, and the held
      // direction follows them (the direction from before a bend steers into its corner).
      const std::optional<WallFit>& l = out.corridor.left;
      const std::optional<WallFit>& r = out.corridor.right;
      if (way_ != WayState::kOnLine && l && r &&
          std::abs(l->angle_rad - r->angle_rad) < kWallAgreeRad) {
        const double walls = pose_.yaw_rad + *out.corridor.heading_rad;  // Their mean.
        if (std::abs(WrapAngle(walls - *corridor_yaw_)) > kWallAgreeRad) {
          *corridor_yaw_ += kFollowGain * WrapAngle(walls - *corridor_yaw_);
        }
      }
    }
  }
  // Turning, the old corridor's directions are not the new one's.
  if (turn_target_yaw_) seen_steady_.Clear();
  const double heading =
      corridor_yaw_ ? WrapAngle(*corridor_yaw_ - pose_.yaw_rad) : out.heading_error_rad;
  out.pass_heading_rad = heading;
  // The scan's returns where they are now, from the robot as it is now.
  std::vector<cv::Point2d> points = seen_;
  std::vector<cv::Point2d> user_points = user_seen_;
  if (in.scan_pose && in.odometry_xy_m && in.odometry_yaw_rad) {
    for (cv::Point2d& p : points) p = pose_.ToRobot(in.scan_pose->ToWorld(p));
    for (cv::Point2d& p : user_points) p = pose_.ToRobot(in.scan_pose->ToWorld(p));
  }
  // The walls, remembered where a fit is missing for a moment (turned to pass, the far wall
  // leaves the window the fit looks in): a point on each and the direction it ran, in the
  // odometry frame, measured from where the robot is now (a coordinate across the corridor
  // from odometry's origin moved by that distance times each correction of the direction).
  const double cy = corridor_yaw_.value_or(pose_.yaw_rad);
  const cv::Point2d across(-std::sin(cy), std::cos(cy));  // To the left.
  CorridorEstimate walls_seen = out.corridor;
  std::optional<WallFit>* fits[2] = {&walls_seen.left, &walls_seen.right};
  for (int side = 0; side < 2; ++side) {
    // A fit that does not run along the corridor is not its wall (turned to pass, the fit
    // window holds only a short piece of it, or an obstacle's side).
    if (*fits[side] && corridor_yaw_ &&
        std::abs(WrapAngle((*fits[side])->angle_rad - heading)) > kWallAgreeRad) {
      fits[side]->reset();
    }
    if (*fits[side]) {
      wall_at_[side] = Here() + across * (*fits[side])->offset_m;
      wall_yaw_[side] = cy;
      wall_seen_[side] = now;
    } else if (wall_at_[side] && Seconds(now - wall_seen_[side]) < kWallMemoryS) {
      // The wall as it was seen: through that point, along the corridor's direction then.
      const cv::Point2d n(-std::sin(wall_yaw_[side]), std::cos(wall_yaw_[side]));
      WallFit w;
      w.offset_m = n.dot(*wall_at_[side] - Here());
      w.angle_rad = WrapAngle(wall_yaw_[side] - pose_.yaw_rad);
      *fits[side] = w;
    }
  }
  const std::vector<bool> walls = WallReturns(points, walls_seen, options_.passing.wall_band_m);
  const bool new_scan = in.scan_count == 0 || in.scan_count != last_scan_ ||
                        owners_.size() != seen_.size();
  if (new_scan) {
    owners_ = tracker_.Update(Seconds(now), pose_, points, walls);
    last_scan_ = in.scan_count;
  }
  const std::vector<int>& owners = owners_;
  std::vector<bool> moving;
  for (const Track& t : tracker_.tracks()) moving.push_back(tracker_.Moving(t));
  if (new_scan) {
    // The free space: people walking are swept along their way, not marked where they are.
    std::vector<bool> walking(points.size(), false);
    for (std::size_t i = 0; i < points.size() && i < owners.size(); ++i)
      walking[i] = owners[i] >= 0 && moving[static_cast<std::size_t>(owners[i])];
    std::vector<MovingBody> people;
    for (std::size_t k = 0; k < moving.size(); ++k) {
      const Track& t = tracker_.tracks()[k];
      if (moving[k]) people.push_back({t.position_m, t.velocity_mps, std::max(0.25, 0.5 * t.size_m)});
    }
    // The user's own returns, as a person's: their ray is free up to them and nothing is
    // marked there. Left out, their beams would count as finding nothing, and clear what the
    // grid remembers behind and under them (a bin the robot has just passed, where the user is
    // called to stand beside it).
    std::vector<cv::Point2d> all = points;
    all.insert(all.end(), user_points.begin(), user_points.end());
    walking.resize(all.size(), true);
    grid_.AddScan(Seconds(now), pose_.x_m, pose_.y_m, pose_.yaw_rad, all, walking);
    grid_.SweepPeople(people, kSweepHorizonS);
  }

  // The line of travel: the corridor's middle when both walls are known; else where the robot
  // was when it left the line, by dead reckoning across the corridor's direction.
  if (measured || corridor_yaw_) from_line_m_ += speed_mps_ * std::sin(-heading) * dt;
  if (walls_seen.left && walls_seen.right) {
    from_line_m_ =
        -0.5 * (walls_seen.left->offset_m + walls_seen.right->offset_m) - LineShift(walls_seen);
  } else if (way_ == WayState::kOnLine) {
    from_line_m_ = 0;
  }

  const bool guiding = machine_.state() == GuideState::kGuiding;
  shut_ahead_ = false;
  if (!guiding && machine_.state() != GuideState::kAvoiding) ResetWay();
  PassInputs pin;
  pin.points = &points;
  pin.walls = &walls;
  pin.owners = &owners;
  pin.tracks = &tracker_.tracks();
  pin.moving = &moving;
  pin.pose = pose_;
  pin.corridor = walls_seen;
  pin.heading_rad = heading;
  pin.line_m = -from_line_m_;
  pin.speed_mps = speed_mps_;
  pin.previous_target_from_line_m = last_target_from_line_m_;
  pin.narrow_going = narrow_going_;
  pin.one_at_a_time_going = one_at_a_time_going_;
  pin.free_space_going = free_space_going_;
  // Where a look in the free space found no way, the next is a while later unless the robot
  // has moved (each look costs a millisecond or two; standing before a blocked way, every
  // period would look at the same scene).
  pin.free_space_allowed = !free_space_none_at_ ||
                           Seconds(now - free_space_none_since_) >= kFreeSpaceLookAgainS ||
                           std::hypot(pose_.x_m - free_space_none_at_->x,
                                      pose_.y_m - free_space_none_at_->y) >= kFreeSpaceLookAgainM;
  pin.grid = guiding ? &grid_ : nullptr;  // Planned in only while guiding.
  pin.free_space = &options_.free_space;
  pin.stopping = options_.envelope.Stopping();
  pin.set_speed_mps = std::min(options_.set_speed_mps, options_.max_speed_mps);
  const RobotShape shape = ShapeOf(options_.envelope);
  out.pass = ChooseWayPast(pin, shape, options_.passing);
  narrow_going_ = guiding && out.pass.narrow;
  one_at_a_time_going_ = guiding && out.pass.one_at_a_time;
  free_space_going_ = guiding && out.pass.free_space;
  if (out.pass.free_space_looked && !out.pass.free_space) {
    free_space_none_at_ = Here();
    free_space_none_since_ = now;
  } else if (out.pass.free_space || out.pass.gap) {
    free_space_none_at_.reset();
  }
  out.speed_limit_mps =
      PlanSpeedLimit(out.pass, shape, options_.passing, options_.envelope.Stopping());
  UpdateSingleFile(now, guiding, out);
  // What is beside and ahead, in the corridor's frame.
  out.openings = FindOpenings(
      points, heading,
      walls_seen.left ? std::optional<double>(walls_seen.left->offset_m) : std::nullopt,
      walls_seen.right ? std::optional<double>(walls_seen.right->offset_m) : std::nullopt,
      options_.junctions.openings);
  if (turn_target_yaw_) {
    // Turning: the corner is no obstacle to pass; the envelope and the speed limit still hold.
    way_ = WayState::kOnLine;
    out.way = way_;
    return;
  }
  if (!guiding) {
    out.way = way_;
    return;
  }

  // No gap counts from when the robot is held short by what is ahead (at most a little way
  // from where it stops), so that the way is called blocked after looking from close by.
  const double stop_at = StopShortM(shape, options_.passing);
  const bool held = speed_mps_ < kHeldMps || out.pass.free_ahead_m < stop_at + kHeldNearM;
  shut_ahead_ = held && !out.pass.gap;
  if (!out.pass.gap && !held) {
    // Not there yet: go on toward it (standing aside, if someone is coming).
    last_target_from_line_m_.reset();
    no_gap_since_.reset();
    if (way_ == WayState::kOnLine && std::abs(out.pass.from_line_m) >= kPassBeginM)
      way_ = WayState::kPassing;
    out.way = way_;
    return;
  }
  if (!out.pass.gap) {
    last_target_from_line_m_.reset();
    if (!no_gap_since_) no_gap_since_ = now;
    const double waited = Seconds(now - *no_gap_since_);
    if (way_ != WayState::kWaiting && waited >= kNoGapWaitS) {
      way_ = WayState::kWaiting;
      waiting_for_person_ = out.pass.blocker_moving;
      // Said once until the way is clear again, not at every flicker of the gap.
      if (!said_waiting_) {
        out.way_event =
            waiting_for_person_ ? WayEvent::kWaitingForPerson : WayEvent::kWaitingNoRoom;
      }
      said_waiting_ = true;
    }
    // Someone walking will pass; something standing, with no way round, is the way blocked.
    events.no_way_past = waited >= options_.passing.blocked_after_s;
    out.way = way_;
    return;
  }
  no_gap_since_.reset();
  last_target_from_line_m_ = out.pass.from_line_m;
  if (way_ == WayState::kWaiting) way_ = WayState::kOnLine;
  // A narrow way is said once, when the robot goes on along it (the user falls in behind;
  // found standing, it may be lost again as the robot turns toward it); again only after the
  // robot is back on its line of travel with the way wide again.
  const bool say_narrow = out.pass.narrow && speed_mps_ >= kHeldMps && !said_narrow_;
  if (say_narrow) said_narrow_ = true;
  const bool off_line = std::abs(out.pass.from_line_m) >= kPassBeginM;
  if (off_line) {
    way_ = WayState::kPassing;
    if (out.pass.side == pass_side_ || out.pass.side == PassSide::kNone) {
      pending_side_ = PassSide::kNone;
    } else if (pending_side_ != out.pass.side) {
      pending_side_ = out.pass.side;
      pending_since_ = now;
    } else if (Seconds(now - pending_since_) >= kAnnounceHoldS) {
      // A new obstacle, or the next one on the other side, once the choice has held: said
      // once each, not at every change of mind.
      pass_side_ = out.pass.side;
      pending_side_ = PassSide::kNone;
      if (pass_side_ != last_said_side_ || std::abs(AheadOf(last_said_at_)) >= kPassSaidAgainM) {
        out.way_event = pass_side_ == PassSide::kObstacleLeft ? WayEvent::kGoingAroundLeft
                                                              : WayEvent::kGoingAroundRight;
        last_said_side_ = pass_side_;
        last_said_at_ = Here();
      }
    }
  } else if (way_ == WayState::kPassing && std::abs(out.pass.from_line_m) < kPassEndM &&
             std::abs(from_line_m_) < kPassBeginM) {
    way_ = WayState::kOnLine;  // Back on the line of travel.
    pass_side_ = PassSide::kNone;
    pending_side_ = PassSide::kNone;
    said_waiting_ = false;
    said_narrow_ = out.pass.narrow;
  }
  if (say_narrow) out.way_event = WayEvent::kNarrowWay;  // Before a side: it says why slow.
  out.way = way_;
}

}  // namespace idog::nav
