// An iRobot Create on a pseudo-terminal, for running `idog` against by hand:
//   build/tests/create_emulator --link /tmp/create0
#include <csignal>
#include <cstdio>
#include <cstring>

#include "tests/emulators/create_emulator.hpp"

int main(int argc, char** argv) {
  idog::testing::CreateEmulatorOptions o;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--link") && i + 1 < argc) {
      o.link = argv[++i];
    } else {
      std::fprintf(stderr, "usage: create_emulator [--link PATH]\n");
      return 2;
    }
  }
  boost::asio::io_context io;
  idog::testing::CreateEmulator emu(io.get_executor(), o);
  if (!emu.Start()) {
    std::fprintf(stderr, "create_emulator: cannot open a pseudo-terminal%s\n",
                 o.link.empty() ? "" : " or its link");
    return 1;
  }
  std::printf("iRobot Create emulator on %s\n", emu.path().c_str());
  std::fflush(stdout);
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code&, int) { io.stop(); });
  io.run();
  return 0;
}
