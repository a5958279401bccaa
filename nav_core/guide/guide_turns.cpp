// The turns the user asks for and the junctions iDog passes: the next opening on a
// side taken when it comes, a turn on the spot, the openings said as they pass, and the
// corridor's end. Part of GuideController (guide_controller.hpp), in its own file.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "nav_core/common/geometry.hpp"
#include "nav_core/guide/guide_controller.hpp"

namespace idog::nav {
namespace {

// Turned round, the robot's lane is free at least this far ahead: a run-up to the way past
// what it went by (turned where a bin stood 0.9 m ahead in its lane, it was held short of it
// for good, the way past it too steep from there).
constexpr double kTurnedFreeM = 1.5;
// Looking for room to turn round, held (slower than this) for blocked_after_s: there is none.
constexpr double kRoundHeldMps = 0.03;
// Called beside from single file for the turn round, the user comes in this time (they take a
// moment to hear it, then a step or two).
constexpr std::chrono::nanoseconds kCallBesideTakes = std::chrono::milliseconds(2500);
// Within end_stop_m + this of the corridor's end, losing the vanishing point is the end wall
// filling the view (guide_state.hpp, corridor_end_near).
constexpr double kEndNearMarginM = 1.5;
// An opening asked for may measure this much under min_turn_width_m: its edges are where the
// wall's returns within the band stop, and a corner's first return lies up to a cell of a
// floor plan (5 cm) in from each edge (a way 1.20 m between its walls measures 1.10 to 1.20 m
// as iDog comes level with it).
constexpr double kWidthSlackM = 0.1;
// The held corridor direction turned this far to the side asked for since it was asked: the
// corridor has bent that way, and the turn is being made.
constexpr double kTakenByTheBendRad = DegToRad(40.0);

double Seconds(std::chrono::nanoseconds d) { return std::chrono::duration<double>(d).count(); }
}  // namespace

const char* ToString(TurnEvent event) {
  switch (event) {
    case TurnEvent::kOpeningLeft:
      return "opening on the left";
    case TurnEvent::kOpeningRight:
      return "opening on the right";
    case TurnEvent::kNextLeft:
      return "next left";
    case TurnEvent::kNextRight:
      return "next right";
    case TurnEvent::kCancelled:
      return "turn cancelled";
    case TurnEvent::kTurningLeft:
      return "turning left";
    case TurnEvent::kTurningRight:
      return "turning right";
    case TurnEvent::kTurningAround:
      return "turning around";
    case TurnEvent::kTurnRoundFurtherOn:
      return "turning round further on";
    case TurnEvent::kTurned:
      return "turned";
  }
  return "?";
}

cv::Point2d GuideController::Forward() const {
  const double cy = corridor_yaw_.value_or(pose_.yaw_rad);
  return {std::cos(cy), std::sin(cy)};
}

TurnEvent GuideController::RequestTurn(Side side) {
  // Asked again: straight on. A turn under way is finished either way; what is asked during
  // it is the next one.
  turn_at_.reset();
  if (pending_turn_ == side) {
    pending_turn_.reset();
    turn_now_ = false;
    return TurnEvent::kCancelled;
  }
  pending_turn_ = side;
  // Asked while turning, or while looking for room to turn round: from the corridor it will face.
  const double cy = corridor_yaw_.value_or(pose_.yaw_rad);
  asked_yaw_ = turn_target_yaw_.value_or(round_asked_ ? WrapAngle(cy + std::numbers::pi) : cy);
  // Stopped at the corridor's end, the way on is here: the turn begins as soon as it moves.
  const std::optional<GuideReason> why = machine_.reason();
  turn_now_ = machine_.state() == GuideState::kPaused && why == GuideReason::kCorridorEnds;
  return side == Side::kLeft ? TurnEvent::kNextLeft : TurnEvent::kNextRight;
}

void GuideController::RequestTurnAround() {
  // The way round is chosen where it begins, for the room it leaves the user (UpdateTurnRound).
  pending_turn_.reset();
  turn_at_.reset();
  turn_target_yaw_.reset();
  round_move_.reset();
  round_asked_ = true;
  round_target_yaw_ = WrapAngle(corridor_yaw_.value_or(pose_.yaw_rad) + std::numbers::pi);
  round_from_ = Here();
  round_approach_.reset();
  round_held_since_.reset();
  round_said_further_ = false;
}

void GuideController::UpdateTurnRound(std::chrono::nanoseconds now, ControlOutput& out,
                                      GuideEvents& events) {
  round_held_ = false;
  if (!round_asked_ && !round_move_) return;
  if (machine_.state() != GuideState::kGuiding) {
    // Stopped (or avoiding): the look and the way round go on from where it is when it guides
    // again; nothing moves meanwhile.
    round_held_since_.reset();
    return;
  }
  const RobotShape shape = ShapeOf(options_.envelope);
  const TurnRoundGeometry g{
      &grid_,
      shape,
      options_.passing,
      options_.envelope.LengthM(options_.turn_round.speed_mps),
      options_.envelope.LengthM(options_.turn_round.look_speed_mps),
      std::max(kTurnedFreeM, options_.envelope.LengthM(
                                 std::min(options_.set_speed_mps, options_.max_speed_mps)))};
  if (round_move_ && turn_target_yaw_) {
    // Under way: its rest must still have room for the robot's disc, to half its side margin
    // (someone may have stepped in), and the envelope the laser sees must be free while it
    // moves forward round a circle; else another way round from here, with all the room the
    // first needed; else it stands until there is one. (The whole check again would find what
    // the grid has learnt on the way, a wall's face a few centimetres nearer, and change its way
    // half-way round: one ended 0.7 m short of a bin in its lane, there for good.)
    const double rest = AngleToTurn(pose_.yaw_rad, *turn_target_yaw_, round_move_->left);
    TurnRoundGeometry robot_only = g;
    robot_only.turning_envelope_m = robot_only.turned_envelope_m = 0;
    const TurnRoundRoom room = RoomAlong(robot_only, pose_, *round_move_, rest);
    const bool blocked_ahead = round_move_->centre_m != 0 && out.envelope.occupied;
    if (!blocked_ahead && room.robot_m >= 0.5 * shape.side_margin_m) {
      round_held_since_.reset();
      return;
    }
    if (const auto other = ChooseTurnRound(g, pose_, *turn_target_yaw_)) {
      round_move_ = other;
      round_held_since_.reset();
      return;
    }
    round_held_ = true;
    if (!round_held_since_) round_held_since_ = now;
    if (Seconds(now - *round_held_since_) >= options_.passing.blocked_after_s) {
      // Half-way round, and no way on round for longer than the way would be called blocked.
      turn_target_yaw_.reset();
      round_move_.reset();
      round_held_since_.reset();
      events.no_room_to_turn = true;
    }
    return;
  }
  // Looking for room: the user's place beside the robot all the way round.
  const double target = round_target_yaw_;
  const auto move = ChooseTurnRound(g, pose_, target);
  if (move && (!single_file_ || now < round_calling_until_ || RoomToComeBeside(g, pose_))) {
    if (single_file_) {
      // Never with the user in single file behind: swung round at arm's length and more. They
      // are called beside first (where the way round has room for them), and it stands while
      // they come.
      single_file_ = false;
      beside_ok_ = false;
      single_file_event_ = WayEvent::kBesideAgain;
      round_calling_until_ = now + kCallBesideTakes;
    }
    if (now < round_calling_until_) {
      round_held_ = true;
      return;
    }
    round_asked_ = false;
    round_approach_.reset();
    round_held_since_.reset();
    round_move_ = move;
    turn_target_yaw_ = target;
    if (pending_turn_) asked_yaw_ = target;  // The next turn asked, after this one.
    wall_at_[0].reset();
    wall_at_[1].reset();
    out.turning = true;
    return;
  }
  round_calling_until_ = std::chrono::nanoseconds{0};
  // No room here: said once, and the robot goes on a little, along a short arc to where there
  // is room, or else along the corridor.
  round_approach_ = ApproachToTurnRound(g, pose_, target, single_file_);
  if (!round_said_further_) {
    round_said_further_ = true;
    out.turn_event = TurnEvent::kTurnRoundFurtherOn;
  }
  const bool held = speed_mps_ < kRoundHeldMps;
  if (held && !round_held_since_) round_held_since_ = now;
  if (!held) round_held_since_.reset();
  const double looked = std::hypot(pose_.x_m - round_from_.x, pose_.y_m - round_from_.y);
  if (looked >= options_.turn_round.look_m ||
      (round_held_since_ &&
       Seconds(now - *round_held_since_) >= options_.passing.blocked_after_s)) {
    round_asked_ = false;
    round_approach_.reset();
    round_held_since_.reset();
    events.no_room_to_turn = true;
  }
}

void GuideController::UpdateJunctions(std::chrono::nanoseconds now, ControlOutput& out,
                                      GuideEvents& events) {
  const JunctionOptions& o = options_.junctions;
  const GuideState state = machine_.state();
  if (state != GuideState::kGuiding && state != GuideState::kAvoiding) {
    // Stopped: a turn under way is given up (it is asked again from where it stands); what
    // was asked next stays asked. A turn around asked while stopped is kept: it is the way on.
    if (!round_move_) turn_target_yaw_.reset();
    out.turning = turning();
    return;
  }
  if (turn_target_yaw_) {
    const double err = WrapAngle(*turn_target_yaw_ - pose_.yaw_rad);
    if (std::abs(err) < DegToRad(o.turned_deg)) {
      // Facing the new corridor: its walls and its vanishing point take over.
      corridor_yaw_ = *turn_target_yaw_;
      turn_target_yaw_.reset();
      round_move_.reset();
      wall_at_[0].reset();
      wall_at_[1].reset();
      announced_[0].clear();
      announced_[1].clear();
      last_said_side_ = PassSide::kNone;  // Along is measured in the new corridor now.
      out.turn_event = TurnEvent::kTurned;
    }
    out.turning = turning();
    return;
  }
  // Looking for room to turn round (UpdateTurnRound): what is asked meanwhile is the next turn
  // after it, in the corridor behind; and the end ahead is no question, the way on is back.
  if (round_asked_ || state != GuideState::kGuiding) return;
  const double cy = corridor_yaw_.value_or(pose_.yaw_rad);
  if (pending_turn_ && corridor_yaw_ &&
      (*pending_turn_ == Side::kLeft ? 1 : -1) * WrapAngle(*corridor_yaw_ - asked_yaw_) >
          kTakenByTheBendRad) {
    // The corridor's direction, held, has followed a bend round to the side asked for (going
    // round things where the corridor opens into the way asked for, the way it now goes is
    // what vision and the walls hold still): the turn is being made. Turning a quarter from
    // there would turn it into the new corridor's wall (going round a pillar at the corner and
    // on down the new corridor, then a quarter turn more: into its wall, and blocked).
    out.turn_event =
        *pending_turn_ == Side::kLeft ? TurnEvent::kTurningLeft : TurnEvent::kTurningRight;
    pending_turn_.reset();
    turn_at_.reset();
    announced_[0].clear();
    announced_[1].clear();
    return;
  }
  if (pending_turn_) {
    // The nearest opening on that side wide enough to turn into, not yet passed; its middle
    // is re-measured as it comes nearer. One that goes unseen as iDog comes nearer, while one
    // beyond it is seen, was not there: a wall misjudged for a moment (things along it) shows
    // an opening short of the real one, and holding to it would turn the robot into a wall.
    // One seen nearer is the same junction measured again, or a door.
    // Distances are ahead of the robot along the corridor.
    const bool have_lock = turn_at_.has_value();
    const double locked = have_lock ? AheadOf(*turn_at_) : 0.0;
    const Opening* same = nullptr;
    const Opening* beyond = nullptr;
    // The locked opening's, as seen now; NaN: not seen.
    double locked_passable_m = std::numeric_limits<double>::quiet_NaN();
    for (const Opening& op : out.openings.openings) {
      if (op.side != *pending_turn_ || op.width_m() < o.min_turn_width_m - kWidthSlackM ||
          op.end_m < 0.3)
        continue;
      const double at = op.centre_m();
      const bool at_lock = have_lock && std::abs(at - locked) < 1.0;
      if (at_lock && std::isnan(locked_passable_m)) locked_passable_m = op.passable_depth_m;
      if (op.depth_m < o.min_turn_depth_m) continue;
      if (!have_lock || at_lock) {
        same = &op;
        if (!have_lock) locked_passable_m = op.passable_depth_m;
        break;
      }
      if (!beyond && at > locked) beyond = &op;
    }
    // A new lock, not yet seen up close.
    if (!same && beyond) locked_passable_m = std::numeric_limits<double>::quiet_NaN();
    if (const Opening* lock = same ? same : beyond) {
      turn_at_ = Here() + Forward() * lock->centre_m();
      turn_width_m_ = lock->width_m();
    }
    // At the corridor's end (a T, or an end with the way on to that side) the turn is now:
    // there is no going further to reach the opening's middle.
    const bool at_end = out.openings.end_m && *out.openings.end_m < o.end_stop_m;
    if (at_end && !turn_at_ && !turn_now_ && out.openings.ahead != AheadKind::kEnds) {
      // The corridor ends before any opening on that side was wide and deep enough to take:
      // what was asked cannot be done here. Stop and ask, as with nothing asked (below; else it
      // would go on until the end wall filled the view and stop with "I cannot see the
      // corridor"), and the answer turns at once.
      pending_turn_.reset();
    }
    // Held short in its mouth, with no way past what stands ahead (the corridor opens into a
    // hall, something stands where it meets the way asked for), the turn is due as at an end:
    // the way on is to that side (a pillar at the corner where a corridor opens into a hall:
    // without this, "The way is blocked" there). In its mouth:
    // the robot's side margins within the opening, so that it turns into it, not a wall.
    const double ahead = turn_at_ ? AheadOf(*turn_at_) : 0.0;
    const bool shut = shut_ahead_ && ahead < 0.5 * turn_width_m_ - options_.envelope.HalfWidthM();
    bool due = turn_at_ && (ahead <= o.turn_lead_m || at_end || shut);
    if (due && locked_passable_m < o.min_turn_depth_m) {  // False when NaN.
      // Level with it, an opening is seen straight in: a way on goes on all across a robot-wide
      // stretch of its mouth. One deep only somewhere (a shallow recess where one beam at its
      // end goes on through a gap into a room beyond) was not there.
      turn_at_.reset();
      due = false;
    }
    if (pending_turn_ && (turn_now_ || due)) {
      turn_now_ = false;
      const bool left = *pending_turn_ == Side::kLeft;
      turn_target_yaw_ = WrapAngle(cy + (left ? 1 : -1) * std::numbers::pi / 2);
      pending_turn_.reset();
      turn_at_.reset();
      wall_at_[0].reset();
      wall_at_[1].reset();
      out.turn_event = left ? TurnEvent::kTurningLeft : TurnEvent::kTurningRight;
      out.turning = true;
      return;
    }
  }
  // Openings said as iDog passes them, each once, at most one every announce_every_s.
  if (o.announce_openings &&
      (!last_announced_ || Seconds(now - *last_announced_) >= o.announce_every_s)) {
    for (const Opening& op : out.openings.openings) {
      if (op.centre_m() > 3.0 || op.end_m < 0) continue;
      const int k = op.side == Side::kLeft ? 0 : 1;
      const double at = op.centre_m();
      const bool said = std::any_of(announced_[k].begin(), announced_[k].end(),
                                    [&](cv::Point2d a) { return std::abs(AheadOf(a) - at) < 1.0; });
      if (said || (pending_turn_ == op.side && op.width_m() >= o.min_turn_width_m)) continue;
      announced_[k].push_back(Here() + Forward() * at);
      last_announced_ = now;
      out.turn_event = op.side == Side::kLeft ? TurnEvent::kOpeningLeft : TurnEvent::kOpeningRight;
      break;
    }
  }
  // The corridor's end just ahead, with a way on to a side and nothing asked: stop and ask.
  // A wall across with no way on is, to a laser, the same as things standing across the
  // corridor wall to wall: the way past (passing.hpp) waits for it and then calls the way
  // blocked.
  if (out.openings.end_m && out.openings.ahead != AheadKind::kEnds) {
    // Near the end, the end wall fills the view whether or not a turn is asked for.
    events.corridor_end_near = *out.openings.end_m < o.end_stop_m + kEndNearMarginM;
    if (!pending_turn_) events.corridor_ends = *out.openings.end_m < o.end_stop_m;
  }
}

}  // namespace idog::nav
