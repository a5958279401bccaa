// A Hokuyo URG-04LX emulator on a pseudo-terminal. It speaks SCIP 2.0 byte for byte as the real
// sensor does (../shared/specs/scip2.md): QT, SCIP2.0, VV, PP, II (the real unit's replies,
// ../shared/data/lidar/urg04lx-info-replies), BM, GD, MD (continuous or N scans), RS, and "0E"
// for anything else. MD streams the scans it was given at 10 Hz, in a loop. Faults can be
// injected: an obstacle in front, a stall, garbage, a hang-up (the pty disappears, and comes
// back on Reappear() under the same symlink), and a unit that boots in SCIP 1.1.
#pragma once

#include <utility>

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <boost/asio.hpp>

#include "devices/common/write_queue.hpp"

#include "tests/emulators/pty.hpp"

namespace idog::testing {

struct UrgEmulatorOptions {
  std::vector<std::vector<std::uint16_t>> scans;  // 682 ranges each (steps 44..725), replayed.
  std::vector<std::uint32_t> timestamps_ms;       // Per scan; empty = the emulator's clock.
  std::string link;                               // Symlink to the pty slave; may be empty.
  std::chrono::milliseconds scan_period{100};     // 600 rpm.
  bool boots_in_scip11 = false;
};

class UrgEmulator {
 public:
  UrgEmulator(boost::asio::any_io_executor executor, UrgEmulatorOptions options);

  bool Start();  // Opens the pty; false if it cannot.
  // The path a driver opens: the symlink if one was asked for, else the slave.
  std::string path() const;

  // Ranges inside +-half_width_deg of straight ahead read `range_mm` from now on (0 = clear).
  void InjectObstacle(std::uint16_t range_mm, double half_width_deg);
  void InjectStall(bool stalled);
  void InjectGarbage(const std::string& bytes);
  void HangUp();
  bool Reappear();

  const std::vector<std::string>& commands() const { return commands_; }
  long blocks_sent() const { return blocks_sent_; }
  bool streaming() const { return streaming_; }
  bool laser_on() const { return laser_on_; }

 private:
  void Read();
  void OnLine(const std::string& line);
  void Write(std::string bytes);
  void Tick();
  std::string Block();
  std::vector<std::string> NextScanLines();

  boost::asio::any_io_executor executor_;
  UrgEmulatorOptions options_;
  Pty pty_;
  boost::asio::steady_timer retry_, stream_timer_;
  std::array<char, 1024> buffer_{};
  std::string line_;
  devices::WriteQueue<boost::asio::posix::stream_descriptor, std::string> writes_{
      pty_.master(), [this](const boost::system::error_code&) { writes_.Clear(); }};
  std::vector<std::string> commands_;
  std::chrono::steady_clock::time_point epoch_ = std::chrono::steady_clock::now();
  bool scip2_ = true, laser_on_ = false, streaming_ = false, stalled_ = false;
  std::string md_echo_;   // The MD command being served, without its count.
  int md_remaining_ = 0;  // 0 = until QT.
  std::size_t next_scan_ = 0;
  long blocks_sent_ = 0;
  std::uint16_t obstacle_mm_ = 0;
  double obstacle_half_deg_ = 0;
  int generation_ = 0;  // Bumped on hang-up so stale handlers stop.
};

}  // namespace idog::testing
