#include "app/lcm/auth.hpp"

#include "devices/common/small_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <climits>
#include <cstring>
#include <fstream>
#include <sstream>

#include <sodium.h>

namespace idog::app::lcmbus {
namespace {

bool SodiumReady() {
  static const bool ok = sodium_init() >= 0;
  return ok;
}

void Put64(crypto_auth_hmacsha256_state& st, std::int64_t v) {
  std::uint8_t b[8];
  const auto u = static_cast<std::uint64_t>(v);
  for (int i = 0; i < 8; ++i) b[i] = static_cast<std::uint8_t>(u >> (56 - 8 * i));
  crypto_auth_hmacsha256_update(&st, b, 8);
}

}  // namespace

std::optional<Key> LoadKey(const std::string& path, std::string* error) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    *error = "the key file " + path + " cannot be read: " + std::strerror(errno);
    return std::nullopt;
  }
  if (st.st_mode & (S_IRWXG | S_IRWXO)) {
    *error = "the key file " + path +
             " may be read by other users; make it readable only by the service user "
             "(chmod 600 " +
             path + ")";
    return std::nullopt;
  }
  std::string why;
  const auto text = devices::ReadSmallFile(path, 4096, "key file", &why);
  std::stringstream ss;
  if (text) ss << *text;
  if (!text) {
    *error = why;
    return std::nullopt;
  }
  const std::string raw = ss.str();
  Key key{};
  if (raw.size() == key.size()) {
    std::memcpy(key.data(), raw.data(), key.size());
    return key;
  }
  std::string hex;
  for (char c : raw)
    if (!std::isspace(static_cast<unsigned char>(c))) hex += c;
  std::size_t n = 0;
  if (hex.size() != 64 ||
      sodium_hex2bin(key.data(), key.size(), hex.c_str(), hex.size(), nullptr, &n, nullptr) != 0 ||
      n != key.size()) {
    *error = "the key file " + path +
             " must hold 64 hexadecimal digits (a 32-byte key); make one with `idog keygen " +
             path + "`";
    return std::nullopt;
  }
  return key;
}

Status WriteNewKey(const std::string& path) {
  if (!SodiumReady()) return Status::Error("libsodium cannot start");
  Key key;
  randombytes_buf(key.data(), key.size());
  char hex[65];
  sodium_bin2hex(hex, sizeof hex, key.data(), key.size());
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) return Status::Error("cannot create " + path + ": " + std::strerror(errno));
  std::string text = std::string(hex) + "\n";
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ::close(fd);
  sodium_memzero(key.data(), key.size());
  if (!ok) return Status::Error("cannot write " + path);
  return Status::Ok();
}

Mac ComputeMac(const Key& key, std::string_view channel, std::string_view sender, std::int64_t seq,
               std::int64_t t_us, const std::uint8_t* payload, std::size_t n) {
  SodiumReady();
  crypto_auth_hmacsha256_state st;
  crypto_auth_hmacsha256_init(&st, key.data(), key.size());
  const std::uint8_t nul = 0;
  crypto_auth_hmacsha256_update(&st, reinterpret_cast<const unsigned char*>(channel.data()),
                                channel.size());
  crypto_auth_hmacsha256_update(&st, &nul, 1);
  crypto_auth_hmacsha256_update(&st, reinterpret_cast<const unsigned char*>(sender.data()),
                                sender.size());
  crypto_auth_hmacsha256_update(&st, &nul, 1);
  Put64(st, seq);
  Put64(st, t_us);
  crypto_auth_hmacsha256_update(&st, payload, n);
  Mac mac;
  crypto_auth_hmacsha256_final(&st, mac.data());
  return mac;
}

bool VerifyMac(const Key& key, std::string_view channel, std::string_view sender, std::int64_t seq,
               std::int64_t t_us, const std::uint8_t* payload, std::size_t n,
               const std::uint8_t* mac) {
  const Mac expected = ComputeMac(key, channel, sender, seq, t_us, payload, n);
  return sodium_memcmp(expected.data(), mac, expected.size()) == 0;
}

const char* ToString(Verdict v) {
  switch (v) {
    case Verdict::kAccepted:
      return "accepted";
    case Verdict::kOwn:
      return "own";
    case Verdict::kMalformed:
      return "malformed";
    case Verdict::kUnauthenticated:
      return "unauthenticated";
    case Verdict::kReplayed:
      return "replayed";
    case Verdict::kOutOfOrder:
      return "out of order";
    case Verdict::kTooOld:
      return "too old";
    case Verdict::kFromTheFuture:
      return "from the future";
    case Verdict::kNotLocal:
      return "from another computer";
    case Verdict::kOtherChannel:
      return "other channels";
  }
  return "?";
}

std::int64_t ReplayGuard::ClockShiftUs(const std::string& sender) const {
  if (!options_.follow_sender_clock) return 0;
  const auto it = offsets_.find(sender);
  return it == offsets_.end() ? 0 : it->second;
}

Verdict ReplayGuard::Precheck(std::int64_t seq, std::int64_t t_us, std::int64_t now_us) const {
  __extension__ typedef __int128 Wide;
  if (seq < 0) return Verdict::kMalformed;
  if (options_.follow_sender_clock) return Verdict::kAccepted;  // Aged against the sender's clock.
  const Wide age = Wide{now_us} - t_us;
  if (age > options_.max_age_us) return Verdict::kTooOld;
  if (age < -Wide{options_.max_age_us}) return Verdict::kFromTheFuture;
  return Verdict::kAccepted;
}

Verdict ReplayGuard::Check(const std::string& sender, const std::string& channel, std::int64_t seq,
                           std::int64_t t_us, std::int64_t now_us) {
  // Any int64 may arrive here (a key holder with a bug, a forged log): the arithmetic is done
  // in 128 bits so that no timestamp or sequence number can overflow it (issue 15).
  __extension__ typedef __int128 Wide;
  // Senders number their messages from 0; a negative number is never one of ours.
  if (seq < 0) return Verdict::kMalformed;
  // Forget senders silent for a minute (restarted modules), at most once a second.
  if (Wide{now_us} - last_prune_us_ > 1000000) {
    last_prune_us_ = now_us;
    for (auto it = windows_.begin(); it != windows_.end();) {
      it = Wide{now_us} - it->second.last_heard_us > 60000000 ? windows_.erase(it) : std::next(it);
    }
  }
  Wide age = Wide{now_us} - t_us;
  if (options_.follow_sender_clock) {
    const Wide offset = Wide{now_us} - t_us;
    if (offset < INT64_MIN || offset > INT64_MAX) return Verdict::kTooOld;
    auto [it, fresh] = offsets_.try_emplace(sender, static_cast<std::int64_t>(offset));
    age = Wide{now_us} - (Wide{t_us} + it->second);
    (void)fresh;
  }
  if (age > options_.max_age_us) return Verdict::kTooOld;
  if (age < -Wide{options_.max_age_us}) return Verdict::kFromTheFuture;
  auto [where, first] = windows_.try_emplace({sender, channel});
  Window& w = where->second;
  if (!first && seq <= w.last_seq) {
    const std::int64_t back = w.last_seq - seq;  // Both 0 or more: no overflow.
    if (back < 64 && (w.seen >> back) & 1U) return Verdict::kReplayed;
    if (back < 64) {
      w.seen |= std::uint64_t{1} << back;  // A late one never seen: still refused, but known.
    }
    return Verdict::kOutOfOrder;
  }
  const std::int64_t ahead = first ? 64 : seq - w.last_seq;
  w.seen = ahead >= 64 ? 1 : (w.seen << ahead) | 1U;
  w.last_seq = seq;
  w.last_heard_us = now_us;
  return Verdict::kAccepted;
}

long AuthCounters::dropped() const {
  long n = 0;
  for (const auto& [v, c] : by_verdict)
    if (v != Verdict::kAccepted && v != Verdict::kOwn && v != Verdict::kOtherChannel) n += c;
  return n;
}

std::string AuthCounters::Summary() const {
  std::string s;
  for (const auto& [v, c] : by_verdict) {
    if (v == Verdict::kOwn) continue;
    s += std::string(s.empty() ? "" : ", ") + ToString(v) + " " + std::to_string(c);
  }
  return s.empty() ? "nothing received" : s;
}

}  // namespace idog::app::lcmbus
