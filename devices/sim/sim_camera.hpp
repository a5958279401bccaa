// A simulated webcam: renders what a pinhole camera on the robot sees of the World, by casting
// one ray per pixel against the floor, ceiling, walls, door frames, facades and obstacles, with
// textures, lighting, blur and sensor noise, so that the vision pipeline meets the same kinds of
// edges and clutter it meets in real corridors.
#pragma once

#include <cstdint>

#include <opencv2/core/mat.hpp>

#include "devices/sim/world.hpp"

namespace idog::devices::sim {

struct CameraModel {
  int width = 640;
  int height = 480;
  double hfov_deg = 60.0;    // Horizontal field of view.
  double height_m = 0.9;     // Above the floor (on the handle's mast).
  double tilt_deg = 3.0;     // Pitch down (+) or up (-).
  double forward_m = 0.1;    // Ahead of the robot's centre.
  double noise_sigma = 3.0;  // Sensor noise, grey levels (grows relatively in dim light).
  double blur_sigma = 0.7;

  double FocalPx() const;
};

struct RobotPose {
  double x_m = 0, y_m = 0, yaw_rad = 0;
};

class SimCamera {
 public:
  explicit SimCamera(const CameraModel& model);

  // An 8-bit BGR frame of the world at time t from the robot's pose. `frame_index` seeds the
  // noise, so a run is reproducible.
  cv::Mat Render(const World& world, const RobotPose& pose, double t_s,
                 std::uint64_t frame_index) const;

  const CameraModel& model() const { return model_; }

 private:
  CameraModel model_;
  cv::Mat rays_;  // Per pixel (forward, left, up) direction in the robot frame, tilt applied.
};

}  // namespace idog::devices::sim
