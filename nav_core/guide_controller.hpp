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

#include "nav_core/drive_command.hpp"
#include "nav_core/guide_state.hpp"
#include "nav_core/passing.hpp"
#include "nav_core/people_tracker.hpp"
#include "nav_core/pid.hpp"
#include "nav_core/safety_envelope.hpp"
#include "nav_core/status.hpp"
#include "nav_core/wall_centering.hpp"

namespace idog::nav {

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
  PassingOptions passing;  // Getting past what is in the way (issue 12).
  TrackerOptions tracker;
  WallCenteringOptions walls;
  GuideStateOptions state;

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
  double speed_limit_mps = 1e9;       // From what is near (PlanSpeedLimit).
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

  // The way past (issue 12).
  void UpdateWay(std::chrono::nanoseconds now, const ControlInputs& in, double dt,
                 ControlOutput& out, GuideEvents& events);
  void ResetWay();
  PeopleTracker tracker_;
  std::uint64_t last_scan_ = 0;
  std::vector<int> owners_;
  double last_curvature_per_m_ = 0;
  Pose2d pose_;             // Odometry, or dead reckoning where there is none.
  double from_line_m_ = 0;  // The robot's offset from the line (+ = left of it).
  std::optional<double> last_target_from_line_m_;
  WayState way_ = WayState::kOnLine;
  PassSide pass_side_ = PassSide::kNone;     // Said.
  PassSide pending_side_ = PassSide::kNone;  // Chosen, not yet said.
  std::chrono::nanoseconds pending_since_{0};
  std::optional<std::chrono::nanoseconds> no_gap_since_;
  bool waiting_for_person_ = false;
  bool said_waiting_ = false;
  std::optional<double> corridor_yaw_;      // The corridor's direction, odometry frame.
  std::optional<double> wall_across_m_[2];  // Left, right: across the corridor, odometry frame.
  std::chrono::nanoseconds wall_seen_[2]{};
};

}  // namespace idog::nav
