// Moving returns (beyond the paper): the laser's returns that are not walls are grouped
// into objects, scan by scan, and followed across scans in the odometry frame, so that a person
// walking is told from a box the robot walks past, and their velocity is known. One object is a
// run of returns, in bearing order, with no gap wider than `cluster_gap_m` between neighbours and
// no wider than `max_object_m` (wider is a structure, not a person). Each object is matched to
// the nearest track predicted to this scan, within `gate_m`; its velocity is low-passed from
// position differences. A track unseen for `forget_s` is dropped. Pure: time is an argument.
#pragma once

#include <vector>

#include <opencv2/core/types.hpp>

#include "nav_core/common/geometry.hpp"

namespace idog::nav {

struct TrackerOptions {
  double cluster_gap_m = 0.25;
  double max_object_m = 1.2;
  double gate_m = 0.6;
  double velocity_gain = 0.3;  // Share of the new measurement in the velocity, 0..1.
  double forget_s = 1.0;
  double moving_mps = 0.35;  // Faster than this, seen `min_hits` times: moving.
  int min_hits = 4;
};

struct Track {
  int id = 0;
  cv::Point2d position_m;    // Odometry frame: the centroid of the returns seen.
  cv::Point2d velocity_mps;  // Odometry frame.
  double first_seen_s = 0, last_seen_s = 0;
  int hits = 0;
  double size_m = 0;  // Extent of the returns last seen.
  int returns = 0;    // How many they were.
};

class PeopleTracker {
 public:
  explicit PeopleTracker(const TrackerOptions& options = {}) : options_(options) {}

  // Groups `points` (robot frame) whose `skip` flag is false (walls), matches the groups to the
  // tracks, and returns, for each point, the index into tracks() of its track, or -1.
  std::vector<int> Update(double now_s, const Pose2d& robot, const std::vector<cv::Point2d>& points,
                          const std::vector<bool>& skip);

  const std::vector<Track>& tracks() const { return tracks_; }
  bool Moving(const Track& t) const;
  void Clear() { tracks_.clear(); }

 private:
  TrackerOptions options_;
  std::vector<Track> tracks_;
  double last_s_ = 0;
  int next_id_ = 1;
};

}  // namespace idog::nav
