// The LCM receive path from the raw UDP datagram on (app/lcm/receive.hpp's ReceivePath: the
// UDP header, the channel, the reassembly of fragments, the envelope, the MAC, the replay guard,
// the payload's bounds, lcm-gen's decoders): what a module runs on every datagram the network
// brings. The input is a run of datagrams, each a byte for its sender, two for its length and
// its bytes. Sender bytes with the top bit set stand for a module holding the key: the bytes
// that follow are a payload, signed, enveloped and cut into LCM fragments (the next byte picks
// the channel and the fragment size, fragments sent in an order the input picks), so that the
// fuzzer reaches everything behind the MAC through real reassembly.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "app/lcm/receive.hpp"
#include "idog_lcm/signed_t.hpp"

using namespace idog::app;
using namespace idog::app::lcmbus;

namespace {

const char* const kChannels[] = {"IDOG_VISION", "IDOG_SCAN",   "IDOG_OBSTACLES", "IDOG_DRIVE",
                                 "IDOG_BASE",   "IDOG_USER",   "IDOG_STATUS",    "IDOG_SPEECH",
                                 "IDOG_HAPTIC", "IDOG_HANDLE", "IDOG_EVENT",     "IDOG_TUNE"};

template <class M>
ReceivePath::Deliver Decoder() {
  return [](const std::uint8_t* d, std::size_t n, std::int64_t) {
    return DecodePayload<M>({d, n}).has_value();
  };
}

void Put32(std::vector<std::uint8_t>& v, std::uint32_t x) {
  for (int s = 24; s >= 0; s -= 8) v.push_back(static_cast<std::uint8_t>(x >> s));
}

// A signed message of `payload` on `channel`, cut as liblcm cuts it into fragments of
// `fragment_bytes` (or one short datagram when it fits and fragment_bytes is 0).
std::vector<std::vector<std::uint8_t>> Datagrams(const Key& key, const std::string& channel,
                                                 std::int64_t seq, std::int64_t now,
                                                 const std::uint8_t* payload, std::size_t n,
                                                 std::size_t fragment_bytes) {
  idog_lcm::signed_t s;
  s.sender = "fuzz/host/1/abcd";
  s.seq = seq;
  s.t_us = now;
  s.payload.assign(payload, payload + n);
  s.payload_size = static_cast<std::int32_t>(n);
  const Mac mac = ComputeMac(key, channel, s.sender, s.seq, s.t_us, s.payload.data(), n);
  std::copy(mac.begin(), mac.end(), s.mac);
  std::vector<std::uint8_t> body(static_cast<std::size_t>(s.getEncodedSize()));
  s.encode(body.data(), 0, static_cast<int>(body.size()));
  std::vector<std::vector<std::uint8_t>> out;
  if (fragment_bytes == 0) {
    std::vector<std::uint8_t> d;
    Put32(d, kMagicShort);
    Put32(d, static_cast<std::uint32_t>(seq));
    d.insert(d.end(), channel.begin(), channel.end());
    d.push_back(0);
    d.insert(d.end(), body.begin(), body.end());
    out.push_back(std::move(d));
    return out;
  }
  const std::size_t count = (body.size() + fragment_bytes - 1) / fragment_bytes;
  for (std::size_t k = 0, offset = 0; k < count; ++k, offset += fragment_bytes) {
    std::vector<std::uint8_t> d;
    Put32(d, kMagicLong);
    Put32(d, static_cast<std::uint32_t>(seq));
    Put32(d, static_cast<std::uint32_t>(body.size()));
    Put32(d, static_cast<std::uint32_t>(offset));
    d.push_back(static_cast<std::uint8_t>(k >> 8));
    d.push_back(static_cast<std::uint8_t>(k));
    d.push_back(static_cast<std::uint8_t>(count >> 8));
    d.push_back(static_cast<std::uint8_t>(count));
    if (k == 0) {
      d.insert(d.end(), channel.begin(), channel.end());
      d.push_back(0);
    }
    const std::size_t end = std::min(body.size(), offset + fragment_bytes);
    d.insert(d.end(), body.begin() + static_cast<std::ptrdiff_t>(offset),
             body.begin() + static_cast<std::ptrdiff_t>(end));
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Key key = [] {
    Key k;
    k.fill(0x5a);
    return k;
  }();
  const std::int64_t now = 1'700'000'000'000'000;
  ReceivePath path(key, "own/host/2/beef", FreshnessOptions{});
  path.Carry("IDOG_VISION", Decoder<msg::Vision>());
  path.Carry("IDOG_SCAN", Decoder<msg::Scan>());
  path.Carry("IDOG_OBSTACLES", Decoder<msg::Obstacles>());
  path.Carry("IDOG_DRIVE", Decoder<msg::Drive>());
  path.Carry("IDOG_BASE", Decoder<msg::Base>());
  path.Carry("IDOG_USER", Decoder<msg::User>());
  path.Carry("IDOG_STATUS", Decoder<msg::Status>());
  path.Carry("IDOG_SPEECH", Decoder<msg::Speech>());
  path.Carry("IDOG_HAPTIC", Decoder<msg::Haptic>());
  path.Carry("IDOG_HANDLE", Decoder<msg::Handle>());
  path.Carry("IDOG_EVENT", Decoder<msg::Event>());
  path.Carry("IDOG_TUNE", Decoder<msg::Tune>());
  std::int64_t seq = 0;
  std::size_t pos = 0;
  while (pos + 3 <= size) {
    const std::uint8_t who = data[pos];
    const std::size_t n = std::min<std::size_t>(size - pos - 3, (data[pos + 1] << 8) | data[pos + 2]);
    const std::uint8_t* bytes = data + pos + 3;
    pos += 3 + n;
    const std::uint64_t source = who & 0x07;
    if (!(who & 0x80)) {
      (void)path.Take(bytes, n, source, now);
      continue;
    }
    if (n == 0) continue;
    // A key holder's message: channel and fragment size from the first byte, the order of the
    // fragments from the sender byte's bits 3 to 6.
    const std::string channel = kChannels[bytes[0] % 12];
    const std::size_t fragment_bytes = (bytes[0] >> 4) == 0 ? 0 : (bytes[0] >> 4) * 97;
    auto datagrams = Datagrams(key, channel, seq++, now, bytes + 1, n - 1, fragment_bytes);
    const int order = (who >> 3) & 0x0f;
    if (order & 1) std::reverse(datagrams.begin(), datagrams.end());
    if (order & 2 && datagrams.size() > 1) datagrams.push_back(datagrams[1]);  // A duplicate.
    if (order & 4 && datagrams.size() > 2) std::swap(datagrams[0], datagrams[2]);
    for (const auto& d : datagrams) (void)path.Take(d.data(), d.size(), source, now);
  }
  return 0;
}
