// The LCM bus (issue: distributed modules), in one process: authentication and conversion
// (pure), then two transports. Runs inside a private network namespace (tests/netns-run:
// `unshare --net`, lo up, 224.0.0.0/4 routed on lo), so that no packet leaves it; the daemons
// in separate processes are in lcm_daemons_test.cpp.
#include <ifaddrs.h>
#include <sys/stat.h>

#include <chrono>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <sodium.h>

#include "app/bus/bus.hpp"
#include "app/lcm/auth.hpp"
#include "app/lcm/convert.hpp"
#include "app/lcm/lcm_transport.hpp"
#include "tests/app/lcm_support.hpp"

namespace idog::app::lcmbus {
namespace {

using namespace test;
namespace asio = boost::asio;
using namespace std::chrono_literals;

// Every test here runs where only the loopback exists: nothing can leave the namespace.
TEST(Namespace, OnlyTheLoopbackExists) {
  ifaddrs* all = nullptr;
  ASSERT_EQ(getifaddrs(&all), 0);
  int interfaces = 0;
  for (ifaddrs* i = all; i; i = i->ifa_next) {
    EXPECT_STREQ(i->ifa_name, "lo");
    ++interfaces;
  }
  freeifaddrs(all);
  EXPECT_GT(interfaces, 0);
}

// ---------------------------------------------------------------------------------------------
// Keys and MACs.

TEST(Auth, KeyFilesMustBePrivateAndWellFormed) {
  const fs::path d = TempDir();
  const std::string good = (d / "good.key").string();
  ASSERT_TRUE(WriteNewKey(good).ok());
  EXPECT_EQ(fs::status(good).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  std::string error;
  const auto key = LoadKey(good, &error);
  ASSERT_TRUE(key) << error;
  EXPECT_FALSE(WriteNewKey(good).ok());  // Never overwrites a key.

  ::chmod(good.c_str(), 0644);
  EXPECT_FALSE(LoadKey(good, &error));
  EXPECT_NE(error.find("may be read by other users"), std::string::npos) << error;

  const std::string short_key = (d / "short.key").string();
  std::ofstream(short_key) << "abcd\n";
  ::chmod(short_key.c_str(), 0600);
  EXPECT_FALSE(LoadKey(short_key, &error));
  EXPECT_NE(error.find("64 hexadecimal digits"), std::string::npos) << error;
  EXPECT_FALSE(LoadKey((d / "missing.key").string(), &error));
  EXPECT_NE(error.find("cannot be read"), std::string::npos) << error;
  fs::remove_all(d);
}

TEST(Auth, TheMacCoversChannelSenderSequenceTimeAndPayload) {
  const Key k = TestKey(7);
  const std::vector<std::uint8_t> p = {1, 2, 3, 4};
  const Mac m = ComputeMac(k, "IDOG_DRIVE", "controller/a", 5, 1000, p.data(), p.size());
  EXPECT_TRUE(VerifyMac(k, "IDOG_DRIVE", "controller/a", 5, 1000, p.data(), p.size(), m.data()));
  EXPECT_FALSE(
      VerifyMac(TestKey(8), "IDOG_DRIVE", "controller/a", 5, 1000, p.data(), p.size(), m.data()));
  EXPECT_FALSE(VerifyMac(k, "IDOG_USER", "controller/a", 5, 1000, p.data(), p.size(), m.data()));
  EXPECT_FALSE(VerifyMac(k, "IDOG_DRIVE", "controller/b", 5, 1000, p.data(), p.size(), m.data()));
  EXPECT_FALSE(VerifyMac(k, "IDOG_DRIVE", "controller/a", 6, 1000, p.data(), p.size(), m.data()));
  EXPECT_FALSE(VerifyMac(k, "IDOG_DRIVE", "controller/a", 5, 1001, p.data(), p.size(), m.data()));
  std::vector<std::uint8_t> q = p;
  q[2] ^= 1;
  EXPECT_FALSE(VerifyMac(k, "IDOG_DRIVE", "controller/a", 5, 1000, q.data(), q.size(), m.data()));
  // Known answer: HMAC-SHA256 with key 32 x 0x07 over "C\0S\0" + seq 1 + t 2 + "x".
  const std::uint8_t x = 'x';
  const Mac known = ComputeMac(k, "C", "S", 1, 2, &x, 1);
  std::uint8_t msg[] = {'C', 0, 'S', 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 2, 'x'};
  Mac direct;
  crypto_auth_hmacsha256(direct.data(), msg, sizeof msg, k.data());
  EXPECT_EQ(known, direct);
}

TEST(Auth, TheGuardRefusesReplayedOutOfOrderOldAndFutureMessages) {
  ReplayGuard g;
  const std::int64_t now = 10'000'000;
  EXPECT_EQ(g.Check("a", "C", 0, now, now), Verdict::kAccepted);
  EXPECT_EQ(g.Check("a", "C", 1, now, now), Verdict::kAccepted);
  EXPECT_EQ(g.Check("a", "C", 1, now, now), Verdict::kReplayed);
  EXPECT_EQ(g.Check("a", "C", 5, now, now), Verdict::kAccepted);
  EXPECT_EQ(g.Check("a", "C", 3, now, now), Verdict::kOutOfOrder);  // Never seen, but late.
  EXPECT_EQ(g.Check("a", "C", 3, now, now), Verdict::kReplayed);
  EXPECT_EQ(g.Check("a", "C", 0, now, now), Verdict::kReplayed);
  EXPECT_EQ(g.Check("a", "D", 0, now, now), Verdict::kAccepted);  // Per channel.
  EXPECT_EQ(g.Check("b", "C", 0, now, now), Verdict::kAccepted);  // Per sender (a restart).
  EXPECT_EQ(g.Check("a", "C", 6, now - 600'000, now), Verdict::kTooOld);
  EXPECT_EQ(g.Check("a", "C", 6, now + 600'000, now), Verdict::kFromTheFuture);
  EXPECT_EQ(g.Check("a", "C", 6, now - 400'000, now), Verdict::kAccepted);
  EXPECT_EQ(g.Check("a", "C", 1000, now, now), Verdict::kAccepted);  // A jump ahead is fine.
  EXPECT_EQ(g.Check("a", "C", 999, now, now), Verdict::kOutOfOrder);
}

TEST(Auth, ReplayModeAgesARecordedSenderByItsOwnClock) {
  ReplayGuard g(FreshnessOptions{500'000, true});
  const std::int64_t now = 50'000'000, recorded = 1'000'000;  // 49 s ago.
  EXPECT_EQ(g.Check("a", "C", 0, recorded, now), Verdict::kAccepted);
  EXPECT_EQ(g.Check("a", "C", 1, recorded + 100'000, now + 100'000), Verdict::kAccepted);
  // A message held back by more than the allowed age is still too old.
  EXPECT_EQ(g.Check("a", "C", 2, recorded + 200'000, now + 900'000), Verdict::kTooOld);
  EXPECT_EQ(g.Check("a", "C", 1, recorded + 300'000, now + 300'000), Verdict::kReplayed);
}

// ---------------------------------------------------------------------------------------------
// Conversion at the boundary.

template <class M>
M RoundTrip(const M& m) {
  const auto l = ToLcm(m);
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(l.getEncodedSize()));
  EXPECT_EQ(l.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  typename LcmType<M>::type back;
  EXPECT_EQ(back.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  const auto r = FromLcm(back);
  EXPECT_TRUE(r.has_value());
  return r.value_or(M{});
}

TEST(Convert, EveryMessageSurvivesTheTripThroughLcm) {
  msg::Vision v{1, 2, true, 200, 330.5, 210.25, 0.75, 3.5, ""};
  const auto v2 = RoundTrip(v);
  EXPECT_EQ(v2.deviation, 200);
  EXPECT_EQ(v2.vp_x, 330.5);
  EXPECT_FALSE(RoundTrip(msg::Vision{}).deviation.has_value());

  msg::Scan s;
  s.ranges_mm = {0, 19, 20, 5600, 4095};
  EXPECT_EQ(RoundTrip(s).ranges_mm, s.ranges_mm);

  msg::Obstacles o{5, 6, {{0.5, -0.25}, {1.0, 0.125}}};
  EXPECT_EQ(RoundTrip(o).points, o.points);

  msg::Drive d{7, nav::DriveCommand::Direct(120, -80), true};
  EXPECT_EQ(RoundTrip(d).command, d.command);
  EXPECT_TRUE(RoundTrip(d).manual);
  msg::Drive spin{7, nav::Spin(0.12, false), false};
  EXPECT_EQ(RoundTrip(spin).command, spin.command);

  msg::Base b;
  b.bump = true;
  b.battery_percent = 42;
  b.yaw_rad = 0.5;
  EXPECT_EQ(RoundTrip(b).battery_percent, 42);
  EXPECT_TRUE(RoundTrip(b).bump);
  // Where a base truly is comes only from a simulated one.
  b.world_known = true;
  b.world_x_m = 4.5;
  EXPECT_FALSE(RoundTrip(b).world_known);
  b.simulated = true;
  EXPECT_TRUE(RoundTrip(b).world_known);
  EXPECT_EQ(RoundTrip(b).world_x_m, 4.5);

  const msg::Localization loc = RoundTrip(msg::Localization{1, true, 3.5, -2.25, 0.5, 0.05, 0.01, 0.9, 500});
  EXPECT_TRUE(loc.converged);
  EXPECT_EQ(loc.y_m, -2.25);
  EXPECT_EQ(loc.particles, 500);
  EXPECT_EQ(RoundTrip(msg::Destination{1, "Room 204", "handle"}).place, "Room 204");

  msg::User u{9, msg::User::Kind::kManual, access::UserAction::kFaster, msg::User::Direction::kLeft,
              "keyboard"};
  EXPECT_EQ(RoundTrip(u).direction, msg::User::Direction::kLeft);
  EXPECT_EQ(RoundTrip(u).action, access::UserAction::kFaster);

  msg::Status st;
  st.state = nav::GuideState::kAvoiding;
  st.reason = nav::GuideReason::kObstacleAhead;
  st.transition =
      nav::GuideTransition{std::chrono::seconds(3), nav::GuideState::kGuiding,
                           nav::GuideState::kAvoiding, nav::GuideReason::kObstacleAhead};
  const auto st2 = RoundTrip(st);
  EXPECT_EQ(st2.state, nav::GuideState::kAvoiding);
  ASSERT_TRUE(st2.transition);
  EXPECT_EQ(st2.transition->from, nav::GuideState::kGuiding);
  EXPECT_EQ(st2.transition->at, std::chrono::seconds(3));

  msg::Speech sp;
  sp.announcement = {"Obstacle ahead.", access::Priority::kUrgent, "obstacle", "obstacle", {}};
  EXPECT_EQ(RoundTrip(sp).announcement.text, "Obstacle ahead.");
  EXPECT_EQ(RoundTrip(sp).announcement.priority, access::Priority::kUrgent);
  EXPECT_EQ(RoundTrip(msg::Haptic{1, access::HapticCue::kObstacleLeft}).cue,
            access::HapticCue::kObstacleLeft);
  EXPECT_EQ(RoundTrip(msg::Event{1, "robot", "ready"}).text, "ready");
  const msg::Tune tune = RoundTrip(msg::Tune{1, "control.kp", 2.5, "web page"});
  EXPECT_EQ(tune.name, "control.kp");
  EXPECT_EQ(tune.value, 2.5);
  EXPECT_TRUE(RoundTrip(msg::Handle{1, true, "/dev/input/idog-handle"}).connected);
}

TEST(Convert, ValuesNoModuleCouldHaveSentAreRefused) {
  idog_lcm::drive_t d = ToLcm(msg::Drive{1, nav::DriveFromCurvature(0.3, 0), false});
  d.velocity_mm_s = 900;  // Beyond the Create's 500 mm/s.
  EXPECT_FALSE(FromLcm(d));
  d = ToLcm(msg::Drive{});
  d.kind = 7;
  EXPECT_FALSE(FromLcm(d));
  idog_lcm::status_t s = ToLcm(msg::Status{});
  s.state = "dancing";
  EXPECT_FALSE(FromLcm(s));
  idog_lcm::user_t u = ToLcm(msg::User{});
  u.action = "self_destruct";
  EXPECT_FALSE(FromLcm(u));
  idog_lcm::obstacles_t o = ToLcm(msg::Obstacles{0, 0, {{1, 1}}});
  o.count = 5;
  EXPECT_FALSE(FromLcm(o));
}

// ---------------------------------------------------------------------------------------------
// Transports in one process.

class TwoTransports : public WithKey {
 protected:
  void SetUp() override {
    WithKey::SetUp();
    LcmOptions o;
    o.url = kUrl;
    o.key_file = key_path_;
    o.sender_name = "a";
    a_ = std::make_unique<LcmTransport>(io_, bus_a_, o);
    o.sender_name = "b";
    b_ = std::make_unique<LcmTransport>(io_, bus_b_, o);
    ASSERT_TRUE(a_->Start().ok());
    ASSERT_TRUE(b_->Start().ok());
    bus_a_.Subscribe<msg::Drive>([this](const msg::Drive& d) { at_a_.push_back(d); });
    bus_b_.Subscribe<msg::Drive>([this](const msg::Drive& d) { at_b_.push_back(d); });
  }
  void TearDown() override { fs::remove_all(dir_); }
  void RunFor(std::chrono::milliseconds d) {
    io_.restart();
    io_.run_for(d);
  }

  asio::io_context io_;
  Bus bus_a_{io_.get_executor()}, bus_b_{io_.get_executor()};
  std::unique_ptr<LcmTransport> a_, b_;
  std::vector<msg::Drive> at_a_, at_b_;
};

TEST_F(TwoTransports, AMessageCrossesOnceAndDoesNotEchoBack) {
  const auto cmd = nav::DriveFromCurvature(0.3, 0.5);
  bus_a_.Publish(msg::Drive{msg::NowMicros(), cmd, false});
  RunFor(200ms);
  ASSERT_EQ(at_b_.size(), 1u);
  EXPECT_EQ(at_b_[0].command, cmd);
  EXPECT_EQ(at_a_.size(), 1u);  // Its own, locally; not again from the network.
  EXPECT_EQ(b_->counters().by_verdict.at(Verdict::kAccepted), 1);
  EXPECT_EQ(a_->counters().by_verdict.at(Verdict::kOwn), 1);
}

TEST_F(TwoTransports, ForgedTamperedReplayedAndOldMessagesAreDroppedAndCounted) {
  RawLcm raw;
  raw.Keep("IDOG_DRIVE");
  RunFor(50ms);
  bus_a_.Publish(msg::Drive{msg::NowMicros(), nav::DriveFromCurvature(0.2, 0), false});
  RunFor(200ms);
  ASSERT_EQ(at_b_.size(), 1u);
  const auto genuine = raw.Kept("IDOG_DRIVE");
  ASSERT_EQ(genuine.size(), 1u);

  // Forged: another key.
  raw.PublishDrive(TestKey(1), "controller/x", 0, msg::NowMicros(),
                   nav::DriveFromCurvature(0.5, 0));
  // Tampered: the genuine envelope with one payload byte changed.
  std::vector<std::uint8_t> tampered = genuine[0].second;
  tampered[tampered.size() - 40] ^= 0x10;
  raw.PublishRaw("IDOG_DRIVE", tampered);
  // Replayed: the genuine bytes again, at once.
  raw.PublishRaw("IDOG_DRIVE", genuine[0].second);
  // Old: correctly signed, stamped 2 s ago.
  raw.PublishDrive(key_, "controller/y", 0, msg::NowMicros() - 2'000'000,
                   nav::DriveFromCurvature(0.5, 0));
  // Garbage.
  raw.PublishRaw("IDOG_DRIVE", {1, 2, 3});
  RunFor(300ms);
  EXPECT_EQ(at_b_.size(), 1u);  // Only the genuine one ever arrived.
  const auto& c = b_->counters().by_verdict;
  EXPECT_EQ(c.at(Verdict::kUnauthenticated), 2);
  EXPECT_EQ(c.at(Verdict::kReplayed), 1);
  EXPECT_EQ(c.at(Verdict::kTooOld), 1);
  EXPECT_EQ(c.at(Verdict::kMalformed), 1);
  // Correctly signed and fresh, from a sender the test plays: accepted (the check is not
  // refusing everything).
  raw.PublishDrive(key_, "controller/y", 1, msg::NowMicros(), nav::DriveFromCurvature(0.1, 0));
  RunFor(200ms);
  EXPECT_EQ(at_b_.size(), 2u);
}

// Issue 15: datagrams that each ended a module (or stalled its loop) before the checks. The
// transport refuses and counts them, and the genuine message after them still arrives.
TEST_F(TwoTransports, HostileDatagramsAreRefusedAndTheModuleGoesOn) {
  RawLcm raw;
  RunFor(50ms);
  // Unauthenticated: a sender length of 0 (lcm-gen threw std::length_error), and a payload
  // size of 2^31-1 (lcm-gen allocated and zeroed 2 GiB before looking).
  std::vector<std::uint8_t> zero_sender(31, 0);
  const auto h = static_cast<std::uint64_t>(idog_lcm::signed_t::getHash());
  for (int i = 0; i < 8; ++i) zero_sender[i] = static_cast<std::uint8_t>(h >> (56 - 8 * i));
  std::vector<std::uint8_t> huge = zero_sender;
  huge.resize(8 + 4 + 2 + 16 + 4 + 32);
  huge[11] = 2;  // Sender "x".
  huge[12] = 'x';
  huge[13] = 0;
  for (int i = 0; i < 4; ++i) huge[30 + i] = i == 0 ? 0x7f : 0xff;
  for (int k = 0; k < 20; ++k) {
    raw.PublishRaw("IDOG_DRIVE", zero_sender);
    raw.PublishRaw("IDOG_SPEECH", huge);
  }
  // Authenticated but malformed: a speech payload whose text length is 0, a scan whose count
  // is 2^31-1.
  msg::Speech sp;
  sp.announcement = {"Hello.", access::Priority::kNormal, "t", "", {}};
  idog_lcm::speech_t sl = ToLcm(sp);
  std::vector<std::uint8_t> speech(static_cast<std::size_t>(sl.getEncodedSize()));
  sl.encode(speech.data(), 0, static_cast<int>(speech.size()));
  speech[17] = speech[18] = speech[19] = speech[20] = 0;
  raw.PublishSigned(key_, "IDOG_SPEECH", "speech/z", 0, msg::NowMicros(), speech);
  msg::Scan scan;
  scan.ranges_mm = {100, 200};
  idog_lcm::scan_t scl = ToLcm(scan);
  std::vector<std::uint8_t> scan_bytes(static_cast<std::size_t>(scl.getEncodedSize()));
  scl.encode(scan_bytes.data(), 0, static_cast<int>(scan_bytes.size()));
  scan_bytes[34] = 0x7f;
  scan_bytes[35] = scan_bytes[36] = scan_bytes[37] = 0xff;
  raw.PublishSigned(key_, "IDOG_SCAN", "laser/z", 0, msg::NowMicros(), scan_bytes);
  // A negative sequence number, exactly replayed: accepted again and again before.
  for (int k = 0; k < 3; ++k) {
    raw.PublishDrive(key_, "controller/neg", -5, msg::NowMicros(), nav::DriveFromCurvature(0.4, 0));
  }
  RunFor(300ms);
  EXPECT_TRUE(at_b_.empty());
  const auto& c = b_->counters().by_verdict;
  EXPECT_EQ(c.at(Verdict::kMalformed), 40 + 2 + 3);
  bus_a_.Publish(msg::Drive{msg::NowMicros(), nav::DriveFromCurvature(0.2, 0), false});
  RunFor(200ms);
  EXPECT_EQ(at_b_.size(), 1u);
}

}  // namespace
}  // namespace idog::app::lcmbus
