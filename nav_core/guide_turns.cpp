// The turns the user asks for and the junctions iDog passes (issue 13): the next opening on a
// side taken when it comes, a turn on the spot, the openings said as they pass, and the
// corridor's end. Part of GuideController (guide_controller.hpp), in its own file.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "nav_core/guide_controller.hpp"

namespace idog::nav {
namespace {
constexpr double kPi = std::numbers::pi;
// Within end_stop_m + this of the corridor's end, losing the vanishing point is the end wall
// filling the view (guide_state.hpp, corridor_end_near).
constexpr double kEndNearMarginM = 1.5;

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
    case TurnEvent::kTurned:
      return "turned";
  }
  return "?";
}

double GuideController::Along() const {
  const double cy = corridor_yaw_.value_or(pose_.yaw_rad);
  return std::cos(cy) * pose_.x_m + std::sin(cy) * pose_.y_m;
}

TurnEvent GuideController::RequestTurn(Side side) {
  // Asked again: straight on. A turn under way is finished either way; what is asked during
  // it is the next one.
  turn_at_along_m_.reset();
  if (pending_turn_ == side) {
    pending_turn_.reset();
    turn_now_ = false;
    return TurnEvent::kCancelled;
  }
  pending_turn_ = side;
  // Stopped at the corridor's end, the way on is here: the turn begins as soon as it moves.
  const std::optional<GuideReason> why = machine_.reason();
  turn_now_ = machine_.state() == GuideState::kPaused && why == GuideReason::kCorridorEnds;
  return side == Side::kLeft ? TurnEvent::kNextLeft : TurnEvent::kNextRight;
}

void GuideController::RequestTurnAround() {
  const double cy = corridor_yaw_.value_or(pose_.yaw_rad);
  pending_turn_.reset();
  turn_at_along_m_.reset();
  turn_target_yaw_ = std::remainder(cy + kPi, 2 * kPi);
  turning_around_ = true;
}

void GuideController::UpdateJunctions(std::chrono::nanoseconds now, ControlOutput& out,
                                      GuideEvents& events) {
  const JunctionOptions& o = options_.junctions;
  const GuideState state = machine_.state();
  if (state != GuideState::kGuiding && state != GuideState::kAvoiding) {
    // Stopped: a turn under way is given up (it is asked again from where it stands); what
    // was asked next stays asked. A turn around asked while stopped is kept: it is the way on.
    if (!turning_around_) turn_target_yaw_.reset();
    out.turning = turning();
    return;
  }
  if (turn_target_yaw_) {
    const double err = std::remainder(*turn_target_yaw_ - pose_.yaw_rad, 2 * kPi);
    if (std::abs(err) < o.turned_deg * kPi / 180.0) {
      // Facing the new corridor: its walls and its vanishing point take over.
      corridor_yaw_ = *turn_target_yaw_;
      turn_target_yaw_.reset();
      turning_around_ = false;
      wall_across_m_[0].reset();
      wall_across_m_[1].reset();
      announced_[0].clear();
      announced_[1].clear();
      last_said_side_ = PassSide::kNone;  // Along is measured in the new corridor now.
      out.turn_event = TurnEvent::kTurned;
    }
    out.turning = turning();
    return;
  }
  if (state != GuideState::kGuiding) return;
  const double along = Along();
  const double cy = corridor_yaw_.value_or(pose_.yaw_rad);
  if (pending_turn_) {
    // The nearest opening on that side wide enough to turn into, not yet passed; its middle
    // is re-measured as it comes nearer. One that goes unseen as iDog comes nearer, while one
    // beyond it is seen, was not there: a wall misjudged for a moment (things along it) shows
    // an opening short of the real one, and holding to it turned the robot into a wall on
    // the CSAIL floor plan. One seen nearer is the same junction measured again, or a door.
    std::optional<double> same, beyond;
    std::optional<double> locked_passable_m;  // The locked opening's, as seen now.
    for (const Opening& op : out.openings.openings) {
      if (op.side != *pending_turn_ || op.width_m() < o.min_turn_width_m || op.end_m < 0.3)
        continue;
      const double at = along + op.centre_m();
      const bool at_lock = turn_at_along_m_ && std::abs(at - *turn_at_along_m_) < 1.0;
      if (at_lock && !locked_passable_m) locked_passable_m = op.passable_depth_m;
      if (op.depth_m < o.min_turn_depth_m) continue;
      if (!turn_at_along_m_ || at_lock) {
        same = at;
        if (!turn_at_along_m_) locked_passable_m = op.passable_depth_m;
        break;
      }
      if (!beyond && at > *turn_at_along_m_) beyond = at;
    }
    if (!same && beyond) locked_passable_m.reset();  // A new lock, not yet seen up close.
    if (same || beyond) turn_at_along_m_ = same ? same : beyond;
    // At the corridor's end (a T, or an end with the way on to that side) the turn is now:
    // there is no going further to reach the opening's middle.
    const bool at_end = out.openings.end_m && *out.openings.end_m < o.end_stop_m;
    if (at_end && !turn_at_along_m_ && !turn_now_ && out.openings.ahead != AheadKind::kEnds) {
      // The corridor ends before any opening on that side was wide and deep enough to take:
      // what was asked cannot be done here. Stop and ask, as with nothing asked (below; on the
      // CSAIL floor plan's sideways step, the left asked for measured narrower than
      // min_turn_width_m, and it went on until the end wall filled the view and it stopped
      // with "I cannot see the corridor"), and the answer turns at once.
      pending_turn_.reset();
    }
    bool due = turn_at_along_m_ && (along >= *turn_at_along_m_ - o.turn_lead_m || at_end);
    if (due && locked_passable_m && *locked_passable_m < o.min_turn_depth_m) {
      // Level with it, an opening is seen straight in: a way on goes on all across a robot-wide
      // stretch of its mouth. One deep only somewhere (Freiburg 079's recess, 0.5 m deep, where
      // one beam at its end went on through a gap into the room beyond) was not there.
      turn_at_along_m_.reset();
      due = false;
    }
    if (pending_turn_ && (turn_now_ || due)) {
      turn_now_ = false;
      const bool left = *pending_turn_ == Side::kLeft;
      turn_target_yaw_ = std::remainder(cy + (left ? 1 : -1) * kPi / 2, 2 * kPi);
      pending_turn_.reset();
      turn_at_along_m_.reset();
      wall_across_m_[0].reset();
      wall_across_m_[1].reset();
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
      const double at = along + op.centre_m();
      const bool said = std::any_of(announced_[k].begin(), announced_[k].end(),
                                    [&](double a) { return std::abs(a - at) < 1.0; });
      if (said || (pending_turn_ == op.side && op.width_m() >= o.min_turn_width_m)) continue;
      announced_[k].push_back(at);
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
