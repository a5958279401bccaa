// A simulated webcam: renders what a pinhole camera on the robot sees of the World, with
// textures, lighting, blur and sensor noise, so that the vision pipeline meets the same kinds of
// edges and clutter it meets in real corridors.
//
// It renders by columns, as walls are vertical: a level camera (no tilt) sees every vertical
// edge of the world as an image column, so one ray per column in the ground plane finds the
// wall (the corridor's, the facades', or the first solid cell of a floor plan) and the
// obstacles it passes, and each of those covers the span of rows its height fills at its
// distance, painted over the floor and ceiling (drawn row by row: along a row the floor is at
// one distance) from the farthest to the nearest. The camera's tilt is a rotation about its
// centre (a pitch): each row of the tilted image is a row of a level camera, scaled across, so
// the level image is rendered at those rows and each row resampled.
#pragma once

#include <cstdint>
#include <vector>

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

  // An 8-bit grey frame of the world at time t from the robot's pose (the world has no colour;
  // every consumer of frames takes grey as it takes BGR, and a BGR copy cost a conversion here
  // and another back in the vision module, issue 13). `frame_index` picks the noise, so a run
  // is reproducible. Safe to call from one thread at a time per camera.
  cv::Mat Render(const World& world, const RobotPose& pose, double t_s,
                 std::uint64_t frame_index) const;

  const CameraModel& model() const { return model_; }

 private:
  void RenderLevel(const World& w, const RobotPose& pose, double t_s, cv::Mat& out) const;

  CameraModel model_;
  // The level camera's image: its size, and per column the ray's leftward slope (forward = 1),
  // per row its upward slope (decreasing down the image).
  int level_cols_ = 0, level_rows_ = 0;
  std::vector<double> col_left_, row_up_;
  // Per row, where the tilted image's columns fall in the level row: column 0's place and the
  // step per column, 16.16 fixed point.
  std::vector<std::int64_t> row_x0_, row_dx_;
  // Noise, made once: each frame adds the positive and takes away the negative part of a window
  // of one of these, at an offset the frame index picks, so frames differ and a run repeats.
  std::vector<cv::Mat> noise_up_, noise_down_;
  mutable cv::Mat level_, gray_;                  // Working images, kept between frames,
  mutable std::vector<std::uint16_t> blur_rows_;  // and the blur's scratch rows.
  // Per level column, the wall's distance and the rows it covers (first > last: none).
  mutable std::vector<double> wall_t_;
  mutable std::vector<int> wall_first_, wall_last_;
  // Per level column, a plain wall's rows (face first..split-1, baseboard split..last; none when
  // first > last) and its two shades, drawn a row at a time with the floor.
  mutable std::vector<std::int16_t> plain_first_, plain_split_, plain_last_;
  mutable std::vector<std::uint8_t> plain_face_, plain_base_;
  mutable std::vector<std::uint8_t> row_shades_;  // One row of the floor or ceiling, shaded,
  mutable std::vector<std::uint8_t> row_open_;    // and where no wall stands in front of it.
};

}  // namespace idog::devices::sim
