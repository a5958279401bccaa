// LCM's UDP multicast wire protocol, received by iDog's own code (paper 3.1: modules exchanging
// UDP packets). liblcm 1.3.1 still publishes; it no longer receives: its receive path copies a
// fragment whose length it computed from an unchecked header (a 16-byte "LC03" datagram makes
// the copy's size wrap to 4 GB and ends the process), so no byte from the network reaches it.
//
// The protocol (LCM's "UDP Multicast Protocol Description"), all integers big-endian:
//   short message, one datagram:  u32 "LC02", u32 seqno, channel, NUL, payload
//   fragment of a long message:   u32 "LC03", u32 seqno, u32 msg_size, u32 fragment_offset,
//                                 u16 fragment_no, u16 fragments_in_msg, then for fragment 0
//                                 the channel and a NUL, then that fragment's bytes.
// Everything here is checked before it is used and nothing is allocated per datagram: the
// channel must be one the process carries, sizes and counts have bounds, a long message is
// put together in one of a fixed set of buffers made at start, keyed by its sender (address and
// port) and seqno, each fragment's place checked against the message's size. Pure (no sockets):
// the transport and the fuzzer run the same code.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace idog::app::lcmbus {

inline constexpr std::uint32_t kMagicShort = 0x4c433032;  // "LC02"
inline constexpr std::uint32_t kMagicLong = 0x4c433033;   // "LC03"
inline constexpr std::size_t kShortHeaderBytes = 8;
inline constexpr std::size_t kLongHeaderBytes = 20;
inline constexpr std::size_t kMaxChannelBytes = 63;       // LCM's own limit.
inline constexpr std::size_t kMaxMessageBytes = 80 * 1024;  // A signed payload and its envelope.
inline constexpr std::size_t kMaxFragments = 64;            // 80 kB in LCM's 1400-byte pieces.
inline constexpr std::size_t kReassemblySlots = 8;          // Long messages under way at once.

// "udpm://GROUP:PORT?ttl=N" (ttl 0 to 255, default 0; other options ignored): the one reader of
// the bus's URL, for the config check and the transport.
struct UdpmUrl {
  std::string group;  // An IPv4 multicast address, dotted.
  std::uint16_t port = 7667;
  int ttl = 0;
};
std::optional<UdpmUrl> ParseUdpmUrl(std::string_view url, std::string* why);

// Why a datagram was not (or not yet) a message.
enum class UdpmDrop {
  kNone,
  kTooShort,         // Shorter than its header.
  kBadMagic,         // Not LCM.
  kBadChannel,       // No NUL, empty, too long, or bytes that are no channel name.
  kOtherChannel,     // A well-formed channel this process does not take (another program's).
  kTooLarge,         // A long message over kMaxMessageBytes or kMaxFragments.
  kBadFragment,      // A fragment whose number, place or length does not fit its message.
  kPartial,          // A fragment kept; the message is not whole yet (not a fault).
};
const char* ToString(UdpmDrop drop);

struct UdpmMessage {
  std::string_view channel;               // Views into the datagram or a reassembly buffer,
  std::span<const std::uint8_t> payload;  // valid until the next Feed.
};

class UdpmAssembler {
 public:
  // `carried`: true for the channels this process takes; nothing else is kept.
  explicit UdpmAssembler(std::function<bool(std::string_view)> carried);

  // One datagram from `source` (an opaque key for its address and port). A whole message, or
  // nullopt with the reason in *drop.
  std::optional<UdpmMessage> Feed(const std::uint8_t* data, std::size_t size,
                                  std::uint64_t source, std::int64_t now_us, UdpmDrop* drop);

 private:
  struct Slot {
    bool used = false;
    std::uint64_t source = 0;
    std::uint32_t seqno = 0;
    std::uint32_t size = 0;
    std::uint16_t fragments = 0;
    std::uint64_t have = 0;  // Bit i: fragment i arrived.
    std::uint32_t bytes = 0;  // Bytes of the message received so far.
    std::int64_t started_us = 0;
    std::size_t channel_size = 0;
    std::array<char, kMaxChannelBytes> channel{};
    std::vector<std::uint8_t> data;  // kMaxMessageBytes, made once.
  };
  std::optional<UdpmMessage> FeedLong(const std::uint8_t* data, std::size_t size,
                                      std::uint64_t source, std::int64_t now_us, UdpmDrop* drop);
  Slot& SlotFor(std::uint64_t source, std::uint32_t seqno, std::int64_t now_us);

  std::function<bool(std::string_view)> carried_;
  std::array<Slot, kReassemblySlots> slots_;
};

}  // namespace idog::app::lcmbus
