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
#include <utility>

#include <boost/asio/basic_waitable_timer.hpp>
#include <boost/asio/io_context.hpp>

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
  // The waits armed on Timers (below) and not yet run or dropped: a token to drop it with.
  // Kept in virtual time only (0 otherwise); the simulator steps to the earliest.
  static std::uint64_t Armed(time_point expiry) noexcept;
  static void Disarmed(std::uint64_t token) noexcept;
  static std::optional<time_point> EarliestArmed() noexcept;
  static void UseReal() noexcept;
};

// In virtual time the reactor must never sleep waiting for a timer: the simulator polls the
// io_context and moves the clock itself.
struct AppWaitTraits {
  static AppClock::duration to_wait_duration(const AppClock::duration& d) {
    return AppClock::is_virtual() ? AppClock::duration::zero() : d;
  }
  static AppClock::duration to_wait_duration(const AppClock::time_point& t) {
    return to_wait_duration(t - AppClock::now());
  }
};

// The timer every module uses: Asio's on the app's clock, the calls the modules make. Each wait
// armed is known to AppClock until its handler has run or been dropped (the io_context gone),
// so that the simulator can move the clock straight to the next thing due (NextTimerWait)
// instead of a millisecond at a time, whatever the reactor (see CMakeLists.txt).
class Timer {
 public:
  template <class ExecutorOrContext>
  explicit Timer(ExecutorOrContext&& e) : timer_(std::forward<ExecutorOrContext>(e)) {}

  AppClock::time_point expiry() const { return timer_.expiry(); }
  std::size_t expires_after(AppClock::duration d) { return timer_.expires_after(d); }
  std::size_t expires_at(AppClock::time_point t) { return timer_.expires_at(t); }
  std::size_t cancel() { return timer_.cancel(); }

  template <class Handler>
  void async_wait(Handler&& handler) {
    timer_.async_wait(
        [armed = Token(AppClock::Armed(timer_.expiry())),
         h = std::forward<Handler>(handler)](const boost::system::error_code& e) mutable {
          armed.Drop();
          h(e);
        });
  }

 private:
  // Drops the wait from AppClock's list when the handler runs or is destroyed unrun.
  class Token {
   public:
    explicit Token(std::uint64_t t) : t_(t) {}
    Token(Token&& o) noexcept : t_(std::exchange(o.t_, 0)) {}
    Token& operator=(Token&&) = delete;
    ~Token() { Drop(); }
    void Drop() {
      if (t_) AppClock::Disarmed(std::exchange(t_, 0));
    }

   private:
    std::uint64_t t_;
  };
  boost::asio::basic_waitable_timer<AppClock, AppWaitTraits> timer_;
};

// Virtual time only: runs what is due on `io`, then says how long until the earliest wait armed
// (none if there is none).
std::optional<AppClock::duration> NextTimerWait(boost::asio::io_context& io);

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
