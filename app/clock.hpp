// The app's clock (DESIGN.md, run time; issue 11): modules read time and arm timers only
// through it. It is the system's steady clock in `idog run` and `idog daemon`; in `idog sim`
// (and the tests that use it) it is virtual: time stands still until the simulator moves it,
// and the io_context's timers expire when it does, so that the very modules of `idog run` run
// as fast as the CPU allows, the same way every time.
//
// The mode is process-wide: one program runs in one kind of time. Switch it before any timer
// is armed (VirtualTime below does), never while modules run.
#pragma once

#include <utility>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>

#include <boost/asio/basic_waitable_timer.hpp>

namespace idog::app {

struct AppClock {
  using duration = std::chrono::steady_clock::duration;
  using rep = duration::rep;
  using period = duration::period;
  using time_point = std::chrono::time_point<AppClock, duration>;
  static constexpr bool is_steady = true;

  static time_point now() noexcept;
  static bool is_virtual() noexcept;
  // Virtual time only: moves the clock forward to `t` (never back).
  static void AdvanceTo(time_point t) noexcept;
  // Turn virtual time on (at `start`) or back off.
  static void UseVirtual(time_point start) noexcept;
  // Virtual time only: the shortest wait the io_context asked for since the last call, none
  // if it asked for none. It asks how long until its earliest timer whenever it looks at its
  // timers (AppWaitTraits below), so that the simulator can move the clock straight to the
  // next thing due instead of a millisecond at a time.
  static std::optional<duration> TakeShortestWait() noexcept;
  static void NoteWait(duration d) noexcept;
  static void UseReal() noexcept;
};

// In virtual time the reactor must never sleep waiting for a timer: the simulator polls the
// io_context and moves the clock itself.
struct AppWaitTraits {
  static AppClock::duration to_wait_duration(const AppClock::duration& d) {
    if (!AppClock::is_virtual()) return d;
    AppClock::NoteWait(d);
    return AppClock::duration::zero();
  }
  static AppClock::duration to_wait_duration(const AppClock::time_point& t) {
    return to_wait_duration(t - AppClock::now());
  }
};

// The timer every module uses.
using Timer = boost::asio::basic_waitable_timer<AppClock, AppWaitTraits>;

// Seconds as the clock's duration.
inline AppClock::duration Seconds(double s) {
  return std::chrono::duration_cast<AppClock::duration>(std::chrono::duration<double>(s));
}

// Virtual time for as long as it lives (the simulator's run, a test).
class VirtualTime {
 public:
  VirtualTime() { AppClock::UseVirtual(AppClock::time_point(std::chrono::hours(1))); }
  ~VirtualTime() { AppClock::UseReal(); }
  VirtualTime(const VirtualTime&) = delete;
  VirtualTime& operator=(const VirtualTime&) = delete;
  void Advance(AppClock::duration d) { AppClock::AdvanceTo(AppClock::now() + d); }
};

}  // namespace idog::app
