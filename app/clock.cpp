#include "app/clock.hpp"

#include <climits>
#include <map>
#include <mutex>

namespace idog::app {
namespace {

std::atomic<bool> g_virtual{false};
std::atomic<std::int64_t> g_virtual_ns{0};

// The waits armed on Timers in virtual time, by token.
std::mutex g_armed_mu;
std::map<std::uint64_t, AppClock::time_point> g_armed;
std::uint64_t g_next_token = 1;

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
  {
    std::lock_guard<std::mutex> lock(g_armed_mu);  // A new run: nothing armed yet.
    g_armed.clear();
  }
  g_virtual.store(true, std::memory_order_release);
}

std::uint64_t AppClock::Armed(time_point expiry) noexcept {
  if (!is_virtual()) return 0;
  std::lock_guard<std::mutex> lock(g_armed_mu);
  const std::uint64_t token = g_next_token++;
  g_armed.emplace(token, expiry);
  return token;
}

void AppClock::Disarmed(std::uint64_t token) noexcept {
  std::lock_guard<std::mutex> lock(g_armed_mu);
  g_armed.erase(token);
}

std::optional<AppClock::time_point> AppClock::EarliestArmed() noexcept {
  std::lock_guard<std::mutex> lock(g_armed_mu);
  std::optional<time_point> earliest;
  for (const auto& [token, t] : g_armed) {
    if (!earliest || t < *earliest) earliest = t;
  }
  return earliest;
}

void AppClock::UseReal() noexcept { g_virtual.store(false, std::memory_order_release); }

std::optional<AppClock::duration> NextTimerWait(boost::asio::io_context& io) {
  for (;;) {
    const std::optional<AppClock::time_point> next = AppClock::EarliestArmed();
    if (!next) return std::nullopt;
    const AppClock::duration wait = *next - AppClock::now();
    // Due: run it (and what it arms), then look again; a poll that runs nothing leaves it due.
    if (wait > AppClock::duration::zero() || io.poll() == 0) return wait;
  }
}

}  // namespace idog::app
