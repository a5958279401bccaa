// LCM's UDP layer as iDog receives it (app/lcm/udpm.hpp): short messages, long messages put
// together from fragments in any order, and every datagram that does not fit refused before any
// byte of it is copied. Pure: no sockets.
#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/lcm/udpm.hpp"

namespace idog::app::lcmbus {
namespace {

using Bytes = std::vector<std::uint8_t>;

void Put32(Bytes& b, std::uint32_t x) {
  for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<std::uint8_t>(x >> s));
}
void Put16(Bytes& b, std::uint16_t x) {
  b.push_back(static_cast<std::uint8_t>(x >> 8));
  b.push_back(static_cast<std::uint8_t>(x));
}
void PutText(Bytes& b, const std::string& s) {
  b.insert(b.end(), s.begin(), s.end());
  b.push_back(0);
}

Bytes Short(const std::string& channel, const Bytes& payload, std::uint32_t seq = 1) {
  Bytes b;
  Put32(b, kMagicShort);
  Put32(b, seq);
  PutText(b, channel);
  b.insert(b.end(), payload.begin(), payload.end());
  return b;
}

// The fragments liblcm sends for `payload` on `channel`, `piece` bytes each.
std::vector<Bytes> Fragments(const std::string& channel, const Bytes& payload, std::size_t piece,
                             std::uint32_t seq = 7) {
  std::vector<Bytes> out;
  const std::size_t count = (payload.size() + piece - 1) / piece;
  for (std::size_t k = 0; k < count; ++k) {
    Bytes b;
    Put32(b, kMagicLong);
    Put32(b, seq);
    Put32(b, static_cast<std::uint32_t>(payload.size()));
    Put32(b, static_cast<std::uint32_t>(k * piece));
    Put16(b, static_cast<std::uint16_t>(k));
    Put16(b, static_cast<std::uint16_t>(count));
    if (k == 0) PutText(b, channel);
    const std::size_t end = std::min(payload.size(), (k + 1) * piece);
    b.insert(b.end(), payload.begin() + static_cast<std::ptrdiff_t>(k * piece),
             payload.begin() + static_cast<std::ptrdiff_t>(end));
    out.push_back(std::move(b));
  }
  return out;
}

Bytes Payload(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  Bytes b(n);
  for (auto& x : b) x = static_cast<std::uint8_t>(rng());
  return b;
}

class Udpm : public ::testing::Test {
 protected:
  UdpmAssembler a_{[](std::string_view c) { return c == "IDOG_DRIVE" || c == "IDOG_SCAN"; }};
  UdpmDrop drop_ = UdpmDrop::kNone;
  std::optional<UdpmMessage> Feed(const Bytes& b, std::uint64_t source = 1, std::int64_t t = 0) {
    return a_.Feed(b.data(), b.size(), source, t, &drop_);
  }
};

TEST_F(Udpm, AShortMessageIsItsChannelAndPayload) {
  const Bytes p = Payload(80, 1);
  const Bytes d = Short("IDOG_DRIVE", p);
  const auto m = Feed(d);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->channel, "IDOG_DRIVE");
  EXPECT_EQ(Bytes(m->payload.begin(), m->payload.end()), p);
}

TEST_F(Udpm, DatagramsThatAreNotMessagesAreRefusedWithTheirReason) {
  EXPECT_FALSE(Feed(Bytes{0x4c, 0x43, 0x30}));
  EXPECT_EQ(drop_, UdpmDrop::kTooShort);
  EXPECT_FALSE(Feed(Short("IDOG_DRIVE", {1, 2}, 1) = Bytes{'X', 'X', 'X', 'X', 0, 0, 0, 1, 'A', 0}));
  EXPECT_EQ(drop_, UdpmDrop::kBadMagic);
  EXPECT_FALSE(Feed(Short("LCM_SELF_TEST", {1})));
  EXPECT_EQ(drop_, UdpmDrop::kOtherChannel);
  Bytes no_nul;
  Put32(no_nul, kMagicShort);
  Put32(no_nul, 1);
  no_nul.insert(no_nul.end(), 100, 'A');
  EXPECT_FALSE(Feed(no_nul));
  EXPECT_EQ(drop_, UdpmDrop::kBadChannel);
  EXPECT_FALSE(Feed(Short("", {1})));
  EXPECT_EQ(drop_, UdpmDrop::kBadChannel);
  EXPECT_FALSE(Feed(Short("IDOG\x01" "DRIVE", {1})));
  EXPECT_EQ(drop_, UdpmDrop::kBadChannel);
}

// The two datagrams that ended any daemon inside liblcm 1.3.1: a first fragment that claims an
// offset, then a fragment shorter than the long header (liblcm's copy size wrapped to 4 GB).
TEST_F(Udpm, TheShortFragmentThatEndedLiblcmIsRefused) {
  Bytes first;
  for (std::uint32_t x : {kMagicLong, 1u, 1000u, 12u}) Put32(first, x);
  Put16(first, 0);
  Put16(first, 2);
  PutText(first, "IDOG_DRIVE");
  first.insert(first.end(), 100, 'x');
  Bytes second;
  for (std::uint32_t x : {kMagicLong, 1u, 1000u, 4u}) Put32(second, x);
  EXPECT_FALSE(Feed(first));
  EXPECT_EQ(drop_, UdpmDrop::kBadFragment);
  EXPECT_FALSE(Feed(second));
  EXPECT_EQ(drop_, UdpmDrop::kTooShort);
}

TEST_F(Udpm, ALongMessageIsWholeFromItsFragmentsInAnyOrderOnce) {
  const Bytes p = Payload(5000, 2);
  auto frags = Fragments("IDOG_SCAN", p, 1400);
  ASSERT_EQ(frags.size(), 4u);
  for (int order = 0; order < 3; ++order) {
    std::vector<Bytes> f = frags;
    if (order == 1) std::reverse(f.begin(), f.end());
    if (order == 2) std::shuffle(f.begin(), f.end(), std::mt19937(3));
    // Every fragment twice: a duplicate is kept once and the message comes out once.
    int whole = 0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      for (int twice = 0; twice < 2; ++twice) {
        Bytes d = f[i];
        d[7] = static_cast<std::uint8_t>(order);  // Its own seqno.
        const auto m = Feed(d, 5);
        if (m) {
          ++whole;
          EXPECT_EQ(m->channel, "IDOG_SCAN");
          EXPECT_EQ(Bytes(m->payload.begin(), m->payload.end()), p);
        } else {
          EXPECT_EQ(drop_, UdpmDrop::kPartial);
        }
      }
    }
    EXPECT_EQ(whole, 1) << order;
  }
}

TEST_F(Udpm, FragmentsThatDoNotFitTheirMessageAreRefused) {
  const Bytes p = Payload(3000, 4);
  auto frags = Fragments("IDOG_SCAN", p, 1400);
  // The last fragment claims a place past the message's end.
  Bytes past = frags[2];
  past[14] = static_cast<std::uint8_t>(past[14] + 1);  // 256 bytes further on.
  EXPECT_FALSE(Feed(past));
  EXPECT_EQ(drop_, UdpmDrop::kBadFragment);
  // A fragment number at or past the count.
  Bytes number = frags[1];
  number[17] = 3;
  EXPECT_FALSE(Feed(number));
  EXPECT_EQ(drop_, UdpmDrop::kBadFragment);
  // A message over the bound, and one of no bytes, and too many fragments.
  Bytes huge = frags[1];
  huge[8] = 0x7f;
  EXPECT_FALSE(Feed(huge));
  EXPECT_EQ(drop_, UdpmDrop::kTooLarge);
  Bytes empty = frags[1];
  for (int i = 8; i < 12; ++i) empty[static_cast<std::size_t>(i)] = 0;
  EXPECT_FALSE(Feed(empty));
  EXPECT_EQ(drop_, UdpmDrop::kTooLarge);
  Bytes many = frags[1];
  many[18] = 0x01;  // 256 + 3 fragments.
  EXPECT_FALSE(Feed(many));
  EXPECT_EQ(drop_, UdpmDrop::kTooLarge);
  // A fragment that disagrees with the others on the message's size.
  EXPECT_FALSE(Feed(frags[0]));
  Bytes other_size = frags[1];
  other_size[11] = static_cast<std::uint8_t>(other_size[11] + 1);
  EXPECT_FALSE(Feed(other_size));
  EXPECT_EQ(drop_, UdpmDrop::kBadFragment);
  // A first fragment of another program's channel keeps no slot.
  EXPECT_FALSE(Feed(Fragments("SOMEONE_ELSE", p, 1400)[0]));
  EXPECT_EQ(drop_, UdpmDrop::kOtherChannel);
  // The genuine rest still makes the message.
  EXPECT_FALSE(Feed(frags[1]));
  const auto m = Feed(frags[2]);
  ASSERT_TRUE(m);
  EXPECT_EQ(Bytes(m->payload.begin(), m->payload.end()), p);
}

// Fragments that overlap fill every bit yet hold more bytes than the message: not a message
// liblcm would send. (Overlaps whose sizes add up exactly make a message of the wrong bytes,
// in bounds; its MAC refuses it.)
TEST_F(Udpm, OverlappingFragmentsAreNoMessage) {
  const Bytes p = Payload(3000, 5);
  auto frags = Fragments("IDOG_SCAN", p, 1400);
  Bytes overlap = frags[1];  // Fragment 1's bytes and place, numbered 2.
  overlap[17] = 2;
  EXPECT_FALSE(Feed(frags[0]));
  EXPECT_FALSE(Feed(frags[1]));
  EXPECT_FALSE(Feed(overlap));
  EXPECT_EQ(drop_, UdpmDrop::kBadFragment);
}

TEST_F(Udpm, SendersInterleavedEachGetTheirOwnMessageAndStaleOnesGiveWay) {
  const Bytes p = Payload(4000, 6), q = Payload(4200, 7);
  auto fp = Fragments("IDOG_SCAN", p, 1400, 1), fq = Fragments("IDOG_DRIVE", q, 1400, 1);
  // More senders than slots begin messages they never finish; they give way to the oldest
  // first, and later to age.
  for (std::uint64_t s = 100; s < 100 + 3 * kReassemblySlots; ++s) Feed(fp[0], s, 10);
  int whole = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    if (Feed(fp[i], 1, 20)) ++whole;
    if (auto m = Feed(fq[i], 2, 20)) {
      ++whole;
      EXPECT_EQ(Bytes(m->payload.begin(), m->payload.end()), q);
    }
  }
  EXPECT_EQ(whole, 2);
  // A sender's new message ends its unfinished one.
  EXPECT_FALSE(Feed(fp[0], 3, 30));
  auto next = Fragments("IDOG_SCAN", q, 1400, 2);
  for (std::size_t i = 0; i + 1 < next.size(); ++i) EXPECT_FALSE(Feed(next[i], 3, 30));
  const auto m = Feed(next.back(), 3, 30);
  ASSERT_TRUE(m);
  EXPECT_EQ(Bytes(m->payload.begin(), m->payload.end()), q);
  EXPECT_FALSE(Feed(fp[1], 3, 30));  // The old message's pieces make nothing now.
  EXPECT_FALSE(Feed(fp[2], 3, 30));
}

TEST(UdpmUrl, IsReadWithItsGroupPortAndTtlOrRefusedWithTheReason) {
  std::string why;
  auto u = ParseUdpmUrl("udpm://239.255.76.67:7667?ttl=0", &why);
  ASSERT_TRUE(u);
  EXPECT_EQ(u->group, "239.255.76.67");
  EXPECT_EQ(u->port, 7667);
  EXPECT_EQ(u->ttl, 0);
  u = ParseUdpmUrl("udpm://239.1.2.3:7700?recv_buf_size=2097152&ttl=1", &why);
  ASSERT_TRUE(u);
  EXPECT_EQ(u->ttl, 1);
  EXPECT_EQ(u->port, 7700);
  EXPECT_FALSE(ParseUdpmUrl("memq://", &why));
  EXPECT_NE(why.find("udpm://"), std::string::npos);
  EXPECT_FALSE(ParseUdpmUrl("udpm://10.0.0.1:7667", &why));
  EXPECT_NE(why.find("not an IPv4 multicast group"), std::string::npos) << why;
  EXPECT_FALSE(ParseUdpmUrl("udpm://239.255.76.67:99999", &why));
  EXPECT_NE(why.find("port"), std::string::npos);
  EXPECT_FALSE(ParseUdpmUrl("udpm://239.255.76.67:7667?ttl=300", &why));
  EXPECT_NE(why.find("ttl"), std::string::npos);
  EXPECT_FALSE(ParseUdpmUrl("udpm://239.255.76.67:7667?ttl=", &why));
}

}  // namespace
}  // namespace idog::app::lcmbus
