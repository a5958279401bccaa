#include "devices/create/crash_stop.hpp"

#include <signal.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdint>

namespace idog::devices::create {
namespace {

constexpr int kSlots = 4;
std::array<std::atomic<int>, kSlots> g_fds = {-1, -1, -1, -1};
// Drive (137), velocity 0, radius 0x8000 (straight): the OI's stop.
constexpr std::uint8_t kStop[] = {137, 0, 0, 0x80, 0x00};

void OnCrash(int sig) {
  CrashStopNow();
  signal(sig, SIG_DFL);
  raise(sig);
}

}  // namespace

void CrashStopNow() noexcept {
  for (auto& slot : g_fds) {
    const int fd = slot.load();
    if (fd >= 0) {
      const ssize_t n = write(fd, kStop, sizeof kStop);
      (void)n;
    }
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
