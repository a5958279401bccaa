#include "nav_core/guide/guide_state.hpp"

namespace idog::nav {
namespace {

double Seconds(std::chrono::nanoseconds d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

const char* ToString(GuideState state) {
  switch (state) {
    case GuideState::kIdle:
      return "idle";
    case GuideState::kGuiding:
      return "guiding";
    case GuideState::kAvoiding:
      return "avoiding";
    case GuideState::kPaused:
      return "paused";
    case GuideState::kFault:
      return "fault";
  }
  return "?";
}

const char* ToString(GuideReason reason) {
  switch (reason) {
    case GuideReason::kUserStart:
      return "user start";
    case GuideReason::kAutostart:
      return "autostart";
    case GuideReason::kUserStop:
      return "user stop";
    case GuideReason::kObstacleAhead:
      return "obstacle ahead";
    case GuideReason::kPathClear:
      return "path clear";
    case GuideReason::kBlocked:
      return "blocked";
    case GuideReason::kPathLost:
      return "path lost";
    case GuideReason::kPathFound:
      return "path found";
    case GuideReason::kBumper:
      return "bumper";
    case GuideReason::kCliff:
      return "cliff";
    case GuideReason::kWheelDrop:
      return "wheel drop";
    case GuideReason::kCameraStale:
      return "camera stale";
    case GuideReason::kLidarStale:
      return "lidar stale";
    case GuideReason::kBaseStale:
      return "base stale";
    case GuideReason::kRecovered:
      return "recovered";
    case GuideReason::kCorridorEnds:
      return "corridor ends";
    case GuideReason::kNoRoomToTurn:
      return "no room to turn";
  }
  return "?";
}

const char* ToString(WayEvent event) {
  switch (event) {
    case WayEvent::kGoingAroundLeft:
      return "going around something on the left";
    case WayEvent::kGoingAroundRight:
      return "going around something on the right";
    case WayEvent::kWaitingForPerson:
      return "waiting for someone to pass";
    case WayEvent::kWaitingNoRoom:
      return "no room to pass";
    case WayEvent::kNarrowWay:
      return "narrow way";
    case WayEvent::kSingleFile:
      return "single file: the user follows behind";
    case WayEvent::kBesideAgain:
      return "the user may walk beside again";
  }
  return "?";
}

std::optional<GuideTransition> GuideStateMachine::Go(std::chrono::nanoseconds now, GuideState to,
                                                     GuideReason why) {
  GuideTransition t{now, state_, to, why};
  state_ = to;
  reason_ = why;
  entered_ = now;
  clear_since_.reset();
  heading_lost_since_.reset();
  return t;
}

std::optional<GuideTransition> GuideStateMachine::Update(std::chrono::nanoseconds now,
                                                         const GuideEvents& e) {
  // Hazards and stale sensors first: the most restrictive cause wins, whatever the state.
  std::optional<GuideReason> fault;
  if (e.cliff)
    fault = GuideReason::kCliff;
  else if (e.wheel_drop)
    fault = GuideReason::kWheelDrop;
  else if (e.bumper)
    fault = GuideReason::kBumper;
  else if (e.lidar_stale)
    fault = GuideReason::kLidarStale;
  else if (e.camera_stale)
    fault = GuideReason::kCameraStale;
  else if (e.base_stale)
    fault = GuideReason::kBaseStale;
  if (fault) {
    if (state_ != GuideState::kFault || reason_ != fault)
      return Go(now, GuideState::kFault, *fault);
    return std::nullopt;
  }
  if (state_ == GuideState::kFault) return Go(now, GuideState::kPaused, GuideReason::kRecovered);

  if (e.command == UserCommand::kStop && state_ != GuideState::kPaused &&
      state_ != GuideState::kIdle) {
    return Go(now, GuideState::kPaused, GuideReason::kUserStop);
  }
  if (e.command == UserCommand::kStart &&
      (state_ == GuideState::kIdle || state_ == GuideState::kPaused)) {
    return Go(now, GuideState::kGuiding, GuideReason::kUserStart);
  }

  switch (state_) {
    case GuideState::kGuiding:
      if (e.envelope_occupied) {
        // Turning away again and again without getting through: the way is blocked.
        while (!avoid_entries_.empty() &&
               Seconds(now - avoid_entries_.front()) > options_.avoid_window_s) {
          avoid_entries_.pop_front();
        }
        avoid_entries_.push_back(now);
        if (static_cast<int>(avoid_entries_.size()) >= options_.max_avoid_episodes) {
          avoid_entries_.clear();
          return Go(now, GuideState::kPaused, GuideReason::kBlocked);
        }
        return Go(now, GuideState::kAvoiding, GuideReason::kObstacleAhead);
      }
      if (e.no_way_past) return Go(now, GuideState::kPaused, GuideReason::kBlocked);
      if (e.corridor_ends) return Go(now, GuideState::kPaused, GuideReason::kCorridorEnds);
      if (e.no_room_to_turn) return Go(now, GuideState::kPaused, GuideReason::kNoRoomToTurn);
      if (!e.heading_available) {
        if (!heading_lost_since_) heading_lost_since_ = now;
        if (Seconds(now - *heading_lost_since_) >= options_.path_lost_s) {
          return Go(now, GuideState::kPaused,
                    e.corridor_end_near ? GuideReason::kCorridorEnds : GuideReason::kPathLost);
        }
      } else {
        heading_lost_since_.reset();
      }
      break;
    case GuideState::kAvoiding:
      if (e.envelope_occupied) {
        clear_since_.reset();
        if (e.escape_turn_exhausted || Seconds(now - entered_) >= options_.escape_timeout_s) {
          return Go(now, GuideState::kPaused, GuideReason::kBlocked);
        }
      } else {
        if (!clear_since_) clear_since_ = now;
        if (Seconds(now - *clear_since_) >= options_.clear_hold_s) {
          return Go(now, GuideState::kGuiding, GuideReason::kPathClear);
        }
      }
      break;
    case GuideState::kPaused:
      if (reason_ == GuideReason::kPathLost && e.heading_available) {
        return Go(now, GuideState::kGuiding, GuideReason::kPathFound);
      }
      break;
    case GuideState::kIdle:
    case GuideState::kFault:
      break;
  }
  return std::nullopt;
}

}  // namespace idog::nav
