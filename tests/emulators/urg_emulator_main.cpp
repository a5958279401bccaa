// A URG-04LX on a pseudo-terminal, for running `idog` against by hand:
//   build/tests/urg_emulator --link /tmp/urg0 [--data ../shared/data/lidar/mines-urg04lx/exp1.dat]
// It prints the path to give as the LIDAR port and serves until interrupted.
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

#include "tests/emulators/urg_emulator.hpp"
#include "tests/support/lidar_data.hpp"

int main(int argc, char** argv) {
  idog::testing::UrgEmulatorOptions o;
  std::string data;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--link") && i + 1 < argc) {
      o.link = argv[++i];
    } else if (!std::strcmp(argv[i], "--data") && i + 1 < argc) {
      data = argv[++i];
    } else {
      std::fprintf(stderr, "usage: urg_emulator [--link PATH] [--data exp1.dat]\n");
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
