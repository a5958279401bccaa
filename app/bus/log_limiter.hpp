// A device that keeps failing says so in the log once, then once every so often with how many
// times it happened since ("camera: the camera device is not open (and 299 more like it in
// 30 s)"), instead of a line every 100 ms. Lines alike but for their numbers ("trying again in
// 400 ms", "... 800 ms") count as one. Time comes in; safe to call from any thread (the
// camera's has its own).
#pragma once

#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace idog::app {

class LogLimiter {
 public:
  LogLimiter() = default;
  LogLimiter(double every_s, std::size_t max_kinds) : every_s_(every_s), max_kinds_(max_kinds) {}

  // The line to print now for `text` from `module`, or nothing while it is held back.
  std::optional<std::string> Pass(double now_s, const std::string& module,
                                  const std::string& text);

 private:
  struct Kind {
    double printed_s = 0;
    long held = 0;
  };
  std::mutex mu_;
  double every_s_ = 30;
  std::size_t max_kinds_ = 256;
  std::map<std::string, Kind> kinds_;
};

}  // namespace idog::app
