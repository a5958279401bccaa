// The LCM bus (issue: distributed modules). Runs inside a private network namespace
// (tests/netns-run: `unshare --net`, lo up, 224.0.0.0/4 routed on lo), so that no packet leaves
// it. Authentication and conversion first (pure), then two transports in one process, then the
// daemons in separate processes driving the Create emulator, with modules killed mid-run,
// forged and replayed commands, and a session recorded with lcm-logger replayed with
// lcm-logplayer into a controller daemon.
#include <fcntl.h>
#include <ifaddrs.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <mutex>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <lcm/eventlog.h>
#include <sodium.h>
#include <lcm/lcm-cpp.hpp>

#include "app/bus/bus.hpp"
#include "app/lcm/auth.hpp"
#include "app/lcm/convert.hpp"
#include "app/lcm/lcm_transport.hpp"
#include "idog_lcm/signed_t.hpp"
#include "tests/emulators/create_emulator.hpp"
#include "tests/support/spawn.hpp"

extern char** environ;

namespace idog::app::lcmbus {
namespace {

namespace fs = std::filesystem;
namespace asio = boost::asio;
using namespace std::chrono_literals;

const char* kUrl = "udpm://239.255.76.67:7667?ttl=0";

fs::path TempDir() {
  const fs::path d =
      fs::temp_directory_path() / ("idog_lcm_" + std::to_string(::getpid()) + "_" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

Key TestKey(std::uint8_t fill) {
  Key k;
  k.fill(fill);
  return k;
}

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

// An LCM instance of the test's own: publishes raw bytes and keeps what arrives.
class RawLcm {
 public:
  RawLcm() : lcm_(kUrl) {
    EXPECT_TRUE(lcm_.good());
    thread_ = std::thread([this] {
      while (!stop_) lcm_.handleTimeout(20);
    });
  }
  ~RawLcm() {
    stop_ = true;
    thread_.join();
  }
  void Keep(const std::string& channel) {
    lcm_.subscribeFunction(
        channel,
        +[](const lcm::ReceiveBuffer* rbuf, const std::string& ch, RawLcm* self) {
          std::lock_guard<std::mutex> lock(self->mu_);
          const auto* p = static_cast<const std::uint8_t*>(rbuf->data);
          self->kept_[ch].push_back(
              {rbuf->recv_utime, std::vector<std::uint8_t>(p, p + rbuf->data_size)});
        },
        this);
  }
  std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>> Kept(const std::string& ch) {
    std::lock_guard<std::mutex> lock(mu_);
    return kept_[ch];
  }
  void PublishRaw(const std::string& channel, const std::vector<std::uint8_t>& bytes) {
    lcm_.publish(channel, bytes.data(), static_cast<unsigned>(bytes.size()));
  }
  // A drive command signed with `key` as `sender`.
  void PublishDrive(const Key& key, const std::string& sender, std::int64_t seq, std::int64_t t_us,
                    const nav::DriveCommand& c) {
    const idog_lcm::drive_t d = ToLcm(msg::Drive{t_us, c, false});
    idog_lcm::signed_t s;
    s.sender = sender;
    s.seq = seq;
    s.t_us = t_us;
    s.payload_size = d.getEncodedSize();
    s.payload.resize(static_cast<std::size_t>(s.payload_size));
    d.encode(s.payload.data(), 0, s.payload_size);
    const Mac m =
        ComputeMac(key, "IDOG_DRIVE", sender, seq, t_us, s.payload.data(), s.payload.size());
    std::copy(m.begin(), m.end(), s.mac);
    lcm_.publish("IDOG_DRIVE", &s);
  }

 private:
  lcm::LCM lcm_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::mutex mu_;
  std::map<std::string, std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>>> kept_;
};

// The messages kept on a channel, out of their signed envelopes.
template <class L>
std::vector<L> Payloads(RawLcm& raw, const std::string& channel) {
  std::vector<L> out;
  for (const auto& [t, bytes] : raw.Kept(channel)) {
    idog_lcm::signed_t s;
    L l;
    if (s.decode(bytes.data(), 0, static_cast<int>(bytes.size())) > 0 &&
        l.decode(s.payload.data(), 0, s.payload_size) > 0) {
      out.push_back(l);
    }
  }
  return out;
}

// A test folder with a fresh key in it.
class WithKey : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = TempDir();
    key_path_ = (dir_ / "key").string();
    ASSERT_TRUE(WriteNewKey(key_path_).ok());
    std::string e;
    key_ = *LoadKey(key_path_, &e);
  }
  fs::path dir_;
  std::string key_path_;
  Key key_{};
};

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

// ---------------------------------------------------------------------------------------------
// Daemons in separate processes.

class Daemons : public WithKey {
 protected:
  void TearDown() override {
    for (auto& [name, pid] : pids_) {
      if (pid > 0) {
        kill(pid, SIGKILL);
        waitpid(pid, nullptr, 0);
      }
    }
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string Config(const std::string& robot_port, bool autostart = true) {
    const std::string p = (dir_ / "idog.toml").string();
    std::ofstream(p) << "[robot]\nport = \"" << robot_port
                     << "\"\n[audio]\nsink = \"wav:" << (dir_ / "speech.wav").string()
                     << "\"\nearcons = \"" << IDOG_SOUNDS_DIR
                     << "\"\n[guide]\nautostart = " << (autostart ? "true" : "false")
                     << "\n[sim]\nscenario = \"" << IDOG_SCENARIO_DIR
                     << "/straight_offset.toml\"\n[lcm]\nurl = \"" << kUrl << "\"\nkey_file = \""
                     << key_path_ << "\"\n";
    return p;
  }
  pid_t Spawn(const std::string& name, std::vector<std::string> args, const std::string& log,
              const std::string& program = IDOG_BINARY) {
    args.insert(args.begin(), program);
    const pid_t pid = idog::testing::SpawnWithLog(args, (dir_ / log).string(), true);
    EXPECT_GT(pid, 0) << program;
    pids_[name] = pid;
    return pid;
  }
  pid_t Daemon(const std::string& module, const std::string& config,
               std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"daemon", module, "--config", config};
    args.insert(args.end(), extra.begin(), extra.end());
    return Spawn(module, args, module + ".log");
  }
  int Stop(const std::string& name, int sig = SIGTERM) {
    const pid_t pid = pids_[name];
    if (pid <= 0) return -1;
    if (sig) kill(pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    pids_[name] = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string Log(const std::string& module) {
    std::ifstream in(dir_ / (module + ".log"));
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  std::map<std::string, pid_t> pids_;
};

// Runs `f` on the emulator's thread and waits for its answer.
template <typename F>
auto OnLoop(asio::io_context& io, F f) {
  std::promise<decltype(f())> p;
  asio::post(io, [&] { p.set_value(f()); });
  return p.get_future().get();
}

template <typename F>
double MillisUntil(F done, std::chrono::milliseconds limit) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!done() && std::chrono::steady_clock::now() - t0 < limit) std::this_thread::sleep_for(2ms);
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

TEST_F(Daemons, DriveTheCreateEmulatorAndAKilledModuleStopsIt) {
  asio::io_context io;
  auto work = asio::make_work_guard(io);
  testing::CreateEmulator create(io.get_executor(), {(dir_ / "create").string()});
  ASSERT_TRUE(create.Start());
  std::thread loop([&] { io.run(); });
  auto moving = [&] { return OnLoop(io, [&] { return create.moving(); }); };

  const std::string cfg = Config((dir_ / "create").string());
  RawLcm raw;
  raw.Keep("IDOG_SPEECH");
  raw.Keep("IDOG_BASE");
  Daemon("robot", cfg);
  Daemon("laser", cfg);
  Daemon("vision", cfg);
  Daemon("controller", cfg);
  MillisUntil(moving, 5000ms);
  ASSERT_TRUE(moving()) << Log("controller") << Log("robot");
  const auto rx = OnLoop(io, [&] { return create.received(); });
  EXPECT_EQ(rx[0], 128);                // Start
  EXPECT_EQ(rx[1], 131);                // Safe
  std::this_thread::sleep_for(1500ms);  // Guiding down the simulated corridor.
  EXPECT_TRUE(moving());
  // The robot's odometry (from the emulator's distance and angle) carries the simulated
  // camera and laser down the corridor.
  {
    std::vector<double> xs;
    for (const auto& b : Payloads<idog_lcm::base_t>(raw, "IDOG_BASE")) xs.push_back(b.x_m);
    ASSERT_GT(xs.size(), 50u);
    EXPECT_GT(xs.back() - xs.front(), 0.3) << xs.front() << " -> " << xs.back();
  }

  // The controller dies: the robot module stops the base on its own.
  Stop("controller", SIGKILL);
  const double controller_ms = MillisUntil([&] { return !moving(); }, 2000ms);
  EXPECT_FALSE(moving());
  EXPECT_LT(controller_ms, 450);  // The 0.3 s watchdog, its 50 ms check, a sensor frame.
  std::printf("controller killed -> base stopped: %.0f ms\n", controller_ms);
  std::this_thread::sleep_for(200ms);
  EXPECT_NE(Log("robot").find("no drive command for"), std::string::npos) << Log("robot");

  // It comes back: guiding again.
  Daemon("controller", cfg);
  MillisUntil(moving, 5000ms);
  ASSERT_TRUE(moving()) << Log("controller");

  // The vision daemon dies: the controller stops at the camera's deadline and says why.
  std::this_thread::sleep_for(500ms);
  Stop("vision", SIGKILL);
  const double vision_ms = MillisUntil([&] { return !moving(); }, 2000ms);
  EXPECT_FALSE(moving());
  EXPECT_LT(vision_ms, 600);  // 0.5 s after the last vision result.
  std::printf("vision killed -> base stopped: %.0f ms\n", vision_ms);
  std::this_thread::sleep_for(300ms);
  EXPECT_NE(Log("controller").find("no data from the camera: stopped the base"), std::string::npos)
      << Log("controller");
  EXPECT_NE(Log("controller").find("-> fault: the camera stopped working"), std::string::npos)
      << Log("controller");
  // Back: the fault clears (paused, waiting for the user), and the base stays still.
  Daemon("vision", cfg);
  std::this_thread::sleep_for(1500ms);
  EXPECT_NE(Log("controller").find("fault -> paused"), std::string::npos) << Log("controller");
  EXPECT_FALSE(moving());

  for (const char* m : {"controller", "vision", "laser", "robot"}) EXPECT_EQ(Stop(m), 0) << m;
  EXPECT_FALSE(moving());
  // What was said, by whichever module said it.
  std::string said;
  for (const auto& sp : Payloads<idog_lcm::speech_t>(raw, "IDOG_SPEECH")) said += sp.text + "\n";
  EXPECT_NE(said.find("The guide controller is not working. Stopped."), std::string::npos) << said;
  EXPECT_NE(said.find("The guide controller is back."), std::string::npos) << said;
  EXPECT_NE(said.find("The camera is not working. Stopped."), std::string::npos) << said;
  work.reset();
  io.stop();
  loop.join();
}

TEST_F(Daemons, ForgedAndReplayedDriveCommandsNeverMoveTheRobot) {
  asio::io_context io;
  auto work = asio::make_work_guard(io);
  testing::CreateEmulator create(io.get_executor(), {(dir_ / "create").string()});
  ASSERT_TRUE(create.Start());
  std::thread loop([&] { io.run(); });
  long drives_seen = 0;
  bool ever_moved = false;
  auto sample = [&] {
    return OnLoop(io, [&] {
      ever_moved = ever_moved || create.moving();
      return create.drive_commands();
    });
  };
  Daemon("robot", Config((dir_ / "create").string()));
  RawLcm raw;
  MillisUntil([&] { return Log("robot").find("robot base: ready") != std::string::npos; }, 3000ms);
  ASSERT_NE(Log("robot").find("robot base: ready"), std::string::npos) << Log("robot");
  const auto forward = nav::DriveFromCurvature(0.3, 0);
  auto burst = [&](auto publish) {
    for (int i = 0; i < 10; ++i) {
      publish(i);
      std::this_thread::sleep_for(20ms);
      drives_seen = sample();
    }
  };

  // Forged: signed with another key, 10 times.
  burst([&](int i) {
    raw.PublishDrive(TestKey(3), "controller/evil", i, msg::NowMicros(), forward);
  });
  EXPECT_FALSE(ever_moved);
  // A genuine command, kept, to be replayed: it moves the robot (so the rest is meaningful).
  raw.Keep("IDOG_DRIVE");
  std::this_thread::sleep_for(50ms);
  raw.PublishDrive(key_, "controller/test", 100, msg::NowMicros(), forward);
  MillisUntil([&] { return OnLoop(io, [&] { return create.moving(); }); }, 500ms);
  EXPECT_TRUE(OnLoop(io, [&] { return create.moving(); })) << Log("robot");
  // Without more commands the watchdog stops it.
  MillisUntil([&] { return !OnLoop(io, [&] { return create.moving(); }); }, 1000ms);
  ASSERT_FALSE(OnLoop(io, [&] { return create.moving(); }));
  ever_moved = false;
  std::vector<std::uint8_t> genuine;
  for (const auto& [t, bytes] : raw.Kept("IDOG_DRIVE")) genuine = bytes;
  ASSERT_FALSE(genuine.empty());
  // Replayed exactly, once older than the allowed 0.5 s, ten times.
  std::this_thread::sleep_for(400ms);
  burst([&](int) { raw.PublishRaw("IDOG_DRIVE", genuine); });
  // The same sequence number again, freshly stamped and correctly signed (a replay within the
  // age window), and an older sequence number never used (out of order).
  burst([&](int) { raw.PublishDrive(key_, "controller/test", 100, msg::NowMicros(), forward); });
  burst([&](int) { raw.PublishDrive(key_, "controller/test", 50, msg::NowMicros(), forward); });
  EXPECT_FALSE(ever_moved);

  EXPECT_EQ(Stop("robot"), 0);
  const std::string log = Log("robot");
  EXPECT_NE(log.find("dropped a message on IDOG_DRIVE: unauthenticated"), std::string::npos) << log;
  EXPECT_NE(log.find("unauthenticated 10"), std::string::npos) << log;
  EXPECT_NE(log.find("too old 10"), std::string::npos) << log;
  // Ten with the used sequence number, then the older one: out of order once, replayed after.
  EXPECT_NE(log.find("replayed 19"), std::string::npos) << log;
  EXPECT_NE(log.find("out of order 1"), std::string::npos) << log;
  (void)drives_seen;
  work.reset();
  io.stop();
  loop.join();
}

TEST_F(Daemons, RefuseAnUnknownModuleAMissingKeyAndAReplayIntoTheRobot) {
  const std::string cfg = Config("sim");
  Spawn("x", {"daemon", "wheels", "--config", cfg}, "x.log");
  EXPECT_EQ(Stop("x", 0), 2);
  EXPECT_NE(Log("x").find("there is no module \"wheels\"; the modules are: speech, robot"),
            std::string::npos)
      << Log("x");
  Spawn("r", {"daemon", "robot", "--replay", "--config", cfg}, "r.log");
  EXPECT_EQ(Stop("r", 0), 2);
  EXPECT_NE(Log("r").find("never takes a replayed session"), std::string::npos) << Log("r");
  fs::remove(key_path_);
  Spawn("k", {"daemon", "robot", "--config", cfg}, "k.log");
  EXPECT_EQ(Stop("k", 0), 1);
  EXPECT_NE(Log("k").find("cannot join the LCM bus: the key file"), std::string::npos) << Log("k");
}

TEST_F(Daemons, TheSelftestChecksTheKeyAndTheBus) {
  const std::string cfg = Config("sim");
  auto selftest = [&](const std::string& name) {
    const std::string json = (dir_ / (name + ".json")).string();
    Spawn(name,
          {"-c", std::string(IDOG_BINARY) + " selftest --json --config " + cfg + " > " + json},
          name + ".log", "sh");
    const int status = Stop(name, 0);
    std::ifstream in(json);
    std::string line;
    std::getline(in, line);
    return std::make_pair(status, line);
  };
  const auto [ok_status, ok] = selftest("ok");
  EXPECT_EQ(ok_status, 0) << ok << Log("ok");
  EXPECT_NE(ok.find("\"name\":\"lcm\",\"passed\":true"), std::string::npos) << ok;
  ::chmod(key_path_.c_str(), 0644);
  const auto [bad_status, bad] = selftest("bad");
  EXPECT_EQ(bad_status, 1);
  EXPECT_NE(bad.find("\"name\":\"lcm\",\"passed\":false"), std::string::npos) << bad;
  EXPECT_NE(bad.find("may be read by other users"), std::string::npos) << bad;
}

// The drive commands and guide transitions in a session, with their times (microseconds).
struct Session {
  std::vector<std::pair<std::int64_t, nav::DriveCommand>> drives;
  std::vector<std::pair<std::int64_t, std::string>> transitions;  // "guiding -> avoiding"
  std::int64_t first_vision_us = -1;
  void Add(const std::string& channel, std::int64_t t, const std::uint8_t* data, int n) {
    idog_lcm::signed_t s;
    if (s.decode(data, 0, n) != n) return;
    if (channel == "IDOG_VISION" && first_vision_us < 0) first_vision_us = t;
    if (channel == "IDOG_DRIVE") {
      idog_lcm::drive_t d;
      d.decode(s.payload.data(), 0, s.payload_size);
      if (auto m = FromLcm(d)) drives.push_back({t, m->command});
    }
    if (channel == "IDOG_STATUS") {
      idog_lcm::status_t st;
      st.decode(s.payload.data(), 0, s.payload_size);
      if (st.has_transition) transitions.push_back({t, st.from_state + " -> " + st.to_state});
    }
  }
};

TEST_F(Daemons, ASessionRecordedWithLcmLoggerReplaysIntoAControllerWithTheSameCommands) {
  const std::string cfg = Config("sim");
  const std::string file = (dir_ / "session.lcmlog").string();
  Spawn("logger", {"-q", "-f", "--lcm-url", kUrl, file}, "logger.log", "lcm-logger");
  std::this_thread::sleep_for(300ms);
  for (const char* m : {"robot", "laser", "vision", "controller"}) {
    Daemon(m, cfg, {"--duration", "6"});
  }
  for (const char* m : {"robot", "laser", "vision", "controller"}) EXPECT_EQ(Stop(m, 0), 0) << m;
  std::this_thread::sleep_for(200ms);
  Stop("logger", SIGINT);

  Session original;
  lcm_eventlog_t* log = lcm_eventlog_create(file.c_str(), "r");
  ASSERT_NE(log, nullptr);
  while (lcm_eventlog_event_t* e = lcm_eventlog_read_next_event(log)) {
    original.Add(e->channel, e->timestamp, static_cast<const std::uint8_t*>(e->data), e->datalen);
    lcm_eventlog_free_event(e);
  }
  lcm_eventlog_destroy(log);
  ASSERT_GT(original.drives.size(), 50u);
  ASSERT_FALSE(original.transitions.empty());

  // Replay the controller's inputs only into a new controller, and keep what it says.
  RawLcm raw;
  for (const char* c : {"IDOG_DRIVE", "IDOG_STATUS", "IDOG_VISION"}) raw.Keep(c);
  Daemon("controller", cfg, {"--replay"});
  std::this_thread::sleep_for(500ms);
  Spawn("player", {"-e", "IDOG_(VISION|OBSTACLES|BASE|USER)", "-l", kUrl, file}, "player.log",
        "lcm-logplayer");
  EXPECT_EQ(Stop("player", 0), 0);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(Stop("controller"), 0);
  EXPECT_NE(Log("controller").find("replay"), std::string::npos);
  Session replayed;
  for (const char* c : {"IDOG_DRIVE", "IDOG_STATUS", "IDOG_VISION"}) {
    for (const auto& [t, bytes] : raw.Kept(c))
      replayed.Add(c, t, bytes.data(), static_cast<int>(bytes.size()));
  }
  ASSERT_GT(replayed.drives.size(), 50u) << Log("controller");
  ASSERT_GE(replayed.first_vision_us, 0);

  // The same transitions in the same order while the recording lasts (after it, the replayed
  // controller rightly finds its inputs gone and stops with a fault).
  const std::int64_t shift = original.first_vision_us - replayed.first_vision_us;
  const std::int64_t recorded_end = original.drives.back().first;
  std::vector<std::string> a, b;
  for (const auto& [t, x] : original.transitions) a.push_back(x);
  for (const auto& [t, x] : replayed.transitions)
    if (t + shift <= recorded_end) b.push_back(x);
  EXPECT_EQ(a, b);

  // The same commands: each original command during guiding against the replayed one nearest
  // in time (the two sessions aligned on their first vision result). The controller's 10 Hz
  // period starts at a different phase in the replay, so a command may see the previous or next
  // scan; the body motion they ask for must agree closely.
  int compared = 0, same = 0, exactly = 0;
  double worst_forward = 0, worst_yaw = 0;
  std::vector<double> yaw_diffs;
  const std::int64_t start = original.drives.front().first + 1'000'000,
                     end = original.drives.back().first - 300'000;
  for (const auto& [t, c] : original.drives) {
    if (t < start || t > end) continue;
    const auto nearest = std::min_element(
        replayed.drives.begin(), replayed.drives.end(), [&, t = t](const auto& x, const auto& y) {
          return std::llabs(x.first + shift - t) < std::llabs(y.first + shift - t);
        });
    const nav::BodyVelocity o = nav::ToBodyVelocity(c), r = nav::ToBodyVelocity(nearest->second);
    const double df = std::abs(o.forward_mps - r.forward_mps),
                 dy = std::abs(o.yaw_rate_rps - r.yaw_rate_rps);
    worst_forward = std::max(worst_forward, df);
    worst_yaw = std::max(worst_yaw, dy);
    ++compared;
    if (df <= 0.03 && dy <= 0.05) ++same;
    if (c == nearest->second) ++exactly;
  }
  std::printf(
      "replay: %d commands compared, %d agree (%.1f %%), %d identical; worst difference "
      "%.3f m/s, %.3f rad/s\n",
      compared, same, 100.0 * same / std::max(compared, 1), exactly, worst_forward, worst_yaw);
  EXPECT_GT(compared, 30);
  EXPECT_GE(same, compared * 95 / 100);
}

}  // namespace
}  // namespace idog::app::lcmbus
