// Writes the sample corridor image the README's first command runs `idog vp` on: a drawn
// corridor whose vanishing point is known (printed), so a newcomer can check the answer.
#include <cstdio>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "devices/sim/synthetic_corridor.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_sample_corridor OUTPUT.png\n");
    return 2;
  }
  idog::devices::sim::SyntheticCorridorOptions o;
  o.vp = {352.0, 228.0};
  o.clutter_lines = 6;
  o.seed = 7;
  if (!cv::imwrite(argv[1], idog::devices::sim::DrawSyntheticCorridor(o))) {
    std::fprintf(stderr, "make_sample_corridor: cannot write %s\n", argv[1]);
    return 1;
  }
  std::printf("wrote %s: a 640x480 corridor whose vanishing point is at (%.0f, %.0f)\n", argv[1],
              o.vp.x, o.vp.y);
  return 0;
}
