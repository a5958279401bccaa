// A simulated Hokuyo URG-04LX (paper 3.3; ../shared/specs/scip2.md): 682 beams over 240 degrees,
// 0.3515625 degrees a step, millimetre ranges with noise, and the error code for no return
// beyond 5.6 m, ray-cast in the plane of the sensor against walls, facades and obstacles.
#pragma once

#include <cstdint>
#include <random>

#include "devices/sim/sim_camera.hpp"
#include "devices/sim/world.hpp"
#include "nav_core/laser/laser_scan.hpp"

namespace idog::devices::sim {

struct LidarModel {
  nav::ScanGeometry geometry;  // URG-04LX: steps 44..725.
  int beams = 682;
  nav::LaserMount mount;             // On the robot.
  double noise_mm = 10.0;            // Range noise, 1 sigma (URG-04LX: 10 mm up to 1 m).
  std::uint16_t no_return_code = 0;  // Error code written for beams that hit nothing in range.
};

class SimLidar {
 public:
  explicit SimLidar(const LidarModel& model, std::uint64_t seed = 1) : model_(model), rng_(seed) {}

  nav::LaserScan Scan(const World& world, const RobotPose& pose, double t_s);
  const LidarModel& model() const { return model_; }

 private:
  LidarModel model_;
  std::mt19937_64 rng_;
};

}  // namespace idog::devices::sim
