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
  if (!VerifyMac(key, channel, e->sender, e->seq, e->t_us, e->payload.data(), e->payload.size(),
                 e->mac.data())) {
    c.verdict = Verdict::kUnauthenticated;
    return c;
  }
  c.verdict = guard.Check(std::string(e->sender), channel, e->seq, e->t_us, now_us);
  if (c.verdict == Verdict::kAccepted) c.envelope = e;
  return c;
}

}  // namespace idog::app::lcmbus
