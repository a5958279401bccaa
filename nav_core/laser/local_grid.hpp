// The laser's free space around the robot, kept between scans (beyond the paper: the paper's
// laser only stops the robot, section 3.3). A square grid in the odometry frame, centred on the
// robot and moved with it, as a rolling costmap is: each scan's rays clear the cells they cross,
// its returns mark the cells they end in, and what is not seen again fades (a thing passed
// stays known while the user walks by it, out of the laser's view behind the robot; a thing
// taken away is forgotten). Returns of people walking are not marked where they are: each one's
// track is swept along its motion for the next seconds instead, so that a way is not planned
// into where they are going. Pure: time and data are arguments.
#pragma once

#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "nav_core/common/geometry.hpp"
#include "nav_core/common/status.hpp"

namespace idog::nav {

struct LocalGridOptions {
  // Fine enough that a clearance is known to a few centimetres (a user's 0.1 m is what is
  // planned for), large enough for the way planned 4 m ahead and the user beside.
  double cell_m = 0.025;
  double size_m = 10.0;   // Across the square, centred on the robot.
  double memory_s = 30.0;  // A mark not seen again fades out within this.
  // A ray through a marked cell takes this much of its mark away (1 = a mark is whole): a
  // thing seen once is not forgotten at the first ray that grazes it.
  double clear_step = 0.5;
  // How far along the laser's mount is from the robot's centre (forward): where rays start.
  double sensor_x_m = 0.10;
  // A thing's depth behind the face the laser sees is unknown: this far beyond each return,
  // what has not been seen counts as the thing's (a box's side not yet seen is not free space
  // to plan a way beside it through).
  double shadow_m = 0.4;
  // The laser's beams (URG-04LX: 240 degrees in steps of 360/1024 degrees): a beam with no
  // return among the scan's found nothing within its range, and clears its ray this far.
  double fov_deg = 240.0;
  double step_deg = 360.0 / 1024.0;
  double no_return_clear_m = 4.0;
  Status Validate() const;
};

// Someone walking: where they are, their velocity and their size (odometry frame).
struct MovingBody {
  cv::Point2d position_m;
  cv::Point2d velocity_mps;
  double radius_m = 0.25;
};

class LocalGrid {
 public:
  explicit LocalGrid(const LocalGridOptions& options = {});

  // One scan taken at t_s from `pose` (odometry frame): returns in the robot frame; a return
  // with skip[i] set (someone walking) clears its ray but marks nothing.
  void AddScan(double t_s, double pose_x_m, double pose_y_m, double pose_yaw_rad,
               const std::vector<cv::Point2d>& returns_robot_frame, const std::vector<bool>& skip);
  // The people walking, swept from where they are along their velocity for horizon_s (replaces
  // the last sweep).
  void SweepPeople(const std::vector<MovingBody>& people, double horizon_s);
  void Clear();

  // From p (odometry frame) to the nearest marked, shadowed or swept cell's edge, metres; `far` when
  // nothing is within the grid, or p is outside it.
  double Clearance(cv::Point2d p) const;
  // From p (odometry frame) to the nearest marked cell's edge, looking only within `within_m`
  // (`within_m` when none is): what stands still near a point, without the whole distance field
  // (a few hundred cells, not the grid's 160 000).
  double MarkedClearance(cv::Point2d p, double within_m) const;
  bool Marked(cv::Point2d p) const;  // A thing is there (not a person's sweep).
  bool Swept(cv::Point2d p) const;   // Someone walking is there or going there.
  bool Shadowed(cv::Point2d p) const;  // Just behind a return, not seen: maybe the thing's.
  // Seen: a ray or a return has been in the cell, or one within 0.1 m of it, within memory_s.
  bool Seen(cv::Point2d p) const;
  double far_m() const { return options_.size_m; }
  const LocalGridOptions& options() const { return options_; }
  int cells() const { return n_; }
  // The corner of cell (0, 0), in the grid's own frame: the robot's pose at the first scan (so
  // that nothing the grid says depends on where odometry began or which way it faced).
  cv::Point2d origin() const { return origin_; }

 private:
  bool Cell(cv::Point2d odometry_point, int& col, int& row) const;
  bool GridCell(cv::Point2d grid_point, int& col, int& row) const;
  void Recentre(cv::Point2d robot);
  void Decay(double t_s);
  void UpdateDistance() const;

  LocalGridOptions options_;
  int n_ = 0;
  cv::Point2d origin_;
  Pose2d frame_;  // The grid's frame in the odometry frame.
  bool started_ = false;
  double last_t_s_ = 0;
  cv::Mat1f mark_;      // 0..1: the evidence that a thing is there.
  cv::Mat1f seen_at_;   // When a ray or a return last was in the cell (s; -inf: never).
  cv::Mat1b swept_;     // Someone walking is there or going there.
  cv::Mat1b shadow_;    // Behind the last scan's returns, unseen.
  mutable cv::Mat1f distance_;  // To the nearest marked or swept cell's centre, in cells.
  mutable bool distance_valid_ = false;
};

}  // namespace idog::nav
