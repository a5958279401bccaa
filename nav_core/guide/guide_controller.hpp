// The system controller of the paper (section 3.4), with iDog's additions. Each control period
// it takes the vision deviation and the laser returns and decides the drive command:
//  - while the safety envelope is clear, the error is the corridor's direction (from the vision
//    deviation, fused with the walls the laser sees) plus a lateral term that steers back to the
//    corridor's middle (beyond the paper); a PID on it gives the curvature, so the radius;
//  - when the envelope is occupied, the laser overrides vision: the robot stops at once and
//    spins in place away from the centroid of the points inside until it clears;
//  - the forward speed is bang-bang as in the paper (the set speed, or zero), ramped at the
//    acceleration limit so the user is never jerked; faults and the user's stop stop at once.
// The guide state machine decides which of these applies. Pure: time and data are arguments.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core/types.hpp>

#include "nav_core/common/drive_command.hpp"
#include "nav_core/common/status.hpp"
#include "nav_core/guide/free_space.hpp"
#include "nav_core/guide/guide_state.hpp"
#include "nav_core/guide/passing.hpp"
#include "nav_core/guide/pid.hpp"
#include "nav_core/guide/steady_bearing.hpp"
#include "nav_core/guide/turn_round.hpp"
#include "nav_core/guide/user_returns.hpp"
#include "nav_core/guide/user_room.hpp"
#include "nav_core/laser/local_grid.hpp"
#include "nav_core/laser/openings.hpp"
#include "nav_core/laser/people_tracker.hpp"
#include "nav_core/laser/wall_centering.hpp"
#include "nav_core/safety/safety_envelope.hpp"

namespace idog::nav {

// Junctions and the turns the user asks for: the laser's openings (openings.hpp)
// as iDog passes them, the next one on a side taken when asked, and the corridor's end.
struct JunctionOptions {
  double min_turn_width_m = 1.2;  // An opening asked for is at least this wide.
  // ...and goes at least this far beyond the wall's line, as the laser sees it, all across a
  // robot-wide stretch of its mouth (Opening::passable_depth_m): a recess, a niche or a
  // doorway's reveal is no way on (a recess half a metre deep short of the side passage asked
  // for would turn the robot into the corridor's wall, and so would one beam at its end that
  // goes on through a gap into a room beyond).
  double min_turn_depth_m = 1.0;
  bool announce_openings = true;  // "Opening on the left" as iDog passes one.
  double announce_every_s = 3.0;  // At most one such announcement in this time.
  // A turn begins when the middle of the opening is this far ahead (the arc's radius is
  // 1 / max_curvature_per_m: 0.5 m, so the robot comes out near the new corridor's middle).
  double turn_lead_m = 0.2;
  double end_stop_m = 1.3;  // Stops this far from the corridor's end with nothing asked.
  // A turn is done when the robot faces within this of the new corridor's direction.
  double turned_deg = 12.0;
  OpeningOptions openings;
};

// What a junction or a turn tells the user.
enum class TurnEvent {
  kOpeningLeft,
  kOpeningRight,
  kNextLeft,  // A turn asked for: the next opening on that side.
  kNextRight,
  kCancelled,    // Asked again: straight on.
  kTurningLeft,  // The turn begins.
  kTurningRight,
  kTurningAround,
  // Asked to turn round where no way round leaves the user room (turn_round.hpp): it goes on a
  // little, looking for room.
  kTurnRoundFurtherOn,
  kTurned,  // Facing the new corridor: guiding by it again.
};
const char* ToString(TurnEvent event);

// The allowed ranges of the options a caregiver sets, in one place: Validate() checks them and
// the config and scenario readers refuse values outside them with the same bounds.
struct OptionRange {
  double min, max;
};
inline constexpr OptionRange kPeriodRangeS{0.01, 1.0};
inline constexpr OptionRange kCameraHfovRangeDeg{20, 150};

struct ControlOptions {
  double period_s = 0.1;          // Control period, seconds (paper: configurable).
  double set_speed_mps = 0.35;    // Guiding speed, m/s, 0 < v <= max_speed_mps.
  double max_speed_mps = 0.5;     // DESIGN: 0.5 m/s.
  double accel_mps2 = 0.5;        // DESIGN: 0.5 m/s^2, speeding up and slowing down.
  double camera_hfov_deg = 60.0;  // Horizontal field of view, to turn deviation into an angle.
  double vision_weight = 0.5;     // Share of vision in the heading when the walls are seen too.
  double centering_gain = 1.0;    // Lateral term: atan(gain x offset / lookahead).
  double lookahead_m = 1.2;       // Distance over which the lateral offset is corrected, m.
  double max_lateral_deg = 8.0;   // The lateral term never asks for more than this.
  // The lateral term fades in as the heading error falls below this: first parallel, then
  // centred, so a robot started askew turns parallel at once instead of cutting across.
  double align_first_deg = 8.0;
  double max_curvature_per_m = 2.0;  // PID output limit, 1/m (0.5 m radius).
  double slow_turn_error_rad = 0.6;  // Speed falls with the heading error, to 30% at this.
  double spin_speed_mps = 0.12;      // Wheel speed when spinning away from an obstacle.
  double max_escape_turn_deg = 120;  // Avoiding turns at most this far, by odometry.
  // Avoiding resumes guiding only within this turn from where it began (by odometry): a way
  // that is clear only further round (the side wall of a blocked corridor, the way back) is
  // not the way on. 0 < resume <= max_escape_turn_deg.
  double max_resume_turn_deg = 60;
  PidOptions pid{5.0, 0.3, 0.2, 2.0, -2.0, 2.0};
  EnvelopeOptions envelope;
  PassingOptions passing;  // Getting past what is in the way.
  LocalGridOptions grid;   // The laser's free space, kept between scans.
  FreeSpaceOptions free_space;  // A way past in it, where the walls' band has none.
  TrackerOptions tracker;
  WallCenteringOptions walls;
  GuideStateOptions state;
  JunctionOptions junctions;
  TurnRoundOptions turn_round;  // Turning round with the user beside.

  Status Validate() const;
};

struct ControlInputs {
  std::optional<int> vision_deviation;             // Buffered deviation 0..255; none = no VP.
  std::vector<cv::Point2d> points_in_robot_frame;  // Filtered laser returns.
  GuideEvents events;  // User command, hazards, staleness (envelope and heading are filled in).
  std::optional<double> odometry_yaw_rad;    // The base's heading by its encoders, if known.
  std::optional<cv::Point2d> odometry_xy_m;  // And its position, if known.
  // Counts the scans: the people tracker takes each scan once, not once per period (the same
  // returns at a later pose would look like motion). 0 = every call is a new scan.
  std::uint64_t scan_count = 0;
  // The odometry pose when the scan was taken: its returns are moved to the pose now.
  std::optional<Pose2d> scan_pose;
};

// Where the guide is on its way past (kept between periods).
enum class WayState { kOnLine, kPassing, kWaiting };

enum class HeadingSource { kNone, kVision, kWalls, kFused };
const char* ToString(HeadingSource source);

struct ControlOutput {
  DriveCommand command;
  GuideState state = GuideState::kIdle;
  std::optional<GuideTransition> transition;
  EnvelopeReport envelope;
  CorridorEstimate corridor;
  HeadingSource source = HeadingSource::kNone;
  double heading_error_rad = 0;  // The corridor's direction relative to the robot (+ = left).
  double error_rad = 0;          // Heading plus lateral term: what the PID sees.
  double curvature_per_m = 0;
  double speed_mps = 0;         // Forward speed commanded.
  PassPlan pass;                // This period's way past.
  double pass_heading_rad = 0;  // The corridor's direction it is planned and steered by.
  WayState way = WayState::kOnLine;
  std::optional<WayEvent> way_event;  // Once, when the way past changes.
  OpeningsReport openings;            // What the laser sees beside and ahead.
  std::optional<TurnEvent> turn_event;
  bool turning = false;          // Turning into an opening, or on the spot.
  double speed_limit_mps = 1e9;  // From what is near (PlanSpeedLimit).
  // The user is asked to walk behind the robot: the way is too narrow for them beside it.
  bool single_file = false;
  // The user's room beside the robot along its next stretch, from what stands still (UserRoom).
  UserRoom user_room;
  // How many of the scan's returns were the user's own body, left out of what the guide sees.
  int user_returns = 0;
};

class GuideController {
 public:
  explicit GuideController(const ControlOptions& options);

  ControlOutput Update(std::chrono::nanoseconds now, const ControlInputs& inputs);

  GuideState state() const { return machine_.state(); }
  WayState way() const { return way_; }
  // While waiting: whether for a person walking (else something standing, no room).
  bool waiting_for_person() const { return waiting_for_person_; }
  std::optional<GuideReason> reason() const { return machine_.reason(); }
  const ControlOptions& options() const { return options_; }
  // The user asks for the next opening on a side: kNextLeft or kNextRight, or
  // kCancelled when that side was asked already (or a turn is under way). Asked while stopped
  // at the corridor's end, it takes the way on at once when guiding resumes.
  TurnEvent RequestTurn(Side side);
  // Turn all the way round, then guide by the corridor behind: round the user where there is
  // room for them (turn_round.hpp), else on a little looking for it, else paused with
  // kNoRoomToTurn.
  void RequestTurnAround();
  std::optional<Side> pending_turn() const { return pending_turn_; }
  bool turning() const { return turn_target_yaw_.has_value(); }
  // Live tuning (the live view): takes the steering gains, the centering gain and the safety
  // envelope from `options` and keeps everything else; refused (nothing changes) when `options`
  // is not valid.
  Status Retune(const ControlOptions& options);
  // The user's speed choice (the up and down buttons), clamped to (0, max_speed_mps].
  void set_speed_mps(double v) {
    options_.set_speed_mps = std::clamp(v, 0.05, options_.max_speed_mps);
  }

 private:
  ControlOptions options_;
  GuideStateMachine machine_;
  Pid pid_;
  double speed_mps_ = 0;
  std::optional<std::chrono::nanoseconds> last_;
  bool spin_left_ = true;
  std::optional<double> avoid_start_yaw_;

  // The way past.
  void UpdateWay(std::chrono::nanoseconds now, const ControlInputs& in, double dt,
                 ControlOutput& out, GuideEvents& events);
  void ResetWay();
  // How far the line of travel lies from the corridor's middle for the user's room (+ = left).
  double LineShift(const CorridorEstimate& corridor) const;
  void UpdateSingleFile(std::chrono::nanoseconds now, bool guiding, ControlOutput& out);
  UserRoom LookAtUserRoom(double ahead_m) const;
  // Single file: the user asked to walk behind, until a way with room beside has held from
  // beside_from_ on (beside_ok_).
  bool single_file_ = false;
  bool beside_ok_ = false;
  cv::Point2d beside_from_;
  std::chrono::nanoseconds single_file_since_{0};
  bool falling_in_ = false;  // The user is falling in behind: the robot creeps.
  // ... or stands still, not turning: even the creep would bring the user too near something.
  bool hold_for_user_ = false;
  // Until then the user may be behind the robot (single file, or back beside after it).
  std::chrono::nanoseconds user_behind_until_{0};
  // The scan's returns less the user's own (user_returns.hpp): what the guide sees.
  std::vector<cv::Point2d> seen_;
  std::vector<cv::Point2d> user_seen_;         // And the user's.
  std::optional<WayEvent> single_file_event_;  // To be said.
  PeopleTracker tracker_;
  LocalGrid grid_;
  std::uint64_t last_scan_ = 0;
  std::vector<int> owners_;
  double last_curvature_per_m_ = 0;
  Pose2d pose_;             // Odometry, or dead reckoning where there is none.
  double from_line_m_ = 0;  // The robot's offset from the line (+ = left of it).
  std::optional<double> last_target_from_line_m_;
  bool narrow_going_ = false;
  bool one_at_a_time_going_ = false;
  bool free_space_going_ = false;
  std::optional<cv::Point2d> free_space_none_at_;  // Where a look found no way (odometry).
  std::chrono::nanoseconds free_space_none_since_{0};
  bool said_narrow_ = false;  // kNarrowWay said for the way past now.  // The last plan was a
                              // narrow way (PassInputs::narrow_going).
  WayState way_ = WayState::kOnLine;
  PassSide pass_side_ = PassSide::kNone;     // Said.
  PassSide pending_side_ = PassSide::kNone;  // Chosen, not yet said.
  // The last "Going around" said: its side and where along the corridor, so that a pass that
  // ends and begins again beside the same thing is not said twice.
  PassSide last_said_side_ = PassSide::kNone;
  cv::Point2d last_said_at_;  // Odometry frame.
  std::chrono::nanoseconds pending_since_{0};
  std::optional<std::chrono::nanoseconds> no_gap_since_;
  bool shut_ahead_ = false;  // This period: held short by what is ahead, with no way past it.
  bool waiting_for_person_ = false;
  bool said_waiting_ = false;
  std::optional<double> corridor_yaw_;  // The corridor's direction, odometry frame.
  SteadyBearing seen_steady_;  // What vision and the walls say the corridor's direction is.
  // Left, right: a point on each wall (odometry frame), the wall taken to run along the
  // corridor's direction through it.
  std::optional<cv::Point2d> wall_at_[2];
  double wall_yaw_[2]{};  // The corridor's direction, odometry frame, when each was seen.
  std::chrono::nanoseconds wall_seen_[2]{};

  // Junctions and turns.
  void UpdateJunctions(std::chrono::nanoseconds now, ControlOutput& out, GuideEvents& events);
  // Places are kept in the odometry frame and measured from where the robot is now, along the
  // corridor's direction as it is held now: a difference of places, so that nothing depends on
  // how far odometry has run (a place kept as a coordinate along or across from odometry's
  // origin moves by that distance times any correction of the held direction).
  cv::Point2d Here() const { return {pose_.x_m, pose_.y_m}; }
  cv::Point2d Forward() const;  // The corridor's direction, a unit vector, odometry frame.
  double AheadOf(cv::Point2d place) const {
    const cv::Point2d f = Forward();
    return f.dot(place) - f.dot(Here());
  }
  std::optional<Side> pending_turn_;
  std::optional<cv::Point2d> turn_at_;  // The asked-for opening's middle, odometry frame.
  double turn_width_m_ = 0;             // And its width, as last measured.
  double asked_yaw_ = 0;  // The corridor's direction when the turn was asked, odometry frame.
  std::optional<double> turn_target_yaw_;  // Turning: toward this heading, odometry frame.
  bool turn_now_ = false;                  // Asked while stopped at the corridor's end.
  // Turning round (turn_round.hpp): asked, to face round_target_yaw_ (the corridor behind, as
  // it was when asked), and looking for room from round_from_ on (odometry frame), along a short
  // arc to where a way round has it (round_approach_) or else on along the corridor; then the
  // way round under way (round_move_, with turn_target_yaw_).
  void UpdateTurnRound(std::chrono::nanoseconds now, ControlOutput& out, GuideEvents& events);
  bool round_asked_ = false;
  cv::Point2d round_from_;
  double round_target_yaw_ = 0;
  std::optional<TurnRoundApproach> round_approach_;
  std::optional<TurnRoundMove> round_move_;
  bool round_said_further_ = false;  // kTurnRoundFurtherOn said for this turn round.
  // Called beside from single file for the turn round: standing until then.
  std::chrono::nanoseconds round_calling_until_{0};
  bool round_held_ = false;  // This period: the way round's rest has no room; standing.
  std::optional<std::chrono::nanoseconds> round_held_since_;
  std::vector<cv::Point2d> announced_[2];  // Openings said: their middles, odometry frame.
  std::optional<std::chrono::nanoseconds> last_announced_;
};

}  // namespace idog::nav
