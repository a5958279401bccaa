// Message authentication for the LCM bus (issue: distributed modules, "Security"). Every
// message travels in an idog_lcm::signed_t envelope: a sender id, a sequence number, a
// timestamp and an HMAC-SHA256 (libsodium) with a key shared by the modules, read from a file
// only the service user can read. A receiver accepts a message only when the MAC verifies,
// its sequence number is above the last accepted one from that sender on that channel, and it
// is younger than the allowed age (0.5 s by default). This file is pure apart from the key file.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "nav_core/common/status.hpp"

namespace idog::app::lcmbus {

using Key = std::array<std::uint8_t, 32>;
using Mac = std::array<std::uint8_t, 32>;

// 64 hex digits (surrounding whitespace allowed) or 32 raw bytes. Refused, with the reason in
// *error: a missing or unreadable file, a wrong length, a file that group or others may read.
std::optional<Key> LoadKey(const std::string& path, std::string* error);
// A new random key as 64 hex digits in a new file of mode 0600 (`idog keygen FILE`).
Status WriteNewKey(const std::string& path);

// The MAC over: channel, NUL, sender, NUL, seq and t_us (8 bytes each, big-endian), payload.
Mac ComputeMac(const Key& key, std::string_view channel, std::string_view sender, std::int64_t seq,
               std::int64_t t_us, const std::uint8_t* payload, std::size_t n);
// In constant time.
bool VerifyMac(const Key& key, std::string_view channel, std::string_view sender, std::int64_t seq,
               std::int64_t t_us, const std::uint8_t* payload, std::size_t n,
               const std::uint8_t* mac);

enum class Verdict {
  kAccepted,
  kOwn,              // This process's own message, looped back by multicast.
  kMalformed,        // Not a signed_t, or the payload does not decode.
  kUnauthenticated,  // The MAC does not verify: a forgery or another key.
  kReplayed,         // A sequence number already accepted from that sender.
  kOutOfOrder,       // Older than the last accepted, not seen before (or too old to tell).
  kTooOld,           // Older than the allowed age.
  kFromTheFuture,    // Stamped later than now by more than the allowed age (clocks apart).
  kNotLocal,         // From another computer on a bus for this one only (ttl 0).
  kOtherChannel,     // Another program's channel on the same bus (lcm-spy, a logger): not a fault.
};
const char* ToString(Verdict verdict);

struct FreshnessOptions {
  std::int64_t max_age_us = 500000;
  // Replay of a recorded session (lcm-logplayer): a sender's messages are aged against the
  // clock offset of its first message instead of the wall clock. Never on a robot's bus.
  bool follow_sender_clock = false;
};

// Sequence and age checks, per sender and channel, after the MAC has verified.
class ReplayGuard {
 public:
  explicit ReplayGuard(FreshnessOptions options = {}) : options_(options) {}
  // What the envelope's claimed number and time alone say, remembering nothing: kAccepted when
  // Check may still accept it. Cheap, so it runs before the MAC: a stale or negative claim is
  // refused whatever its MAC, and a flood of them costs no MAC each.
  Verdict Precheck(std::int64_t seq, std::int64_t t_us, std::int64_t now_us) const;
  // How far to move a sender's stamps onto this clock: the offset of its first message when
  // following the sender's clock (a replay: its recorded stamps then read as now), else 0.
  std::int64_t ClockShiftUs(const std::string& sender) const;
  // Accepts (and remembers) or says why not.
  Verdict Check(const std::string& sender, const std::string& channel, std::int64_t seq,
                std::int64_t t_us, std::int64_t now_us);

 private:
  struct Window {
    std::int64_t last_seq = -1;
    std::uint64_t seen = 0;  // Bit i: last_seq - i was accepted.
    std::int64_t last_heard_us = 0;
  };
  FreshnessOptions options_;
  std::map<std::pair<std::string, std::string>, Window> windows_;
  std::map<std::string, std::int64_t> offsets_;  // follow_sender_clock: now - t_us at first.
  std::int64_t last_prune_us_ = 0;
};

// Counts per verdict, for the log and the tests.
struct AuthCounters {
  std::map<Verdict, long> by_verdict;
  long dropped() const;
  std::string Summary() const;  // "accepted 120, unauthenticated 3, replayed 1"
};

}  // namespace idog::app::lcmbus
