#include "app/bus/journal.hpp"

#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>

namespace idog::app {
namespace {

bool g_journal = false;

bool Marked(const std::string& line) {
  return line.size() >= 3 && line[0] == '<' && line[1] >= '0' && line[1] <= '7' && line[2] == '>';
}

}  // namespace

bool IsJournalStream(int fd, const char* journal_stream) {
  if (!journal_stream) return false;
  unsigned long long dev = 0, ino = 0;
  if (std::sscanf(journal_stream, "%llu:%llu", &dev, &ino) != 2) return false;
  struct stat st {};
  if (fstat(fd, &st) != 0) return false;
  return static_cast<unsigned long long>(st.st_dev) == dev &&
         static_cast<unsigned long long>(st.st_ino) == ino;
}

std::string Priority(LogLevel level) {
  if (!g_journal) return "";
  return std::string("<") + static_cast<char>('0' + static_cast<int>(level)) + ">";
}

bool JournalPriorities() { return g_journal; }

void UseJournalPriorities() {
  const char* stream = std::getenv("JOURNAL_STREAM");
  // Never freed: std::cout and std::cerr write through them until the very end of the process
  // (their last flush comes after every static object is gone).
  static JournalBuffer* err = nullptr;
  static JournalBuffer* out = nullptr;
  if (IsJournalStream(2, stream) && !err) {
    err = new JournalBuffer(std::cerr.rdbuf());
    std::cerr.rdbuf(err);
    g_journal = true;
  }
  if (IsJournalStream(1, stream) && !out) {
    out = new JournalBuffer(std::cout.rdbuf());
    std::cout.rdbuf(out);
    g_journal = true;
  }
}

JournalBuffer::~JournalBuffer() {
  if (!line_.empty()) Emit();
  to_->pubsync();
}

JournalBuffer::int_type JournalBuffer::overflow(int_type c) {
  if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
  line_.push_back(traits_type::to_char_type(c));
  if (line_.back() == '\n') Emit();
  return c;
}

int JournalBuffer::sync() {
  // A line is written whole when it ends; what is flushed before its end waits for the rest.
  return to_->pubsync();
}

void JournalBuffer::Emit() {
  std::string out;
  if (Marked(line_)) {
    last_ = line_[1];
    out = line_;
  } else {
    if (line_.rfind("  ", 0) != 0) last_ = '6';
    out = std::string("<") + last_ + ">" + line_;
  }
  to_->sputn(out.data(), static_cast<std::streamsize>(out.size()));
  line_.clear();
}

}  // namespace idog::app
