// Real URG-04LX scans from ../shared/data/lidar/mines-urg04lx/exp1.dat (see its README): the
// first 682 values of each line are one scan of steps 44..725; the time stamp is the host time
// in ms, mod 2^24.
#pragma once

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace idog::testing {

struct RealScans {
  std::vector<std::vector<std::uint16_t>> ranges;
  std::vector<std::uint32_t> timestamps_ms;
};

inline RealScans LoadMinesScans(const std::string& path, int max_scans) {
  RealScans out;
  std::ifstream in(path);
  std::string line;
  while (static_cast<int>(out.ranges.size()) < max_scans && std::getline(in, line)) {
    std::istringstream ss(line);
    std::vector<std::string> cols;
    for (std::string c; ss >> c;) cols.push_back(c);
    if (cols.size() < 24 + 682) continue;
    out.timestamps_ms.push_back(
        static_cast<std::uint32_t>((std::stoull(cols[0]) / 1000) % (1u << 24)));
    std::vector<std::uint16_t> r;
    for (int i = 24; i < 24 + 682; ++i)
      r.push_back(static_cast<std::uint16_t>(std::stoi(cols[static_cast<std::size_t>(i)])));
    out.ranges.push_back(std::move(r));
  }
  return out;
}

}  // namespace idog::testing
