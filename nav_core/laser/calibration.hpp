// Calibration from what the sensors see in a straight corridor (`idog calibrate`): where the
// laser is turned on the robot, and the camera's tilt and field of view. Pure: the views come in.
//
// The laser's turn (yaw): the walls in the laser's own frame give the corridor's direction
// there, but a laser turned left and a robot turned right look the same. Driving straight ahead
// by odometry tells them apart: the robot's own heading across the corridor is how fast it
// closes on a wall (the distance to a wall, from the laser, does not depend on how the laser is
// turned). Then the laser's turn is the corridor's direction from the robot less the one the
// laser sees.
// The camera: turned to a few headings (measured by the calibrated laser's walls), the
// vanishing point moves across the picture as f tan(heading); its height in the picture is the
// tilt (a level direction's vanishing point is f tan(tilt) above the middle).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

namespace idog::nav {

// One standstill: averages over its scans and frames.
struct CalibrationView {
  std::optional<double> corridor_rad;     // The corridor's direction in the laser's frame, + left.
  std::optional<double> left_m, right_m;  // The laser's distance to each wall, across it.
  std::optional<cv::Point2d> vp_px;       // The vanishing point, in pixels.
};

// Collects a standstill's scans and frames into one view.
class ViewAverager {
 public:
  // Returns in the laser's own frame (x ahead of it, y left), metres.
  void AddScan(const std::vector<cv::Point2d>& points_in_laser_frame);
  void AddVanishingPoint(const cv::Point2d& vp_px);
  CalibrationView View() const;
  int scans() const { return scans_; }
  int frames() const { return static_cast<int>(vps_.size()); }

 private:
  int scans_ = 0;
  std::vector<double> corridor_, left_, right_;
  std::vector<cv::Point2d> vps_;
};

struct LaserYawFit {
  std::optional<double> yaw_rad;            // The laser's turn on the robot, + left.
  std::optional<double> robot_heading_rad;  // The robot's heading from the corridor's, + left.
  std::string problem;                      // Why there is none.
};
// From the views before and after driving `driven_m` straight ahead.
LaserYawFit LaserYawFromDrive(const CalibrationView& before, const CalibrationView& after,
                              double driven_m);

struct CameraFit {
  std::optional<double> tilt_rad;  // Pitched down, +.
  std::optional<double> hfov_rad;
  std::optional<double> pan_rad;   // Turned left on the robot, +.
  std::string problem;
};
// From views at different headings and the laser's turn; the picture's size and principal point.
CameraFit CameraFromViews(const std::vector<CalibrationView>& views, double laser_yaw_rad,
                          cv::Size image, cv::Point2d principal_px);

}  // namespace idog::nav
