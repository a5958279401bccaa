#include "app/bus/messages.hpp"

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

}  // namespace idog::app::msg
