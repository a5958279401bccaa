#include "tests/emulators/pty.hpp"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cstdio>

namespace idog::testing {

bool Pty::Open(const std::string& link) {
  Close();
  int master = -1, slave = -1;
  char name[256] = {};
  termios raw{};
  cfmakeraw(&raw);
  if (openpty(&master, &slave, name, &raw, nullptr) != 0) return false;
  // Keep no slave fd here: with one open, the master never sees the driver hang up, and the
  // driver would not see ours.
  ::close(slave);
  slave_path_ = name;
  master_.assign(master);
  link_ = link;
  if (!link_.empty()) {
    ::unlink(link_.c_str());
    if (::symlink(slave_path_.c_str(), link_.c_str()) != 0) return false;
  }
  return true;
}

void Pty::Close() {
  boost::system::error_code ec;
  if (master_.is_open()) master_.close(ec);
  // An unplugged device's name disappears too.
  if (!link_.empty()) ::unlink(link_.c_str());
}

}  // namespace idog::testing
