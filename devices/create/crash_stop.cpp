#include "devices/create/crash_stop.hpp"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <atomic>

namespace idog::devices::create {
namespace {

constexpr int kSlots = 4;
std::array<std::atomic<int>, kSlots> g_fds = {-1, -1, -1, -1};

constexpr std::array<std::uint8_t, kStopSequenceBytes> MakeSequence(std::uint8_t mode_opcode) {
  std::array<std::uint8_t, kStopSequenceBytes> s{};  // The resync zeros.
  std::size_t i = kResyncBytes;
  // Drive (137), velocity 0, radius 0x8000 (straight).
  constexpr std::uint8_t kDriveStop[] = {137, 0, 0, 0x80, 0x00};
  for (int k = 0; k < 2; ++k) {
    for (std::uint8_t b : kDriveStop) s[i++] = b;
  }
  s[i++] = 150;  // Pause/Resume Stream: pause.
  s[i++] = 0;
  s[i++] = mode_opcode;
  return s;
}

constexpr auto kPassiveSequence = MakeSequence(128);
constexpr auto kSafeSequence = MakeSequence(131);

void OnCrash(int sig) {
  CrashStopNow();
  signal(sig, SIG_DFL);
  raise(sig);
}

bool WriteAll(int fd, const std::uint8_t* p, std::size_t n) noexcept {
  // A few short waits at most when the port's buffer is full: a port that takes nothing in
  // 50 ms is not going to.
  for (int tries = 0; n > 0 && tries < 50;) {
    const ssize_t w = write(fd, p, n);
    if (w > 0) {
      p += w;
      n -= static_cast<std::size_t>(w);
    } else if (w < 0 && errno == EINTR) {
      continue;
    } else if (w < 0 && errno == EAGAIN) {
      ++tries;
      const timespec ms{0, 1000000};
      nanosleep(&ms, nullptr);
    } else {
      return false;
    }
  }
  return n == 0;
}

}  // namespace

std::span<const std::uint8_t> StopSequence(StopMode mode) {
  return mode == StopMode::kSafe ? std::span<const std::uint8_t>(kSafeSequence)
                                 : std::span<const std::uint8_t>(kPassiveSequence);
}

bool WriteStopSequence(int fd, StopMode mode) noexcept {
  if (fd < 0) return false;
  tcflush(fd, TCOFLUSH);  // Not a tty (a test's pipe): nothing to discard.
  const auto s = StopSequence(mode);
  return WriteAll(fd, s.data(), s.size());
}

int WriteBaseStop(const char* path, StopMode mode) noexcept {
  const int fd = open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return errno;
  termios t{};
  if (tcgetattr(fd, &t) == 0) {
    cfmakeraw(&t);
    cfsetispeed(&t, B57600);
    cfsetospeed(&t, B57600);
    t.c_cflag |= CLOCAL | CREAD;
    t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
    tcsetattr(fd, TCSANOW, &t);
  }
  const bool ok = WriteStopSequence(fd, mode);
  const int err = ok ? 0 : (errno != 0 ? errno : EIO);
  if (ok) tcdrain(fd);
  close(fd);
  return err;
}

void CrashStopNow() noexcept {
  for (auto& slot : g_fds) {
    const int fd = slot.load();
    if (fd >= 0) WriteStopSequence(fd, StopMode::kPassive);
  }
}

void RegisterCrashStopFd(int fd) {
  for (auto& slot : g_fds) {
    int expected = -1;
    if (slot.compare_exchange_strong(expected, fd)) return;
  }
}

void UnregisterCrashStopFd(int fd) {
  for (auto& slot : g_fds) {
    int expected = fd;
    slot.compare_exchange_strong(expected, -1);
  }
}

void InstallCrashStop() {
  static std::atomic<bool> installed{false};
  if (installed.exchange(true)) return;
  struct sigaction sa {};
  sa.sa_handler = OnCrash;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) sigaction(sig, &sa, nullptr);
}

}  // namespace idog::devices::create
