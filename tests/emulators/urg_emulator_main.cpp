// A URG-04LX on a pseudo-terminal, for running `idog` against by hand:
//   build/tests/urg_emulator --link /tmp/urg0 [--data ../shared/data/lidar/mines-urg04lx/exp1.dat]
//   build/tests/urg_emulator --link /tmp/urg0 --corridor 2.6
// It prints the path to give as the LIDAR port and serves until interrupted. --data replays real
// URG-04LX scans; --corridor serves the scan of a straight corridor that wide, the robot in its
// middle facing along it (the walls' returns within the URG-04LX's 5.6 m, nothing beyond).
#include <numbers>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

#include "tests/emulators/urg_emulator.hpp"
#include "tests/support/lidar_data.hpp"

int main(int argc, char** argv) {
  idog::testing::UrgEmulatorOptions o;
  std::string data;
  double corridor_m = 0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--link") && i + 1 < argc) {
      o.link = argv[++i];
    } else if (!std::strcmp(argv[i], "--data") && i + 1 < argc) {
      data = argv[++i];
    } else if (!std::strcmp(argv[i], "--corridor") && i + 1 < argc) {
      corridor_m = std::atof(argv[++i]);
      if (!(corridor_m >= 0.5 && corridor_m <= 10)) {
        std::fprintf(stderr, "urg_emulator: --corridor is the width in metres, 0.5 to 10\n");
        return 2;
      }
    } else {
      std::fprintf(stderr,
                   "usage: urg_emulator [--link PATH] [--data exp1.dat | --corridor WIDTH_M]\n");
      return 2;
    }
  }
  if (!data.empty()) {
    const auto real = idog::testing::LoadMinesScans(data, 100000);
    if (real.ranges.empty()) {
      std::fprintf(stderr, "urg_emulator: no scans in %s\n", data.c_str());
      return 1;
    }
    o.scans = real.ranges;
  }
  if (corridor_m > 0) {
    // Steps 44..725, 1024 to the revolution, step 384 straight ahead (../shared/specs/scip2.md).
    std::vector<std::uint16_t> ranges;
    for (int step = 44; step <= 725; ++step) {
      const double a = (step - 384) * 2 * std::numbers::pi / 1024;
      const double s = std::abs(std::sin(a));
      const double r = s > 1e-6 ? corridor_m / 2 / s : 1e9;
      ranges.push_back(r <= 5.6 ? static_cast<std::uint16_t>(std::lround(r * 1000)) : 0);
    }
    o.scans = {ranges};
  }
  boost::asio::io_context io;
  idog::testing::UrgEmulator emu(io.get_executor(), o);
  if (!emu.Start()) {
    std::fprintf(stderr, "urg_emulator: cannot open a pseudo-terminal%s\n",
                 o.link.empty() ? "" : " or its link");
    return 1;
  }
  std::printf("URG-04LX emulator on %s (%zu scans)\n", emu.path().c_str(), o.scans.size());
  std::fflush(stdout);
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code&, int) { io.stop(); });
  io.run();
  return 0;
}
