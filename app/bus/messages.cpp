#include "app/bus/messages.hpp"

#include <chrono>

namespace idog::app::msg {

std::int64_t NowMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace idog::app::msg
