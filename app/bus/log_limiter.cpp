#include "app/bus/log_limiter.hpp"

#include <cctype>
#include <cmath>

namespace idog::app {

std::optional<std::string> LogLimiter::Pass(double now_s, const std::string& module,
                                            const std::string& text) {
  std::string key = module + '\n';
  for (const char c : text) {
    const bool digit = std::isdigit(static_cast<unsigned char>(c)) != 0;
    if (digit && !key.empty() && key.back() == '#') continue;
    key += digit ? '#' : c;
  }
  std::lock_guard<std::mutex> lock(mu_);
  auto it = kinds_.find(key);
  if (it == kinds_.end()) {
    // Forget the kinds least recently printed when there are too many (a device with ever new
    // words is not held back forever, and memory stays bounded).
    while (kinds_.size() >= max_kinds_) {
      auto oldest = kinds_.begin();
      for (auto k = kinds_.begin(); k != kinds_.end(); ++k) {
        if (k->second.printed_s < oldest->second.printed_s) oldest = k;
      }
      kinds_.erase(oldest);
    }
    kinds_[key] = Kind{now_s, 0};
    return text;
  }
  Kind& k = it->second;
  if (now_s - k.printed_s < every_s_) {
    ++k.held;
    return std::nullopt;
  }
  std::string line = text;
  if (k.held > 0) {
    line += " (and " + std::to_string(k.held) + " more like it in " +
            std::to_string(static_cast<long>(std::lround(now_s - k.printed_s))) + " s)";
  }
  k = Kind{now_s, 0};
  return line;
}

}  // namespace idog::app
