#include "app/clock.hpp"

namespace idog::app {
namespace {

std::atomic<bool> g_virtual{false};
std::atomic<std::int64_t> g_virtual_ns{0};

}  // namespace

AppClock::time_point AppClock::now() noexcept {
  if (g_virtual.load(std::memory_order_acquire)) {
    return time_point(std::chrono::duration_cast<duration>(
        std::chrono::nanoseconds(g_virtual_ns.load(std::memory_order_acquire))));
  }
  return time_point(std::chrono::steady_clock::now().time_since_epoch());
}

bool AppClock::is_virtual() noexcept { return g_virtual.load(std::memory_order_acquire); }

void AppClock::AdvanceTo(time_point t) noexcept {
  const auto ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  if (ns > g_virtual_ns.load(std::memory_order_acquire)) {
    g_virtual_ns.store(ns, std::memory_order_release);
  }
}

void AppClock::UseVirtual(time_point start) noexcept {
  g_virtual_ns.store(
      std::chrono::duration_cast<std::chrono::nanoseconds>(start.time_since_epoch()).count(),
      std::memory_order_release);
  g_virtual.store(true, std::memory_order_release);
}

void AppClock::UseReal() noexcept { g_virtual.store(false, std::memory_order_release); }

}  // namespace idog::app
