// A pseudo-terminal for the device emulators: the emulator holds the master side on an Asio
// stream descriptor, and the driver opens the slave by its path, as it would open
// /dev/ttyACM0. An optional symlink gives it a stable name across hang-ups.
#pragma once

#include <utility>

#include <string>

#include <boost/asio.hpp>

namespace idog::testing {

class Pty {
 public:
  explicit Pty(boost::asio::any_io_executor executor) : master_(executor) {}
  ~Pty() { Close(); }

  // Opens a new pty in raw mode; points `link` (if not empty) at its slave. False on failure.
  bool Open(const std::string& link);
  // Closes the master (the slave side sees a hang-up) and removes the link, as a device's
  // name vanishes when it is unplugged.
  void Close();
  bool is_open() const { return master_.is_open(); }
  const std::string& slave_path() const { return slave_path_; }
  boost::asio::posix::stream_descriptor& master() { return master_; }

 private:
  boost::asio::posix::stream_descriptor master_;
  std::string slave_path_, link_;
};

}  // namespace idog::testing
