// Draws a corridor in perspective whose vanishing point is known exactly: walls, floor and
// ceiling meeting at the VP, floor tiles and baseboards converging on it, door frames, optional
// clutter lines that point nowhere in particular, sensor noise and blur. Used by `idog
// selftest` (the vision check), the tests and tools/make_sample_corridor (the README's sample
// image). The rest of devices/sim renders real 3-D worlds; this is a 2-D drawing with a known
// answer.
#pragma once

#include <cstdint>

#include <opencv2/core/mat.hpp>

namespace idog::devices::sim {

struct SyntheticCorridorOptions {
  cv::Size size{640, 480};
  cv::Point2d vp{320.0, 240.0};  // Where every corridor line meets, px.
  double far_fraction = 0.12;    // Size of the corridor's far end relative to the near frame.
  int floor_tiles = 6;           // Tile seams on the floor converging on the VP.
  int doors_per_wall = 2;
  int clutter_lines = 0;     // Random outlier line segments.
  double noise_sigma = 4.0;  // Gaussian pixel noise, grey levels.
  double blur_sigma = 0.8;   // Gaussian blur, px; 0 = off.
  std::uint64_t seed = 1;
};

// 8-bit BGR image.
cv::Mat DrawSyntheticCorridor(const SyntheticCorridorOptions& options);

}  // namespace idog::devices::sim
