#include "app/lcm/receive.hpp"

namespace idog::app::lcmbus {

CheckedEnvelope CheckEnvelope(const Key& key, std::string_view own_sender,
                              const std::string& channel, ReplayGuard& guard,
                              const std::uint8_t* data, std::size_t size, std::int64_t now_us) {
  CheckedEnvelope c;
  const std::optional<EnvelopeView> e = ParseEnvelope(data, size);
  if (!e) return c;
  if (e->sender == own_sender) {
    c.verdict = Verdict::kOwn;
    return c;
  }
  // The claims that cost nothing to check, before the MAC that costs a hash.
  if (const Verdict v = guard.Precheck(e->seq, e->t_us, now_us); v != Verdict::kAccepted) {
    c.verdict = v;
    return c;
  }
  if (!VerifyMac(key, channel, e->sender, e->seq, e->t_us, e->payload.data(), e->payload.size(),
                 e->mac.data())) {
    c.verdict = Verdict::kUnauthenticated;
    return c;
  }
  c.verdict = guard.Check(std::string(e->sender), channel, e->seq, e->t_us, now_us);
  if (c.verdict == Verdict::kAccepted) c.envelope = e;
  return c;
}

ReceivePath::ReceivePath(const Key& key, std::string own_sender, FreshnessOptions freshness)
    : key_(key),
      own_sender_(std::move(own_sender)),
      guard_(freshness),
      assembler_([this](std::string_view c) { return receivers_.find(c) != receivers_.end(); }) {}

void ReceivePath::Carry(const std::string& channel, Deliver deliver) {
  receivers_[channel] = std::move(deliver);
}

ReceivePath::Outcome ReceivePath::Take(const std::uint8_t* data, std::size_t size,
                                       std::uint64_t source, std::int64_t now_us) {
  Outcome out;
  UdpmDrop drop = UdpmDrop::kNone;
  const auto message = assembler_.Feed(data, size, source, now_us, &drop);
  if (!message) {
    out.partial = drop == UdpmDrop::kPartial;
    if (drop == UdpmDrop::kOtherChannel) out.verdict = Verdict::kOtherChannel;
    out.why = ToString(drop);
    return out;
  }
  const auto it = receivers_.find(message->channel);
  if (it == receivers_.end()) return out;  // The assembler takes only carried channels.
  out.channel = it->first;
  const CheckedEnvelope c = CheckEnvelope(key_, own_sender_, it->first, guard_,
                                          message->payload.data(), message->payload.size(), now_us);
  out.verdict = c.verdict;
  if (c.verdict != Verdict::kAccepted) return out;
  const EnvelopeView& e = *c.envelope;
  const std::int64_t shift = guard_.ClockShiftUs(std::string(e.sender));
  if (!it->second(e.payload.data(), e.payload.size(), shift)) out.verdict = Verdict::kMalformed;
  return out;
}

}  // namespace idog::app::lcmbus
