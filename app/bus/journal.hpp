// Log lines with their priority for journald: when stderr (or stdout) is the journal's stream
// (systemd sets JOURNAL_STREAM to its device and inode), each line begins with sd-daemon's
// "<N>" (<2> critical, <3> error, <4> warning, <5> notice, <6> info, <7> debug), so that
// `journalctl -p warning` shows what needs a person; in a terminal or a file the lines are
// plain. A line that names no priority is info; an indented line ("  ...", the rest of a list)
// has the priority of the line it continues.
#pragma once

#include <cstdint>
#include <ostream>
#include <streambuf>
#include <string>

namespace idog::app {

enum class LogLevel : std::int8_t {
  kCritical = 2,
  kError = 3,
  kWarning = 4,
  kNotice = 5,
  kInfo = 6,
  kDebug = 7,
};

// Whether `fd` is the stream JOURNAL_STREAM names (`journal_stream`: its value, "DEV:INODE").
bool IsJournalStream(int fd, const char* journal_stream);

// The marker to begin a line of `level` with: "<N>" while the journal takes the log, else "".
std::string Priority(LogLevel level);
// Makes std::cerr and std::cout (each that is the journal's stream) write their lines with
// priorities; Priority() then gives the markers. Once, at the start of main.
void UseJournalPriorities();
bool JournalPriorities();

// The line-prefixing buffer over another (exposed for tests).
class JournalBuffer : public std::streambuf {
 public:
  explicit JournalBuffer(std::streambuf* to) : to_(to) {}
  ~JournalBuffer() override;

 protected:
  int_type overflow(int_type c) override;
  int sync() override;

 private:
  void Emit();
  std::streambuf* to_;
  std::string line_;
  char last_ = '6';
};

}  // namespace idog::app
