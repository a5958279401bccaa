// The LCM receive path (app/lcm/receive.hpp), the code a module runs on every datagram.
// First byte: bit 0 picks the mode, the rest the channel.
//  - unsigned: the bytes are the datagram, as anyone on the network may send it;
//  - signed: the bytes are a payload, wrapped in a genuine envelope with the key, as a module
//    holding the key (with a bug) may send it: everything behind the MAC is exercised too.
#include <cstddef>
#include <cstdint>
#include <string>

#include "app/lcm/receive.hpp"
#include "idog_lcm/signed_t.hpp"

using namespace idog::app;
using namespace idog::app::lcmbus;

namespace {

template <class M>
void Deliver(std::span<const std::uint8_t> payload) {
  (void)DecodePayload<M>(payload);
}

void DeliverOn(int channel, std::span<const std::uint8_t> payload) {
  switch (channel % 14) {
    case 0: return Deliver<msg::Vision>(payload);
    case 1: return Deliver<msg::Scan>(payload);
    case 2: return Deliver<msg::Obstacles>(payload);
    case 3: return Deliver<msg::Drive>(payload);
    case 4: return Deliver<msg::Base>(payload);
    case 5: return Deliver<msg::User>(payload);
    case 6: return Deliver<msg::Status>(payload);
    case 7: return Deliver<msg::Speech>(payload);
    case 8: return Deliver<msg::Haptic>(payload);
    case 9: return Deliver<msg::Handle>(payload);
    case 10: return Deliver<msg::Tune>(payload);
    case 11: return Deliver<msg::Localization>(payload);
    case 12: return Deliver<msg::Destination>(payload);
    default: return Deliver<msg::Event>(payload);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0 || size > 2 * kMaxPayloadBytes) return 0;
  const bool sign = data[0] & 1;
  const int channel = data[0] >> 1;
  Key key;
  key.fill(0x5a);
  ReplayGuard guard;
  const std::int64_t now = 1'700'000'000'000'000;
  const std::string name = "IDOG_FUZZ";
  std::vector<std::uint8_t> datagram;
  if (sign) {
    idog_lcm::signed_t s;
    s.sender = "fuzz/host/1/abcd";
    s.seq = 1;
    s.t_us = now;
    s.payload.assign(data + 1, data + size);
    s.payload_size = static_cast<std::int32_t>(s.payload.size());
    const Mac mac = ComputeMac(key, name, s.sender, s.seq, s.t_us, s.payload.data(), s.payload.size());
    std::copy(mac.begin(), mac.end(), s.mac);
    datagram.resize(static_cast<std::size_t>(s.getEncodedSize()));
    s.encode(datagram.data(), 0, static_cast<int>(datagram.size()));
  } else {
    datagram.assign(data + 1, data + size);
  }
  const CheckedEnvelope c =
      CheckEnvelope(key, "own/host/2/beef", name, guard, datagram.data(), datagram.size(), now);
  if (c.verdict == Verdict::kAccepted) DeliverOn(channel, c.envelope->payload);
  // Unsigned input that happens to parse still goes no further than the MAC, as on the bus.
  return 0;
}
