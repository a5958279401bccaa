#include "app/bus/messages.hpp"

#include <algorithm>
#include <chrono>

#include "app/clock.hpp"

namespace idog::app::msg {

std::int64_t NowMicros() {
  // In virtual time the stamps come from the virtual clock, so that a simulated run stamps its
  // messages (and its recording) the same way every time.
  if (AppClock::is_virtual()) {
    return std::chrono::duration_cast<std::chrono::microseconds>(AppClock::now().time_since_epoch())
        .count();
  }
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::int64_t MicrosAt(AppClock::time_point t) {
  return NowMicros() -
         std::chrono::duration_cast<std::chrono::microseconds>(AppClock::now() - t).count();
}

double AgeS(std::int64_t t_us) {
  return std::max(0.0, static_cast<double>(NowMicros() - t_us) * 1e-6);
}

}  // namespace idog::app::msg
