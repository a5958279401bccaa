// nav_core reads no clock. Code that reports how long its stages took is handed a clock by its
// caller: the app passes a steady clock, tests pass a fake that advances as they choose.
#pragma once

#include <chrono>
#include <functional>

namespace idog::nav {

// Returns a monotonic time point as a duration since an arbitrary epoch.
using StageClock = std::function<std::chrono::nanoseconds()>;

// A clock that always reads zero: stage times come out as 0 when the caller does not care.
inline StageClock ZeroClock() {
  return [] { return std::chrono::nanoseconds{0}; };
}

}  // namespace idog::nav
