// Real corridor scans from the CARMEN logs in ../shared/data/lidar (see their READMEs): FLASER
// lines, n ranges in metres from -90 degrees to +90 (right to left), then the corrected pose
// x y theta in the map frame. For the opening finder's tests the returns are seen as iDog's
// URG-04LX would: within its 5.6 m range (farther, or no return, is no point).
#pragma once

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

namespace idog::testing {

struct CarmenScan {
  int index = 0;  // Of the FLASER lines in the log, from 0.
  std::vector<double> ranges_m;
  double x_m = 0, y_m = 0, theta_rad = 0;

  // The returns within max_range_m, in the robot's frame (x forward, y left).
  std::vector<cv::Point2d> Points(double max_range_m = 5.6) const {
    std::vector<cv::Point2d> out;
    const int n = static_cast<int>(ranges_m.size());
    const double step = (n == 181 || n == 361) ? M_PI / (n - 1) : M_PI / n;
    for (int i = 0; i < n; ++i) {
      const double r = ranges_m[static_cast<std::size_t>(i)];
      if (!(r > 0.02 && r <= max_range_m)) continue;
      const double a = -M_PI / 2 + i * step;
      out.push_back({r * std::cos(a), r * std::sin(a)});
    }
    return out;
  }
};

namespace carmen_detail {

inline bool ParseFlaser(const std::string& line, int index, CarmenScan& s) {
  std::istringstream ss(line.substr(7));
  int n = 0;
  ss >> n;
  if (!ss || n <= 0 || n > 10000) return false;
  s.index = index;
  s.ranges_m.resize(static_cast<std::size_t>(n));
  for (double& r : s.ranges_m) ss >> r;
  ss >> s.x_m >> s.y_m >> s.theta_rad;
  return static_cast<bool>(ss);
}

}  // namespace carmen_detail

// The FLASER scans whose index is in `wanted` (ascending), read from `path`.
inline std::vector<CarmenScan> LoadCarmenScans(const std::string& path,
                                               const std::vector<int>& wanted) {
  std::vector<CarmenScan> out;
  std::ifstream in(path);
  std::string line;
  int index = -1;
  std::size_t next = 0;
  while (next < wanted.size() && std::getline(in, line)) {
    if (line.rfind("FLASER ", 0) != 0) continue;
    ++index;
    if (index != wanted[next]) continue;
    ++next;
    CarmenScan s;
    if (carmen_detail::ParseFlaser(line, index, s)) out.push_back(std::move(s));
  }
  return out;
}

// Every FLASER scan in the log, in order.
inline std::vector<CarmenScan> LoadAllCarmenScans(const std::string& path) {
  std::vector<CarmenScan> out;
  std::ifstream in(path);
  std::string line;
  int index = -1;
  while (std::getline(in, line)) {
    if (line.rfind("FLASER ", 0) != 0) continue;
    ++index;
    CarmenScan s;
    if (carmen_detail::ParseFlaser(line, index, s)) out.push_back(std::move(s));
  }
  return out;
}

}  // namespace idog::testing
