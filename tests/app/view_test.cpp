// The live view (issue 16) from the outside: a WebSocket client (Boost.Beast) against the view
// module on a real loopback socket, the bus behind it. What a viewer may and may not do, and
// that bad input is refused, counted and never moves the robot.
#include <utility>

#include <chrono>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>

#include <sys/stat.h>

#include <gtest/gtest.h>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "app/bus/bus.hpp"
#include "app/commands/selftest.hpp"
#include "app/lcm/auth.hpp"
#include "app/tunables.hpp"
#include "app/view/view_module.hpp"
#include "app/view/view_server.hpp"
#include "tests/app/view_client.hpp"

namespace idog::app {
namespace {

using test::Get;
using test::RunUntil;
using test::Viewer;

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using nlohmann::json;
using namespace std::chrono_literals;

class LiveView : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("idog_view_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    token_file_ = (dir_ / "token").string();
    std::filesystem::remove(token_file_);
    ASSERT_TRUE(lcmbus::WriteNewKey(token_file_).ok());
    std::ifstream in(token_file_);
    std::getline(in, token_);
    config_.view.listen = "127.0.0.1:0";
    config_.view.token_file = token_file_;
    bus_.Subscribe<msg::User>([this](const msg::User& u) { users_.push_back(u); });
    bus_.Subscribe<msg::Tune>([this](const msg::Tune& t) { tunes_.push_back(t); });
    bus_.Subscribe<msg::Speech>(
        [this](const msg::Speech& s) { said_.push_back(s.announcement.text); });
    bus_.Subscribe<msg::Event>([this](const msg::Event& e) { log_ += e.text + "\n"; });
    view_ = std::make_unique<ViewModule>(context_);
    ASSERT_TRUE(view_->Start().ok());
    port_ = view_->port();
    ASSERT_NE(port_, 0) << log_;
  }
  void TearDown() override {
    view_->Stop();
    std::filesystem::remove_all(dir_);
  }
  std::unique_ptr<Viewer> Connect(const std::string& origin = "") {
    auto v = std::make_unique<Viewer>(io_, port_, origin);
    v->Connect();
    EXPECT_TRUE(RunUntil(io_, [&] { return v->Find("hello") || v->failed; })) << log_;
    return v;
  }
  bool WaitReply(Viewer& v, int id) {
    return RunUntil(io_, [&] { return v.Reply(id) != nullptr || v.closed; });
  }
  int Count(access::UserAction a) const {
    int n = 0;
    for (const msg::User& u : users_) n += u.kind == msg::User::Kind::kAction && u.action == a;
    return n;
  }

  asio::io_context io_;
  Bus bus_{io_.get_executor()};
  Config config_;
  ModuleContext context_{io_, bus_, config_};
  std::unique_ptr<ViewModule> view_;
  unsigned short port_ = 0;
  std::filesystem::path dir_;
  std::string token_file_, token_, log_;
  std::vector<msg::User> users_;
  std::vector<msg::Tune> tunes_;
  std::vector<std::string> said_;
};

TEST_F(LiveView, TheStateArrivesAndAChangeAtOnce) {
  auto v = Connect();
  ASSERT_TRUE(v->open) << v->error.message();
  const json* hello = v->Find("hello");
  ASSERT_NE(hello, nullptr);
  EXPECT_EQ((*hello)["state"], "unknown");
  EXPECT_EQ((*hello)["tunables"].size(), Tunables().size());
  EXPECT_TRUE((*hello)["token_configured"].get<bool>());

  msg::Status s;
  s.state = nav::GuideState::kGuiding;
  s.transition = nav::GuideTransition{
      {}, nav::GuideState::kIdle, nav::GuideState::kGuiding, nav::GuideReason::kUserStart};
  s.speed_mps = 0.3;
  const std::size_t before = v->texts.size();
  const auto t0 = std::chrono::steady_clock::now();
  bus_.Publish(s);
  ASSERT_TRUE(RunUntil(io_, [&] {
    const json* st = v->Find("state", before);
    return st && (*st)["state"] == "guiding";
  }));
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(ms, 150) << "a state change waits for no tick";  // The tick is 200 ms.
  const json* change = v->Find("change", before);
  ASSERT_NE(change, nullptr);
  EXPECT_EQ((*change)["to"], "guiding");
  // And the periodic state and scan keep coming.
  const std::size_t n = v->texts.size();
  ASSERT_TRUE(RunUntil(
      io_, [&] { return v->Find("scan", n) != nullptr; }, 1000ms));
}

TEST_F(LiveView, AStopWithoutTheTokenStopsAndIsSaid) {
  auto v = Connect();
  v->Send({{"type", "command"}, {"command", "stop"}, {"id", 1}});
  ASSERT_TRUE(WaitReply(*v, 1));
  EXPECT_TRUE((*v->Reply(1))["ok"].get<bool>()) << v->Reply(1)->dump();
  ASSERT_EQ(Count(access::UserAction::kStop), 1);
  EXPECT_EQ(users_.back().source, "web page");
  ASSERT_TRUE(RunUntil(
      io_, [&] { return !said_.empty(); }, 1500ms));
  EXPECT_EQ(said_.back(), "Stopped from the web page.");
  EXPECT_NE(log_.find(": stop"), std::string::npos) << log_;
  // A flood of stops stops every time (a stop is always safe) but is said once.
  for (int i = 2; i < 12; ++i) v->Send({{"type", "command"}, {"command", "stop"}, {"id", i}});
  ASSERT_TRUE(WaitReply(*v, 11));
  RunUntil(
      io_, [] { return false; }, 600ms);
  EXPECT_EQ(Count(access::UserAction::kStop), 11);
  EXPECT_EQ(said_.size(), 1u);
}

TEST_F(LiveView, StartSpeedAndTuningNeedTheToken) {
  auto v = Connect();
  v->Send({{"type", "command"}, {"command", "start"}, {"id", 1}});
  v->Send({{"type", "command"}, {"command", "faster"}, {"id", 2}});
  v->Send({{"type", "tune"}, {"name", "control.kp"}, {"value", 2.0}, {"id", 3}});
  ASSERT_TRUE(WaitReply(*v, 3));
  for (int id : {1, 2, 3}) {
    EXPECT_FALSE((*v->Reply(id))["ok"].get<bool>());
    EXPECT_NE((*v->Reply(id))["error"].get<std::string>().find("token"), std::string::npos);
  }
  EXPECT_EQ(Count(access::UserAction::kStart), 0);
  EXPECT_EQ(Count(access::UserAction::kFaster), 0);
  EXPECT_TRUE(tunes_.empty());
  EXPECT_NE(log_.find("start refused: it needs the token"), std::string::npos) << log_;

  v->Send({{"type", "auth"}, {"token", token_}, {"id", 4}});
  v->Send({{"type", "command"}, {"command", "start"}, {"id", 5}});
  v->Send({{"type", "tune"}, {"name", "control.kp"}, {"value", 2.0}, {"id", 6}});
  v->Send({{"type", "tune"}, {"name", "control.kp"}, {"value", 101}, {"id", 7}});
  v->Send({{"type", "tune"}, {"name", "safety.threshold_points"}, {"value", 2.5}, {"id", 8}});
  v->Send({{"type", "tune"}, {"name", "lidar.port"}, {"value", 1}, {"id", 9}});
  ASSERT_TRUE(WaitReply(*v, 9));
  for (int id : {4, 5, 6}) EXPECT_TRUE((*v->Reply(id))["ok"].get<bool>()) << v->Reply(id)->dump();
  for (int id : {7, 8, 9}) EXPECT_FALSE((*v->Reply(id))["ok"].get<bool>()) << v->Reply(id)->dump();
  EXPECT_EQ(Count(access::UserAction::kStart), 1);
  ASSERT_EQ(tunes_.size(), 1u);
  EXPECT_EQ(tunes_[0].name, "control.kp");
  EXPECT_EQ(tunes_[0].value, 2.0);
  // A new viewer is told the value now in force.
  auto w = Connect();
  for (const json& t : (*w->Find("hello"))["tunables"])
    if (t["name"] == "control.kp") {
      EXPECT_EQ(t["value"].get<double>(), 2.0);
    }
}

TEST_F(LiveView, WrongTokensAreCountedAndTheThirdCloses) {
  auto v = Connect();
  std::string wrong = token_;
  wrong[0] = wrong[0] == 'a' ? 'b' : 'a';
  for (int id = 1; id <= 2; ++id) v->Send({{"type", "auth"}, {"token", wrong}, {"id", id}});
  ASSERT_TRUE(WaitReply(*v, 2));
  EXPECT_FALSE((*v->Reply(2))["ok"].get<bool>());
  v->Send({{"type", "auth"}, {"token", ""}, {"id", 3}});
  ASSERT_TRUE(RunUntil(io_, [&] { return v->closed; }));
  v->Send({{"type", "command"}, {"command", "start"}});
  RunUntil(
      io_, [] { return false; }, 200ms);
  EXPECT_EQ(Count(access::UserAction::kStart), 0);
  EXPECT_NE(log_.find("3 wrong tokens: closed"), std::string::npos) << log_;
}

TEST_F(LiveView, GarbageIsRefusedAndTooMuchOfItCloses) {
  auto v = Connect();
  const std::vector<std::string> garbage = {
      "not json",
      "[1,2,3]",
      "{\"type\": 7}",
      "{\"type\":\"command\"}",
      "{\"type\":\"command\",\"command\":\"fly\"}",
      "{\"type\":\"tune\",\"name\":\"control.kp\",\"value\":\"2\"}",
      "{\"type\":\"command\",\"command\":\"stop\",\"id\":\"x\"}",
  };
  for (const auto& g : garbage) v->SendRaw(g);
  v->SendRaw("binary is not a message", true);
  v->Send({{"type", "pictures"}, {"on", true}, {"id", 1}});
  ASSERT_TRUE(WaitReply(*v, 1));
  EXPECT_FALSE(v->closed);
  int refused = 0;
  for (const json& t : v->texts) refused += t.value("type", "") == "reply" && !t["ok"].get<bool>();
  EXPECT_EQ(refused, static_cast<int>(garbage.size()) + 1);  // And the binary one.
  EXPECT_NE(log_.find("sent a malformed message: not a JSON object"), std::string::npos) << log_;
  EXPECT_TRUE(users_.empty());
  for (int i = 0; i < 5; ++i) v->SendRaw("}{");
  ASSERT_TRUE(RunUntil(io_, [&] { return v->closed; }));
  EXPECT_TRUE(users_.empty());
  // Text that is not UTF-8 breaks the WebSocket protocol (RFC 6455 8.1): closed, nothing done.
  auto u = Connect();
  u->SendRaw(std::string("{\"type\":\"command\",\"command\":\"stop\xff\"}"));
  ASSERT_TRUE(RunUntil(io_, [&] { return u->closed; }));
  EXPECT_TRUE(users_.empty());
}

TEST_F(LiveView, AnOversizedMessageClosesTheViewerOnly) {
  auto v = Connect();
  auto other = Connect();
  v->SendRaw(std::string(5000, ' ') + "{\"type\":\"command\",\"command\":\"stop\"}");
  // Beast sends its close frame before the server's read completes with the error, so the
  // viewer may see the close before the server's line reaches the bus: wait for both.
  ASSERT_TRUE(RunUntil(io_, [&] {
    return v->closed && log_.find("over 4096 bytes: closed") != std::string::npos;
  })) << log_;
  EXPECT_TRUE(users_.empty());
  other->Send({{"type", "command"}, {"command", "stop"}, {"id", 1}});
  ASSERT_TRUE(WaitReply(*other, 1));
  EXPECT_EQ(Count(access::UserAction::kStop), 1);
}

TEST_F(LiveView, AnotherSitesPageAndAnotherHostNameAreRefused) {
  Viewer evil(io_, port_, "http://evil.example");
  evil.Connect();
  ASSERT_TRUE(RunUntil(io_, [&] { return evil.failed || evil.open; }));
  EXPECT_TRUE(evil.failed);
  EXPECT_EQ(evil.response_.result_int(), 403u);
  Viewer own(io_, port_, "http://127.0.0.1:" + std::to_string(port_));
  own.Connect();
  ASSERT_TRUE(RunUntil(io_, [&] { return own.failed || own.Find("hello"); }));
  EXPECT_TRUE(own.open);
  // DNS rebinding: a name of another site's that points here.
  Viewer rebound(io_, port_, "http://evil.example:" + std::to_string(port_),
                 "evil.example:" + std::to_string(port_));
  rebound.Connect();
  ASSERT_TRUE(RunUntil(io_, [&] { return rebound.failed || rebound.open; }));
  EXPECT_TRUE(rebound.failed);
  EXPECT_EQ(Get(io_, port_, "/", "evil.example:" + std::to_string(port_)).first, 421);
  const auto page = Get(io_, port_, "/");
  EXPECT_EQ(page.first, 200);
  EXPECT_NE(page.second.find("<title>iDog live view</title>"), std::string::npos);
  EXPECT_EQ(Get(io_, port_, "/app.js").first, 200);
  EXPECT_EQ(Get(io_, port_, "/style.css").first, 200);
  EXPECT_EQ(Get(io_, port_, "/../etc/passwd").first, 404);
  EXPECT_EQ(Get(io_, port_, "/state.json").first, 200);
  EXPECT_TRUE(users_.empty());
}

TEST_F(LiveView, AFloodOfCommandsIsRateLimitedThenClosed) {
  auto v = Connect();
  v->Send({{"type", "auth"}, {"token", token_}, {"id", 1}});
  ASSERT_TRUE(WaitReply(*v, 1));
  for (int id = 2; id < 32; ++id) v->Send({{"type", "command"}, {"command", "faster"}, {"id", id}});
  ASSERT_TRUE(WaitReply(*v, 31));
  int limited = 0;
  for (int id = 2; id < 32; ++id) {
    const json* r = v->Reply(id);
    ASSERT_NE(r, nullptr);
    limited += !(*r)["ok"].get<bool>() &&
               (*r)["error"].get<std::string>().find("too many") != std::string::npos;
  }
  EXPECT_GE(limited, 18);  // A burst of 10, then 5 a second.
  EXPECT_LE(Count(access::UserAction::kFaster), 12);
  EXPECT_NE(log_.find("commands over 5 a second refused"), std::string::npos) << log_;
  for (int i = 0; i < 60; ++i) v->Send({{"type", "pictures"}, {"on", false}});
  ASSERT_TRUE(RunUntil(io_, [&] { return v->closed; }));
  EXPECT_NE(log_.find("messages in a second: closed"), std::string::npos) << log_;
}

// A viewer past the limits is never turned away (a Stop may be what it brings): the oldest
// viewer of the same computer gives way, with a reason its page can show.
TEST_F(LiveView, ANewViewerPastTheLimitTakesTheOldestPlace) {
  std::vector<std::unique_ptr<Viewer>> viewers;
  const std::size_t per_address = view::ServerOptions{}.max_viewers_per_address;
  for (std::size_t i = 0; i < per_address; ++i) {
    viewers.push_back(Connect());
    ASSERT_TRUE(viewers.back()->open);
  }
  for (int later = 0; later < 3; ++later) {
    viewers.push_back(Connect());
    ASSERT_TRUE(viewers.back()->open) << later;
    ASSERT_TRUE(RunUntil(io_, [&] { return viewers[static_cast<std::size_t>(later)]->closed; }))
        << later;
  }
  EXPECT_NE(log_.find("the oldest, to make room for a new viewer"), std::string::npos) << log_;
  viewers.erase(viewers.begin(), viewers.begin() + 3);
  // Every one of them sees the same state.
  msg::Status s;
  s.state = nav::GuideState::kPaused;
  s.transition = nav::GuideTransition{
      {}, nav::GuideState::kGuiding, nav::GuideState::kPaused, nav::GuideReason::kUserStop};
  bus_.Publish(s);
  for (auto& v : viewers)
    EXPECT_TRUE(RunUntil(io_, [&] {
      const json* c = v->Find("change");
      return c && (*c)["to"] == "paused";
    }));
}

// 40 sockets opened and left idle (as keep-alive connections are), from this computer, then a
// Stop from a new viewer: it gets a socket and the robot stops. Idle sockets are closed after
// idle_s. (Before: the 32-socket cap closed every new connection, the Stop's included.)
TEST_F(LiveView, FortyIdleSocketsNeverKeepAStopOut) {
  std::vector<std::unique_ptr<tcp::socket>> idle;
  for (int i = 0; i < 40; ++i) {
    auto sock = std::make_unique<tcp::socket>(io_);
    boost::system::error_code ec;
    sock->connect({asio::ip::make_address("127.0.0.1"), port_}, ec);
    ASSERT_FALSE(ec);
    idle.push_back(std::move(sock));
    RunUntil(io_, [] { return false; }, 5ms);
  }
  auto v = Connect();
  ASSERT_TRUE(v->open) << log_;
  v->Send({{"type", "command"}, {"command", "stop"}, {"id", 1}});
  ASSERT_TRUE(WaitReply(*v, 1));
  EXPECT_TRUE((*v->Reply(1))["ok"].get<bool>());
  EXPECT_EQ(Count(access::UserAction::kStop), 1);
  // The log says what it closed, but not forty times.
  EXPECT_NE(log_.find("to make room for another"), std::string::npos) << log_;
  EXPECT_LT(std::count(log_.begin(), log_.end(), '\n'), 30) << log_;
}

// Listening on every address, a name that is not the machine's nor the caregiver's is refused
// for the page, /state.json and the WebSocket alike (DNS rebinding: attacker.example pointed at
// the robot, its page's Origin matching its Host).
TEST(ViewServer, OnEveryAddressAnotherSitesNameIsRefused) {
  for (const char* any : {"0.0.0.0", "::"}) {
    asio::io_context io;
    view::ServerOptions o;
    o.address = any;
    o.port = 0;
    o.hosts = {"idog.example"};
    view::ViewServer server(io, o, [] { return 0.0; });
    server.set_hello([] { return std::string("{\"type\":\"hello\"}"); });
    ASSERT_TRUE(server.Start().ok()) << any;
    const unsigned short port = server.port();
    const std::string p = ":" + std::to_string(port);
    EXPECT_EQ(Get(io, port, "/", "attacker.example" + p).first, 421) << any;
    EXPECT_EQ(Get(io, port, "/state.json", "attacker.example" + p).first, 421) << any;
    Viewer rebound(io, port, "http://attacker.example" + p, "attacker.example" + p);
    rebound.Connect();
    ASSERT_TRUE(RunUntil(io, [&] { return rebound.failed || rebound.open; }));
    EXPECT_TRUE(rebound.failed) << any;
    EXPECT_EQ(rebound.response_.result_int(), 421u) << any;
    // The loopback names, the machine's own name and the caregiver's name are this robot.
    EXPECT_EQ(Get(io, port, "/state.json", "localhost" + p).first, 200) << any;
    EXPECT_EQ(Get(io, port, "/state.json", "idog.example" + p).first, 200) << any;
    char host[256] = {};
    ASSERT_EQ(gethostname(host, sizeof host - 1), 0);
    EXPECT_EQ(Get(io, port, "/state.json", std::string(host) + p).first, 200) << any << host;
    server.Stop();
  }
}

// Seven viewers sending 45 stops a second between them for two seconds: every stop taken, the
// log bounded across all of them.
TEST_F(LiveView, StopsFromManyViewersAreAllTakenAndTheLogStaysShort) {
  std::vector<std::unique_ptr<Viewer>> viewers;
  for (int i = 0; i < 4; ++i) viewers.push_back(Connect());
  const std::size_t lines_before = std::count(log_.begin(), log_.end(), '\n');
  int id = 1;
  for (int tick = 0; tick < 90; ++tick) {
    viewers[static_cast<std::size_t>(tick % 4)]->Send(
        {{"type", "command"}, {"command", "stop"}, {"id", id++}});
    RunUntil(io_, [] { return false; }, 22ms);
  }
  RunUntil(io_, [&] { return Count(access::UserAction::kStop) == 90; }, 2000ms);
  EXPECT_EQ(Count(access::UserAction::kStop), 90);
  const std::size_t lines = std::count(log_.begin(), log_.end(), '\n') - lines_before;
  EXPECT_LT(lines, 40u) << log_;
  std::printf("90 stops in 2 s from 4 viewers: %zu log lines\n", lines);
}

TEST(ViewServer, AViewerThatStopsReadingIsDroppedAndTheOthersGoOn) {
  asio::io_context io;
  view::ServerOptions o;
  o.port = 0;
  o.max_queued_bytes = 256 * 1024;
  view::ViewServer server(io, o, [] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  });
  std::string log;
  server.set_log([&](const std::string& l) { log += l + "\n"; });
  server.set_hello([] { return std::string("{\"type\":\"hello\"}"); });
  ASSERT_TRUE(server.Start().ok());
  Viewer slow(io, server.port()), good(io, server.port());
  slow.Connect();
  good.Connect();
  ASSERT_TRUE(RunUntil(io, [&] { return slow.Find("hello") && good.Find("hello"); }));
  slow.StopReading();
  const std::string big = "{\"type\":\"state\",\"pad\":\"" + std::string(64 * 1024, 'x') + "\"}";
  // Far more than the kernel's socket buffers hold: the slow viewer's queue must overflow.
  // Each message is sent when the reading viewer has had the last one: it keeps up, the other
  // does not.
  for (int i = 0; i < 2000 && server.counters().dropped_slow == 0; ++i) {
    const std::size_t had_before = good.texts.size();
    server.Broadcast(big);
    ASSERT_TRUE(RunUntil(io, [&] { return good.texts.size() > had_before; })) << i;
  }
  EXPECT_EQ(server.counters().dropped_slow, 1);
  EXPECT_NE(log.find("stopped reading: dropped"), std::string::npos) << log;
  EXPECT_EQ(server.viewers(), 1u);
  const std::size_t had = good.texts.size();
  server.Broadcast("{\"type\":\"state\",\"last\":true}");
  ASSERT_TRUE(RunUntil(
      io, [&] { return !good.texts.empty() && good.texts.back().value("last", false); }, 10000ms));
  EXPECT_GT(good.texts.size(), had);
  EXPECT_FALSE(good.closed);
}

// A viewer's "id" is echoed in the reply: a whole number that fits 64 signed bits, or refused
// (18446744073709551615 came back as -1).
TEST(ViewProtocol, AnIdPastSixtyFourSignedBitsIsRefusedNotWrapped) {
  const auto ok = view::ParseViewerMessage(R"({"type":"command","command":"stop","id":9223372036854775807})");
  ASSERT_EQ(ok.kind, view::ViewerMessage::Kind::kRequest);
  EXPECT_EQ(*ok.id, INT64_MAX);
  const auto neg = view::ParseViewerMessage(R"({"type":"command","command":"stop","id":-3})");
  EXPECT_EQ(*neg.id, -3);
  for (const char* bad : {R"({"type":"command","command":"stop","id":18446744073709551615})",
                          R"({"type":"command","command":"stop","id":9223372036854775808})",
                          R"({"type":"command","command":"stop","id":1.5})"}) {
    const auto m = view::ParseViewerMessage(bad);
    EXPECT_EQ(m.kind, view::ViewerMessage::Kind::kBad) << bad;
    EXPECT_EQ(m.error, "\"id\" must be a whole number") << bad;
  }
}

TEST(ViewServer, HostAndOriginRules) {
  const auto loopback = view::AllowedHostNames("127.0.0.1", {"idog-robot"}, {});
  EXPECT_TRUE(view::HostAllowed("127.0.0.1:8080", loopback, 8080));
  EXPECT_TRUE(view::HostAllowed("LocalHost:8080", loopback, 8080));
  EXPECT_TRUE(view::HostAllowed("[::1]:8080", loopback, 8080));
  EXPECT_FALSE(view::HostAllowed("idog-robot:8080", loopback, 8080));  // Only for 0.0.0.0 and ::.
  EXPECT_FALSE(view::HostAllowed("localhost:8081", loopback, 8080));
  EXPECT_FALSE(view::HostAllowed("localhost", loopback, 8080));
  EXPECT_FALSE(view::HostAllowed("evil.example:8080", loopback, 8080));
  EXPECT_FALSE(view::HostAllowed("", loopback, 8080));
  // Listening on every address: the machine's own names and the caregiver's, nothing else
  // (DNS rebinding: a page of attacker.example with that name pointed at the robot).
  for (const char* any : {"0.0.0.0", "::"}) {
    const auto names =
        view::AllowedHostNames(any, {"idog-robot", "192.168.1.7", "fe80::1"}, {"Idog.local"});
    EXPECT_TRUE(view::HostAllowed("idog-robot:8080", names, 8080)) << any;
    EXPECT_TRUE(view::HostAllowed("192.168.1.7:8080", names, 8080)) << any;
    EXPECT_TRUE(view::HostAllowed("[fe80::1]:8080", names, 8080)) << any;
    EXPECT_TRUE(view::HostAllowed("idog.local:8080", names, 8080)) << any;
    EXPECT_FALSE(view::HostAllowed("attacker.example:8080", names, 8080)) << any;
    EXPECT_FALSE(view::HostAllowed("a b:8080", names, 8080)) << any;
  }
  const auto one = view::AllowedHostNames("192.168.1.7", {"idog-robot"}, {});
  EXPECT_TRUE(view::HostAllowed("192.168.1.7:8080", one, 8080));
  EXPECT_FALSE(view::HostAllowed("192.168.1.8:8080", one, 8080));
  EXPECT_TRUE(view::HostAllowed("192.168.1.7", one, 80));
  // The one reader of [view] listen.
  EXPECT_EQ(view::ParseListen("127.0.0.1:8080")->host, "127.0.0.1");
  EXPECT_EQ(view::ParseListen("[::]:8080")->host, "::");
  EXPECT_EQ(view::ParseListen("[::]:8080")->port, 8080);
  EXPECT_FALSE(view::ParseListen(":::8080"));
  EXPECT_FALSE(view::ParseListen("::1:8080"));
  EXPECT_FALSE(view::ParseListen("[127.0.0.1]:8080"));
  EXPECT_FALSE(view::ParseListen("localhost:8080"));
  EXPECT_FALSE(view::ParseListen("127.0.0.1:65536"));
  EXPECT_FALSE(view::ParseListen("127.0.0.1"));
  EXPECT_TRUE(view::OriginAllowed("", "127.0.0.1:8080"));
  EXPECT_TRUE(view::OriginAllowed("http://127.0.0.1:8080", "127.0.0.1:8080"));
  EXPECT_FALSE(view::OriginAllowed("http://127.0.0.1:8080.evil", "127.0.0.1:8080"));
  EXPECT_FALSE(view::OriginAllowed("null", "127.0.0.1:8080"));
}

TEST(ViewSelftest, ChecksThePortThePageAndTheToken) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("idog_view_selftest_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string token = (dir / "view.token").string();
  std::filesystem::remove(token);
  ASSERT_TRUE(lcmbus::WriteNewKey(token).ok());
  Config c;
  c.view.listen = "127.0.0.1:0";
  c.view.token_file = token;
  std::string detail;
  EXPECT_TRUE(SelftestView(c, detail)) << detail;
  EXPECT_NE(detail.find("serves its page"), std::string::npos) << detail;
  EXPECT_NE(detail.find("is private"), std::string::npos) << detail;
  // A port another program holds.
  asio::io_context io;
  tcp::acceptor holder(io, {asio::ip::make_address("127.0.0.1"), 0});
  c.view.listen = "127.0.0.1:" + std::to_string(holder.local_endpoint().port());
  EXPECT_FALSE(SelftestView(c, detail));
  EXPECT_NE(detail.find("is idog already running?"), std::string::npos) << detail;
  // A token file anyone may read.
  c.view.listen = "127.0.0.1:0";
  ::chmod(token.c_str(), 0644);
  EXPECT_FALSE(SelftestView(c, detail));
  EXPECT_NE(detail.find("may be read by other users"), std::string::npos) << detail;
  std::filesystem::remove_all(dir);
}

TEST(ViewConfig, ListenMustBeAnAddressAndAPort) {
  const auto good = ParseConfig("[view]\nlisten = \"127.0.0.1:0\"\n", "t.toml");
  ASSERT_TRUE(good.config) << (good.errors.empty() ? "" : good.errors[0]);
  for (const char* bad : {"localhost:8080", "127.0.0.1", "127.0.0.1:99999", ":8080", "x:y"}) {
    const auto load = ParseConfig(std::string("[view]\nlisten = \"") + bad + "\"\n", "t.toml");
    EXPECT_FALSE(load.config) << bad;
    ASSERT_FALSE(load.errors.empty());
    EXPECT_NE(load.errors[0].find("view.listen"), std::string::npos) << load.errors[0];
  }
  const auto off = ParseConfig("[view]\nlisten = \"\"\n", "t.toml");
  EXPECT_TRUE(off.config);
}

TEST(ViewConfig, TheTunablesRangesAreTheConfigsRanges) {
  for (const Tunable& t : Tunables()) {
    const auto at_max = ParseConfig("[" + t.section + "]\n" + TunableLine(t, t.max) + "\n", "t");
    EXPECT_TRUE(at_max.config) << t.name() << ": "
                               << (at_max.errors.empty() ? "" : at_max.errors[0]);
    const double over = t.max + (t.integer ? 1 : 0.001 * (t.max - t.min) + 1e-6);
    const auto beyond = ParseConfig("[" + t.section + "]\n" + TunableLine(t, over) + "\n", "t");
    EXPECT_FALSE(beyond.config) << t.name();
    EXPECT_FALSE(TunableRefusal(t, over).empty()) << t.name();
    EXPECT_TRUE(TunableRefusal(t, t.min).empty()) << t.name();
  }
}

}  // namespace
}  // namespace idog::app
