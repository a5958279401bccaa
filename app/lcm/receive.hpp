// The LCM receive path without the socket (issue 15): what the transport does with each
// datagram, as pure functions, so that the fuzzer runs exactly the code a module runs. Bounds
// first (wire.hpp), then the MAC over the bytes in place, then the replay guard, then the
// payload's own bounds, and only then lcm-gen's decoder and the conversion.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "app/lcm/auth.hpp"
#include "app/lcm/convert.hpp"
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
