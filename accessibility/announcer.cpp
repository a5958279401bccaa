#include "accessibility/announcer.hpp"

#include <algorithm>

namespace idog::access {

Announcer::Decision Announcer::Push(std::chrono::nanoseconds now, const Announcement& a) {
  if (muted_ && a.priority != Priority::kUrgent) return Decision::kDropped;
  const auto said = last_said_.find(a.topic);
  if (!a.topic.empty() && said != last_said_.end() && said->second.text == a.text &&
      now - said->second.at < options_.repeat_after) {
    return Decision::kDropped;  // Nothing has changed.
  }
  if (a.priority == Priority::kChatty && last_chatty_ &&
      now - *last_chatty_ < options_.chatty_gap) {
    return Decision::kDropped;
  }
  if (a.priority == Priority::kChatty) last_chatty_ = now;
  // A newer message on the same topic replaces a waiting one.
  if (!a.topic.empty()) {
    queue_.erase(std::remove_if(queue_.begin(), queue_.end(),
                                [&](const Announcement& q) { return q.topic == a.topic; }),
                 queue_.end());
  }
  // Keep the queue ordered by priority, first come first served within one.
  auto pos = std::find_if(queue_.begin(), queue_.end(),
                          [&](const Announcement& q) { return q.priority > a.priority; });
  queue_.insert(pos, a);
  // Remember it as said now, so that a repeat while it waits is dropped too.
  if (!a.topic.empty()) last_said_[a.topic] = {a.text, now};
  if (current_ && a.priority == Priority::kUrgent && current_->priority != Priority::kUrgent) {
    // Chatty messages waiting behind are stale by the time an emergency is over.
    queue_.erase(
        std::remove_if(queue_.begin(), queue_.end(),
                       [](const Announcement& q) { return q.priority == Priority::kChatty; }),
        queue_.end());
    return Decision::kInterrupt;
  }
  return Decision::kQueued;
}

std::optional<Announcement> Announcer::Next(std::chrono::nanoseconds) {
  if (current_ || queue_.empty()) return std::nullopt;
  current_ = queue_.front();
  queue_.pop_front();
  return current_;
}

void Announcer::Finished() { current_.reset(); }

}  // namespace idog::access
