// Bytes from the LCM bus before any decoder sees them (issue 15): the envelope read in place,
// every payload walked by its schema's layout. Pure: no sockets. The hostile datagrams here
// each ended a module before the checks (lcm-gen's decoders throw or allocate what the bytes
// say); the tests show that they did, then that they are refused.
#include <climits>
#include <cstring>

#include <gtest/gtest.h>

#include "app/lcm/auth.hpp"
#include "app/lcm/convert.hpp"
#include "app/lcm/wire.hpp"
#include "idog_lcm/signed_t.hpp"

namespace idog::app::lcmbus {
namespace {

template <class L>
std::vector<std::uint8_t> Encode(const L& l) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(l.getEncodedSize()));
  EXPECT_EQ(l.encode(b.data(), 0, static_cast<int>(b.size())), static_cast<int>(b.size()));
  return b;
}

void PutI32(std::vector<std::uint8_t>& b, std::size_t at, std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(u >> (24 - 8 * i));
}

template <class M>
bool Fits(const std::vector<std::uint8_t>& b) {
  using L = typename LcmType<M>::type;
  return PayloadFits(b.data(), b.size(), L::getHash(), LcmType<M>::kLayout);
}

// A layout that mirrors its schema consumes exactly what lcm-gen encodes, and no less or more.
template <class M>
void ExpectLayoutMatches(const M& m) {
  const auto b = Encode(ToLcm(m));
  EXPECT_TRUE(Fits<M>(b)) << M::kChannel;
  for (std::size_t n = 0; n < b.size(); ++n) {
    ASSERT_FALSE(Fits<M>(std::vector<std::uint8_t>(b.begin(), b.begin() + n)))
        << M::kChannel << " cut to " << n;
  }
  auto longer = b;
  longer.push_back(0);
  EXPECT_FALSE(Fits<M>(longer)) << M::kChannel;
  auto other = b;
  other[0] ^= 1;  // Another type's hash.
  EXPECT_FALSE(Fits<M>(other)) << M::kChannel;
}

TEST(LcmWire, EveryLayoutMatchesWhatLcmGenEncodes) {
  ExpectLayoutMatches(msg::Vision{1, 2, true, 200, 330.5, 210.25, 0.75, 3.5, "few lines"});
  msg::Scan scan;
  scan.ranges_mm = {0, 19, 20, 5600, 4095};
  ExpectLayoutMatches(scan);
  ExpectLayoutMatches(msg::Scan{});
  ExpectLayoutMatches(msg::Obstacles{5, 6, {{0.5, -0.25}, {1.0, 0.125}, {2, 2}}});
  ExpectLayoutMatches(msg::Drive{7, nav::DriveCommand::Direct(120, -80), true});
  msg::Base base;
  base.battery_percent = 42;
  ExpectLayoutMatches(base);
  ExpectLayoutMatches(msg::User{9, msg::User::Kind::kManual, access::UserAction::kFaster,
                                msg::User::Direction::kLeft, "keyboard"});
  msg::Status st;
  st.transition =
      nav::GuideTransition{std::chrono::seconds(3), nav::GuideState::kGuiding,
                           nav::GuideState::kAvoiding, nav::GuideReason::kObstacleAhead};
  ExpectLayoutMatches(st);
  msg::Speech sp;
  sp.announcement = {"Obstacle ahead.", access::Priority::kUrgent, "obstacle", "obstacle", {}};
  ExpectLayoutMatches(sp);
  ExpectLayoutMatches(msg::Haptic{1, access::HapticCue::kObstacleLeft});
  ExpectLayoutMatches(msg::Handle{1, true, "/dev/input/idog-handle"});
  ExpectLayoutMatches(msg::Event{1, "robot", "ready"});
  ExpectLayoutMatches(msg::Tune{1, "control.kp", 2.5, "web page"});
  base.world_known = true;
  base.world_x_m = -7;
  ExpectLayoutMatches(base);
  ExpectLayoutMatches(msg::Localization{1, true, 3.5, -2.25, 0.5, 0.05, 0.01, 0.9, 500});
  ExpectLayoutMatches(msg::Destination{1, "Room 204", "handle"});
}

// A 31-byte envelope whose sender length is 0: unauthenticated, sent by anyone on the network.
std::vector<std::uint8_t> ZeroSenderDatagram() {
  std::vector<std::uint8_t> b(31, 0);
  const auto h = static_cast<std::uint64_t>(idog_lcm::signed_t::getHash());
  for (int i = 0; i < 8; ++i) b[i] = static_cast<std::uint8_t>(h >> (56 - 8 * i));
  PutI32(b, 8, 0);
  return b;
}

TEST(LcmWire, OneUnauthenticatedDatagramNoLongerEndsAModule) {
  const auto b = ZeroSenderDatagram();
  // What happened before: lcm-gen's decoder throws (the exception ended the daemon).
  idog_lcm::signed_t s;
  EXPECT_THROW(s.decode(b.data(), 0, static_cast<int>(b.size())), std::length_error);
  EXPECT_FALSE(ParseEnvelope(b.data(), b.size()));
  auto negative = b;
  PutI32(negative, 8, -7);
  EXPECT_FALSE(ParseEnvelope(negative.data(), negative.size()));
}

idog_lcm::signed_t Envelope(std::vector<std::uint8_t> payload) {
  idog_lcm::signed_t s;
  s.sender = "controller/host/1/abcd";
  s.seq = 3;
  s.t_us = 1'700'000'000'000'000;
  s.payload_size = static_cast<std::int32_t>(payload.size());
  s.payload = std::move(payload);
  for (int i = 0; i < 32; ++i) s.mac[i] = static_cast<std::uint8_t>(i);
  return s;
}

TEST(LcmWire, AGenuineEnvelopeIsReadInPlace) {
  const auto s = Envelope({1, 2, 3, 4, 5});
  const auto b = Encode(s);
  const auto e = ParseEnvelope(b.data(), b.size());
  ASSERT_TRUE(e);
  EXPECT_EQ(e->sender, s.sender);
  EXPECT_EQ(e->seq, 3);
  EXPECT_EQ(e->t_us, s.t_us);
  ASSERT_EQ(e->payload.size(), 5u);
  EXPECT_EQ(e->payload.data(), b.data() + (b.size() - 32 - 5));  // A view, not a copy.
  EXPECT_EQ(e->mac[31], 31);
  EXPECT_TRUE(ParseEnvelope(Encode(Envelope({})).data(), Encode(Envelope({})).size()));
}

TEST(LcmWire, EnvelopeSizesThatDoNotMatchTheBytesAreRefusedBeforeAnyAllocation) {
  const auto good = Encode(Envelope({1, 2, 3}));
  const std::size_t size_at = 8 + 4 + 23 + 8 + 8;  // hash, sender length, sender + NUL, seq, t.
  for (const std::int32_t bad : {INT32_MAX, -1, INT32_MIN, 2, 4, 65537}) {
    auto b = good;
    PutI32(b, size_at, bad);
    EXPECT_FALSE(ParseEnvelope(b.data(), b.size())) << bad;
  }
  // A payload above the bound, even when every byte is there.
  const auto big = Encode(Envelope(std::vector<std::uint8_t>(kMaxPayloadBytes + 1, 7)));
  EXPECT_FALSE(ParseEnvelope(big.data(), big.size()));
  // A sender without its NUL, one with a NUL inside, one too long.
  auto no_nul = good;
  no_nul[8 + 4 + 22] = 'x';
  EXPECT_FALSE(ParseEnvelope(no_nul.data(), no_nul.size()));
  auto inner_nul = good;
  inner_nul[8 + 4 + 3] = 0;
  EXPECT_FALSE(ParseEnvelope(inner_nul.data(), inner_nul.size()));
  auto long_sender = Envelope({1});
  long_sender.sender = std::string(kMaxSenderBytes + 1, 's');
  const auto ls = Encode(long_sender);
  EXPECT_FALSE(ParseEnvelope(ls.data(), ls.size()));
  // Trailing bytes after the MAC.
  auto trailing = good;
  trailing.push_back(0);
  EXPECT_FALSE(ParseEnvelope(trailing.data(), trailing.size()));
}

// Behind a valid MAC, a module with a bug may still send lengths that lcm-gen's decoders act on.
TEST(LcmWire, PayloadLengthsAndCountsAreCheckedBeforeLcmGenDecodes) {
  msg::Speech sp;
  sp.announcement = {"Hello.", access::Priority::kNormal, "t", "", {}};
  auto speech = Encode(ToLcm(sp));
  PutI32(speech, 8 + 8 + 1, 0);  // The text's length.
  idog_lcm::speech_t l;
  EXPECT_THROW(l.decode(speech.data(), 0, static_cast<int>(speech.size())), std::length_error);
  EXPECT_FALSE(Fits<msg::Speech>(speech));

  auto status = Encode(ToLcm(msg::Status{}));
  PutI32(status, 8 + 8, -5);  // The state's length.
  EXPECT_FALSE(Fits<msg::Status>(status));

  msg::Scan scan;
  scan.ranges_mm = {100, 200};
  auto scan_bytes = Encode(ToLcm(scan));
  const std::size_t count_at = 8 + 8 + 8 + 5 * 2;
  for (const std::int32_t bad : {INT32_MAX, -1, 3, kMaxArrayCount + 1}) {
    auto b = scan_bytes;
    PutI32(b, count_at, bad);
    EXPECT_FALSE(Fits<msg::Scan>(b)) << bad;
  }
  auto obstacles = Encode(ToLcm(msg::Obstacles{0, 0, {{1, 1}}}));
  PutI32(obstacles, 8 + 8 + 8, -1);
  EXPECT_FALSE(Fits<msg::Obstacles>(obstacles));
  // A text above the bound.
  msg::Event ev{1, "robot", std::string(kMaxTextBytes + 1, 'a')};
  EXPECT_FALSE(Fits<msg::Event>(Encode(ToLcm(ev))));
}

// Every byte flipped, and every length field set to every awkward value: the checks never read
// outside the buffer (ASan in the sanitizer build) and never accept what lcm-gen would reject.
TEST(LcmWire, NoMutationOfAGenuineMessageGetsPastTheChecksAndFailsToDecode) {
  msg::Status st;
  st.transition =
      nav::GuideTransition{std::chrono::seconds(3), nav::GuideState::kGuiding,
                           nav::GuideState::kAvoiding, nav::GuideReason::kObstacleAhead};
  const auto good = Encode(ToLcm(st));
  for (std::size_t i = 0; i < good.size(); ++i) {
    for (const int v : {0x00, 0x01, 0x7f, 0x80, 0xff}) {
      auto b = good;
      b[i] = static_cast<std::uint8_t>(v);
      if (!Fits<msg::Status>(b)) continue;
      idog_lcm::status_t l;
      int used = -1;
      ASSERT_NO_THROW(used = l.decode(b.data(), 0, static_cast<int>(b.size()))) << i;
      EXPECT_EQ(used, static_cast<int>(b.size())) << i;
    }
  }
}

// The replay guard sees whatever a key holder sends: its arithmetic cannot overflow, and no
// sequence number lets an exact replay through.
TEST(LcmWire, TheReplayGuardHoldsAtTheExtremes) {
  ReplayGuard g;
  const std::int64_t now = 1'700'000'000'000'000;
  // A negative sequence number was accepted again and again (the window looked empty).
  for (int k = 0; k < 3; ++k) EXPECT_NE(g.Check("a", "C", -5, now, now), Verdict::kAccepted);
  EXPECT_EQ(g.Check("a", "C", INT64_MIN, now, now), Verdict::kMalformed);
  // Timestamps at the ends of int64: too old and from the future, not wrapped round.
  EXPECT_EQ(g.Check("a", "C", 0, INT64_MIN, now), Verdict::kTooOld);
  EXPECT_EQ(g.Check("a", "C", 0, INT64_MAX, now), Verdict::kFromTheFuture);
  EXPECT_EQ(g.Check("a", "C", 0, INT64_MIN, INT64_MAX), Verdict::kTooOld);
  EXPECT_EQ(g.Check("a", "C", 0, INT64_MAX, INT64_MIN), Verdict::kFromTheFuture);
  // Sequence numbers at the top: a jump there, then nothing below it gets in again.
  EXPECT_EQ(g.Check("b", "C", 0, now, now), Verdict::kAccepted);
  EXPECT_EQ(g.Check("b", "C", INT64_MAX, now, now), Verdict::kAccepted);
  EXPECT_EQ(g.Check("b", "C", INT64_MAX, now, now), Verdict::kReplayed);
  EXPECT_EQ(g.Check("b", "C", 0, now, now), Verdict::kOutOfOrder);
  // Replay mode: a first message stamped at the very bottom does not wrap the offset.
  ReplayGuard r(FreshnessOptions{500'000, true});
  EXPECT_EQ(r.Check("c", "C", 0, INT64_MIN, INT64_MAX), Verdict::kTooOld);
  EXPECT_EQ(r.Check("d", "C", 0, 5, now), Verdict::kAccepted);
  EXPECT_EQ(r.Check("d", "C", 1, INT64_MIN, now), Verdict::kTooOld);
  EXPECT_EQ(r.Check("d", "C", 2, INT64_MAX, now), Verdict::kFromTheFuture);
}

}  // namespace
}  // namespace idog::app::lcmbus
