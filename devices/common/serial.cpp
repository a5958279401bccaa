#include "devices/common/serial.hpp"

#include <errno.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace idog::devices {

namespace fs = std::filesystem;

std::string SerialPortHolder(const std::string& path) {
  std::error_code ec;
  const fs::path target = fs::canonical(path, ec);
  if (ec) return "";
  const std::string self = std::to_string(getpid());
  for (const auto& proc : fs::directory_iterator("/proc", ec)) {
    const std::string pid = proc.path().filename().string();
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos || pid == self) {
      continue;
    }
    std::error_code fd_ec;
    for (const auto& fd : fs::directory_iterator(proc.path() / "fd", fd_ec)) {
      std::error_code link_ec;
      if (fs::read_symlink(fd.path(), link_ec) == target) {
        std::ifstream comm(proc.path() / "comm");
        std::string name;
        std::getline(comm, name);
        return (name.empty() ? "a program" : name) + " (pid " + pid + ")";
      }
    }
  }
  return "";
}

boost::system::error_code OpenSerial(boost::asio::serial_port& port, const std::string& path,
                                     unsigned baud, std::string* holder) {
  boost::system::error_code ec;
  port.open(path, ec);
  if (ec) {
    if (ec == boost::system::errc::device_or_resource_busy && holder) {
      const std::string who = SerialPortHolder(path);
      *holder = who.empty() ? "another program" : who;
    }
    return ec;
  }
  const int fd = port.native_handle();
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    boost::system::error_code ignored;
    port.close(ignored);
    if (holder) {
      const std::string who = SerialPortHolder(path);
      *holder = who.empty() ? "another program" : who;
    }
    return err == EWOULDBLOCK ? make_error_code(boost::system::errc::device_or_resource_busy)
                              : boost::system::error_code(err, boost::system::system_category());
  }
  // Not a terminal (a test's pipe): nothing to make exclusive.
  ioctl(fd, TIOCEXCL);
  using sp = boost::asio::serial_port_base;
  boost::system::error_code ignored;
  port.set_option(sp::baud_rate(baud), ignored);
  port.set_option(sp::character_size(8), ignored);
  port.set_option(sp::parity(sp::parity::none), ignored);
  port.set_option(sp::stop_bits(sp::stop_bits::one), ignored);
  port.set_option(sp::flow_control(sp::flow_control::none), ignored);
  return ec;
}

}  // namespace idog::devices
