// The LCM receive path without the socket: what the transport does with each datagram, pure, so
// that the fuzzer runs exactly the code a module runs. The UDP layer first (udpm.hpp: header,
// channel, reassembly, all bounded, nothing allocated), then the envelope's bounds (wire.hpp),
// the MAC over the bytes in place, the replay guard, the payload's own bounds, and only then
// lcm-gen's decoder and the conversion.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "app/lcm/auth.hpp"
#include "app/lcm/convert.hpp"
#include "app/lcm/udpm.hpp"
#include "app/lcm/wire.hpp"

namespace idog::app::lcmbus {

struct CheckedEnvelope {
  Verdict verdict = Verdict::kMalformed;
  std::optional<EnvelopeView> envelope;  // When kAccepted: views into the datagram.
};

// A datagram received on `channel`: kAccepted (with the envelope) or why not.
CheckedEnvelope CheckEnvelope(const Key& key, std::string_view own_sender,
                              const std::string& channel, ReplayGuard& guard,
                              const std::uint8_t* data, std::size_t size, std::int64_t now_us);

// Every datagram a module receives, from its bytes to the local bus.
class ReceivePath {
 public:
  // Decodes a checked payload and hands it on, its stamp moved by `shift_us` (a replay's
  // recorded stamps onto this clock; 0 otherwise); false when it is malformed.
  using Deliver = std::function<bool(const std::uint8_t*, std::size_t, std::int64_t shift_us)>;
  ReceivePath(const Key& key, std::string own_sender, FreshnessOptions freshness);

  // The channels taken, each with what is done with its payloads; others are dropped unread.
  void Carry(const std::string& channel, Deliver deliver);

  struct Outcome {
    Verdict verdict = Verdict::kMalformed;
    bool partial = false;          // A fragment kept: nothing to count yet.
    std::string_view channel;      // "" when the datagram named none this module takes.
    const char* why = nullptr;     // What was wrong below the envelope, if that was it.
  };
  // One datagram from `source` (its address and port as one number).
  Outcome Take(const std::uint8_t* data, std::size_t size, std::uint64_t source,
               std::int64_t now_us);

 private:
  const Key& key_;
  std::string own_sender_;
  ReplayGuard guard_;
  std::map<std::string, Deliver, std::less<>> receivers_;
  UdpmAssembler assembler_;
};

// A payload of M's lcm-gen type, checked and converted; nullopt when malformed.
template <class M>
std::optional<M> DecodePayload(std::span<const std::uint8_t> payload) {
  using L = typename LcmType<M>::type;
  if (!PayloadFits(payload.data(), payload.size(), L::getHash(), LcmType<M>::kLayout)) {
    return std::nullopt;
  }
  L l;
  try {
    if (l.decode(payload.data(), 0, static_cast<int>(payload.size())) !=
        static_cast<int>(payload.size())) {
      return std::nullopt;
    }
  } catch (const std::exception&) {
    return std::nullopt;  // Nothing received may end the module.
  }
  return FromLcm(l);
}

}  // namespace idog::app::lcmbus
