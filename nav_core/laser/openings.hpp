// Openings beside and ahead: side corridors and doorways the laser sees as iDog
// passes them, and whether the corridor ahead goes on or ends. Pure: the returns in the robot's
// frame (as the envelope and the wall fits take them), the corridor's direction and, where the
// walls are fitted, how far they are.
//
// Along each wall, in 0.1 m bins of distance along the corridor, a bin is closed when a return
// lies on the wall's line there, open when a beam crossed the line there and went on at least
// band_m beyond it (or, within the laser's range, no beam came back from it at all), and unknown
// when something nearer hides it. An opening is a run of open bins with a closed bin at each
// end (both of its edges seen), at least min_width_m wide and min_depth_m deep.
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core/types.hpp>

namespace idog::nav {

struct OpeningOptions {
  double bin_m = 0.1;
  double behind_m = 1.5;     // Bins from this far behind the robot's centre...
  double ahead_m = 5.0;      // ...to this far ahead, along the corridor.
  double band_m = 0.25;      // A return within this of the wall's line is the wall.
  double min_width_m = 0.7;  // Narrower than a door is not an opening.
  double min_depth_m = 0.5;  // A niche is not an opening.
  double range_m = 5.0;      // Within this, a beam that came back from nowhere went on.
  double max_side_m = 3.0;   // Walls farther than this are not this corridor's.
  double end_band_m = 0.4;   // The wall across the end: returns within this along the way.
  double end_cover = 0.6;    // ...covering this share of the corridor's width, with no gap
                             // min_width_m wide (that is a narrowing: the corridor goes on).
};

enum class Side { kLeft, kRight };
const char* ToString(Side side);

struct Opening {
  Side side = Side::kLeft;
  double start_m = 0, end_m = 0;  // Along the corridor from the robot's centre (+ = ahead).
  double depth_m = 0;             // How far beyond the wall's line beams went (range_m: no return).
  // How far beyond the wall's line the beams went all across some robot-wide stretch of the
  // mouth (kPassableWidthM): one beam through a gap at an edge makes the depth, not this.
  double passable_depth_m = 0;
  double width_m() const { return end_m - start_m; }
  double centre_m() const { return 0.5 * (start_m + end_m); }
};

enum class AheadKind {
  kGoesOn,     // Nothing across the corridor within range.
  kEnds,       // A wall across it, and no opening beside its end: a dead end.
  kEndsLeft,   // A wall across it, an opening on the left at its end.
  kEndsRight,  // ... on the right.
  kEndsT,      // ... on both sides: a T.
};
const char* ToString(AheadKind kind);

struct OpeningsReport {
  std::vector<Opening> openings;      // Nearest first on each side.
  std::optional<double> left_wall_m;  // The walls' distances used (+ left, - right).
  std::optional<double> right_wall_m;
  std::optional<double> end_m;  // Where the wall across the corridor is, if any.
  AheadKind ahead = AheadKind::kGoesOn;
};

// `heading_rad`: the corridor's direction relative to the robot (+ = to the left).
// `left_wall_m` (> 0) and `right_wall_m` (< 0): the walls' distances from the robot's centre
// across the corridor, when known; otherwise estimated here from the returns beside the robot.
OpeningsReport FindOpenings(const std::vector<cv::Point2d>& points_in_robot_frame,
                            double heading_rad, std::optional<double> left_wall_m,
                            std::optional<double> right_wall_m, const OpeningOptions& options = {});

}  // namespace idog::nav
