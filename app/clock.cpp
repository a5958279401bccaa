#include "app/clock.hpp"

#include <climits>

namespace idog::app {
namespace {

std::atomic<bool> g_virtual{false};
std::atomic<std::int64_t> g_virtual_ns{0};
constexpr std::int64_t kNoWait = INT64_MAX;
std::atomic<std::int64_t> g_shortest_wait_ns{kNoWait};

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

void AppClock::NoteWait(duration d) noexcept {
  const std::int64_t ns = std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
  std::int64_t seen = g_shortest_wait_ns.load(std::memory_order_relaxed);
  while (ns < seen && !g_shortest_wait_ns.compare_exchange_weak(seen, ns)) {
  }
}

std::optional<AppClock::duration> AppClock::TakeShortestWait() noexcept {
  const std::int64_t ns = g_shortest_wait_ns.exchange(kNoWait);
  if (ns == kNoWait) return std::nullopt;
  return std::chrono::duration_cast<duration>(std::chrono::nanoseconds(ns));
}

void AppClock::UseReal() noexcept { g_virtual.store(false, std::memory_order_release); }

}  // namespace idog::app
