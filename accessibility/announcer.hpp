// The announcement policy (DESIGN.md, "Beyond the paper"): what to say, when, and what to
// leave unsaid. Pure: time comes in as an argument; the speech worker asks it what to play.
//  - Three priorities. An urgent message (obstacle, fault, stop) interrupts a lower one at once;
//    the caller stops the playback when Push() says kInterrupt.
//  - Each message has a topic ("state", "battery", "speed", ...). A message equal to the last
//    one said on its topic is dropped: nothing is said twice in a row without cause. A newer
//    message on a topic replaces one still waiting.
//  - Chatty messages (status, speed steps) are rate limited.
//  - Muted, only urgent messages are spoken (earcons and vibration go on regardless).
#pragma once

#include <chrono>
#include <deque>
#include <map>
#include <optional>
#include <string>

namespace idog::access {

enum class Priority { kUrgent = 0, kNormal = 1, kChatty = 2 };

struct Announcement {
  std::string text;
  Priority priority = Priority::kNormal;
  std::string topic;                      // Dedup and replacement key.
  std::string earcon;                     // Optional earcon name played first ("" = none).
  std::chrono::nanoseconds pushed_at{0};  // Set by whoever queues it, to measure latency.
};

struct AnnouncerOptions {
  std::chrono::milliseconds chatty_gap{1500};     // At most one chatty message per this.
  std::chrono::milliseconds repeat_after{30000};  // The same message may come again after this.
};

class Announcer {
 public:
  enum class Decision { kQueued, kInterrupt, kDropped };
  explicit Announcer(const AnnouncerOptions& options = {}) : options_(options) {}

  Decision Push(std::chrono::nanoseconds now, const Announcement& a);
  // The next message to play, if the speaker is free; it becomes the current one.
  std::optional<Announcement> Next(std::chrono::nanoseconds now);
  // The current message finished (or was interrupted).
  void Finished();
  void SetMuted(bool muted) { muted_ = muted; }
  bool muted() const { return muted_; }
  std::size_t waiting() const { return queue_.size(); }
  const std::optional<Announcement>& current() const { return current_; }

 private:
  AnnouncerOptions options_;
  std::deque<Announcement> queue_;
  std::optional<Announcement> current_;
  struct Said {
    std::string text;
    std::chrono::nanoseconds at;
  };
  std::map<std::string, Said> last_said_;
  std::optional<std::chrono::nanoseconds> last_chatty_;
  bool muted_ = false;
};

}  // namespace idog::access
