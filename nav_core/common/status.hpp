// A small result type for expected failures (bad options, unreadable input): a value, never an
// exception across module boundaries. The message is written for a person who can act on it.
#pragma once

#include <string>
#include <utility>

namespace idog {

class Status {
 public:
  static Status Ok() { return Status(); }
  static Status Error(std::string message) { return Status(std::move(message)); }

  bool ok() const { return ok_; }
  const std::string& message() const { return message_; }

 private:
  Status() = default;
  explicit Status(std::string message) : ok_(false), message_(std::move(message)) {}

  bool ok_ = true;
  std::string message_;
};

}  // namespace idog
