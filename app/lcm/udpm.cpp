#include "app/lcm/udpm.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>

#include <boost/asio/ip/address_v4.hpp>

namespace idog::app::lcmbus {
namespace {

std::uint32_t U32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}
std::uint16_t U16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}

// A long message not finished within this long is given up (its slot is free again).
constexpr std::int64_t kReassemblyTimeoutUs = 1'000'000;

// The channel at the start of `data` (at most `size` bytes): its length, or nullopt when there
// is no NUL within kMaxChannelBytes + 1, the name is empty, or it has bytes outside printable
// ASCII.
std::optional<std::size_t> ChannelAt(const std::uint8_t* data, std::size_t size) {
  const std::size_t limit = std::min(size, kMaxChannelBytes + 1);
  const void* nul = std::memchr(data, 0, limit);
  if (!nul) return std::nullopt;
  const std::size_t n = static_cast<std::size_t>(static_cast<const std::uint8_t*>(nul) - data);
  if (n == 0) return std::nullopt;
  for (std::size_t i = 0; i < n; ++i) {
    if (data[i] < 0x21 || data[i] > 0x7e) return std::nullopt;
  }
  return n;
}

}  // namespace

const char* ToString(UdpmDrop drop) {
  switch (drop) {
    case UdpmDrop::kNone: return "none";
    case UdpmDrop::kTooShort: return "shorter than an LCM header";
    case UdpmDrop::kBadMagic: return "not an LCM datagram";
    case UdpmDrop::kBadChannel: return "no channel name";
    case UdpmDrop::kOtherChannel: return "another program's channel";
    case UdpmDrop::kTooLarge: return "a message larger than the bus allows";
    case UdpmDrop::kBadFragment: return "a fragment that does not fit its message";
    case UdpmDrop::kPartial: return "part of a message";
  }
  return "?";
}

std::optional<UdpmUrl> ParseUdpmUrl(std::string_view url, std::string* why) {
  auto fail = [&](const std::string& w) -> std::optional<UdpmUrl> {
    if (why) *why = w;
    return std::nullopt;
  };
  constexpr std::string_view kScheme = "udpm://";
  if (url.substr(0, kScheme.size()) != kScheme) return fail("it does not begin with udpm://");
  std::string_view rest = url.substr(kScheme.size());
  std::string_view query;
  if (const auto q = rest.find('?'); q != std::string_view::npos) {
    query = rest.substr(q + 1);
    rest = rest.substr(0, q);
  }
  UdpmUrl out;
  const auto colon = rest.rfind(':');
  const std::string_view host = colon == std::string_view::npos ? rest : rest.substr(0, colon);
  if (colon != std::string_view::npos) {
    const std::string_view p = rest.substr(colon + 1);
    unsigned port = 0;
    const auto r = std::from_chars(p.data(), p.data() + p.size(), port);
    if (p.empty() || r.ec != std::errc() || r.ptr != p.data() + p.size() || port == 0 ||
        port > 65535) {
      return fail("its port \"" + std::string(p) + "\" is not a number from 1 to 65535");
    }
    out.port = static_cast<std::uint16_t>(port);
  }
  boost::system::error_code ec;
  const auto address = boost::asio::ip::make_address_v4(std::string(host), ec);
  if (ec || !address.is_multicast()) {
    // Appended, not "\"" + std::string(host): g++ 12 -O3 warns falsely (-Wrestrict, its bug
    // 105651) on a literal plus a temporary string, and the Release build fails on it.
    std::string message = "\"";
    message.append(host).append(
        "\" is not an IPv4 multicast group (224.0.0.0 to 239.255.255.255)");
    return fail(message);
  }
  out.group = address.to_string();
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string_view option = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
    if (option.substr(0, 4) == "ttl=") {
      const std::string_view v = option.substr(4);
      int ttl = -1;
      const auto r = std::from_chars(v.data(), v.data() + v.size(), ttl);
      if (v.empty() || r.ec != std::errc() || r.ptr != v.data() + v.size() || ttl < 0 ||
          ttl > 255) {
        return fail("its ttl \"" + std::string(v) + "\" is not a number from 0 to 255");
      }
      out.ttl = ttl;
    }
  }
  return out;
}

UdpmAssembler::UdpmAssembler(std::function<bool(std::string_view)> carried)
    : carried_(std::move(carried)) {
  for (Slot& s : slots_) s.data.resize(kMaxMessageBytes);
}

std::optional<UdpmMessage> UdpmAssembler::Feed(const std::uint8_t* data, std::size_t size,
                                               std::uint64_t source, std::int64_t now_us,
                                               UdpmDrop* drop) {
  *drop = UdpmDrop::kNone;
  if (size < kShortHeaderBytes) return *drop = UdpmDrop::kTooShort, std::nullopt;
  const std::uint32_t magic = U32(data);
  if (magic == kMagicLong) return FeedLong(data, size, source, now_us, drop);
  if (magic != kMagicShort) return *drop = UdpmDrop::kBadMagic, std::nullopt;
  const std::uint8_t* p = data + kShortHeaderBytes;
  const std::size_t left = size - kShortHeaderBytes;
  const auto n = ChannelAt(p, left);
  if (!n) return *drop = UdpmDrop::kBadChannel, std::nullopt;
  const std::string_view channel(reinterpret_cast<const char*>(p), *n);
  if (!carried_(channel)) return *drop = UdpmDrop::kOtherChannel, std::nullopt;
  return UdpmMessage{channel, {p + *n + 1, left - *n - 1}};
}

UdpmAssembler::Slot& UdpmAssembler::SlotFor(std::uint64_t source, std::uint32_t seqno,
                                           std::int64_t now_us) {
  Slot* same_sender = nullptr;
  Slot* free_slot = nullptr;
  Slot* oldest = &slots_[0];
  for (Slot& s : slots_) {
    const bool stale = s.used && now_us - s.started_us > kReassemblyTimeoutUs;
    if (s.used && !stale && s.source == source) {
      if (s.seqno == seqno) return s;
      same_sender = &s;
    }
    if ((!s.used || stale) && !free_slot) free_slot = &s;
    if (s.started_us < oldest->started_us) oldest = &s;
  }
  // A sender sends one long message at a time: a new seqno from it ends the one before.
  Slot& s = same_sender ? *same_sender : free_slot ? *free_slot : *oldest;
  s.used = false;
  s.source = source;
  s.seqno = seqno;
  return s;
}

std::optional<UdpmMessage> UdpmAssembler::FeedLong(const std::uint8_t* data, std::size_t size,
                                                   std::uint64_t source, std::int64_t now_us,
                                                   UdpmDrop* drop) {
  if (size < kLongHeaderBytes) return *drop = UdpmDrop::kTooShort, std::nullopt;
  const std::uint32_t seqno = U32(data + 4);
  const std::uint32_t msg_size = U32(data + 8);
  const std::uint32_t offset = U32(data + 12);
  const std::uint16_t fragment = U16(data + 16);
  const std::uint16_t fragments = U16(data + 18);
  if (msg_size == 0 || msg_size > kMaxMessageBytes || fragments == 0 ||
      fragments > kMaxFragments) {
    return *drop = UdpmDrop::kTooLarge, std::nullopt;
  }
  if (fragment >= fragments) return *drop = UdpmDrop::kBadFragment, std::nullopt;
  const std::uint8_t* p = data + kLongHeaderBytes;
  std::size_t left = size - kLongHeaderBytes;
  std::optional<std::size_t> channel_size;
  if (fragment == 0) {
    channel_size = ChannelAt(p, left);
    if (!channel_size) return *drop = UdpmDrop::kBadChannel, std::nullopt;
    if (!carried_(std::string_view(reinterpret_cast<const char*>(p), *channel_size))) {
      return *drop = UdpmDrop::kOtherChannel, std::nullopt;
    }
    if (offset != 0) return *drop = UdpmDrop::kBadFragment, std::nullopt;
    p += *channel_size + 1;
    left -= *channel_size + 1;
  }
  // Sizes in 64 bits: offset + left cannot wrap.
  if (left == 0 || std::uint64_t{offset} + left > msg_size) {
    return *drop = UdpmDrop::kBadFragment, std::nullopt;
  }
  Slot& s = SlotFor(source, seqno, now_us);
  if (!s.used) {
    s.used = true;
    s.size = msg_size;
    s.fragments = fragments;
    s.have = 0;
    s.bytes = 0;
    s.started_us = now_us;
    s.channel_size = 0;
  } else if (s.size != msg_size || s.fragments != fragments) {
    return *drop = UdpmDrop::kBadFragment, std::nullopt;
  }
  const std::uint64_t bit = std::uint64_t{1} << fragment;
  if (s.have & bit) return *drop = UdpmDrop::kPartial, std::nullopt;  // A duplicate.
  s.have |= bit;
  s.bytes += static_cast<std::uint32_t>(left);
  std::memcpy(s.data.data() + offset, p, left);
  if (channel_size) {
    std::memcpy(s.channel.data(), data + kLongHeaderBytes, *channel_size);
    s.channel_size = *channel_size;
  }
  const std::uint64_t all =
      fragments == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << fragments) - 1;
  if (s.have != all) return *drop = UdpmDrop::kPartial, std::nullopt;
  s.used = false;  // Whole: the slot is free again (its bytes stay valid until the next Feed).
  if (s.bytes != s.size || s.channel_size == 0) {
    return *drop = UdpmDrop::kBadFragment, std::nullopt;  // Overlapping pieces: not LCM's.
  }
  return UdpmMessage{std::string_view(s.channel.data(), s.channel_size),
                     {s.data.data(), s.size}};
}

}  // namespace idog::app::lcmbus
