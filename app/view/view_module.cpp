// The live view as a module (issue 16): it reads the bus like any module, keeps what a person
// watching needs (state, speeds, battery, the scan, the streams' health, what was said, the
// last state changes), and serves it to the page (app/view/view_server.hpp). What the page asks
// goes on the bus as the handle's commands do (msg::User, msg::Tune), through the controller
// and its supervisor like every other command; it is logged and said. The view never holds up
// the loop: it only queues, and a viewer that stops reading is dropped.
#include <cmath>
#include <cstdio>
#include <deque>

#include <sodium.h>
#include <nlohmann/json.hpp>

#include "accessibility/guide_voice.hpp"
#include "app/lcm/auth.hpp"
#include "app/tunables.hpp"
#include "app/view/view_module.hpp"
#include "app/view/view_server.hpp"
#include "nav_core/safety/safety_envelope.hpp"

namespace idog::app {
namespace {

using nlohmann::json;

constexpr double kStateEvery_s = 0.2;  // State and scan to the viewers, 5 times a second.
constexpr std::size_t kKeepSpeech = 40, kKeepChanges = 20, kKeepLog = 40;

// To a step of 10^-k, printed short: 0.35, not 0.35000000000000003.
double Round(double v, double step) {
  const double per_unit = std::round(1.0 / step);
  return std::round(v * per_unit) / per_unit;
}

std::string ToHex(const lcmbus::Key& key) {
  std::string hex(key.size() * 2 + 1, '\0');
  sodium_bin2hex(hex.data(), hex.size(), key.data(), key.size());
  hex.pop_back();  // The terminating NUL.
  return hex;
}

// One stream's health: when it was last heard, how often it came back after a silence.
struct StreamHealth {
  const char* name;
  double stale_after_s;
  std::optional<double> last_s;
  bool stale = true;
  long returns = 0;  // Came back after going stale (a restarted module, a reconnected device).
  long messages = 0;
  void Heard(double now) {
    if (last_s && stale) ++returns;
    last_s = now;
    stale = false;
    ++messages;
  }
  json ToJson(double now) {
    if (last_s && now - *last_s > stale_after_s) stale = true;
    json j = {
        {"name", name}, {"stale", stale || !last_s}, {"returns", returns}, {"messages", messages}};
    if (last_s) j["age_s"] = Round(now - *last_s, 0.01);
    return j;
  }
};

}  // namespace

struct ViewModule::State {
  explicit State(ModuleContext& c) : ticker(c.io), announce(c.io) {}
  std::unique_ptr<view::ViewServer> server;
  Timer ticker, announce;
  msg::Status status;
  msg::Base base;
  msg::Vision vision;
  msg::Handle handle;
  std::optional<msg::Drive> drive;
  std::vector<cv::Point2d> points;
  bool status_seen = false, base_seen = false, vision_seen = false;
  std::array<StreamHealth, 4> streams{{{"camera", 0.5, {}, true, 0, 0},
                                       {"laser", 0.3, {}, true, 0, 0},
                                       {"base", 0.5, {}, true, 0, 0},
                                       {"handle", 1.0, {}, true, 0, 0}}};
  std::deque<json> speech, changes, log;
  nav::ControlOptions tuned;  // The settings as the page has set them (the config's at first).
  double last_picture_wish_s = -1e9;
  double last_stop_said_s = -1e9;
  std::optional<access::MessageId> to_say;
  std::string address;
};

ViewModule::ViewModule(ModuleContext& context)
    : Module(context), s_(std::make_unique<State>(context)), messages_(Catalogue(context.config)) {}

ViewModule::~ViewModule() { Stop(); }

unsigned short ViewModule::port() const { return s_->server ? s_->server->port() : 0; }

Status ViewModule::Start() {
  const ViewConfig& vc = ctx_.config.view;
  if (vc.listen.empty()) {
    ctx_.Log("view", "live view: off ([view] listen is empty)");
    return Status::Ok();
  }
  std::string host;
  int port = 0;
  if (!vc.Parse(host, port)) return Status::Error("[view] listen is not ADDRESS:PORT");
  view::ServerOptions o;
  o.address = host;
  o.port = static_cast<unsigned short>(port);
  o.max_viewers = static_cast<std::size_t>(vc.max_viewers);
  o.hosts = vc.hosts;
  if (!vc.token_file.empty()) {
    std::string error;
    const auto key = lcmbus::LoadKey(vc.token_file, &error);
    // A token file that cannot be used is the caregiver's to fix; the view still offers Stop.
    if (!key) {
      ctx_.Warn("view", "live view: " + error + "; only Stop works from the page");
    } else {
      o.token = ToHex(*key);
    }
  }
  const SafetyConfig& safety = ctx_.config.safety;
  s_->streams[0].stale_after_s = safety.camera_stale_s;
  s_->streams[1].stale_after_s = safety.lidar_stale_s;
  s_->streams[2].stale_after_s = safety.base_stale_s;
  s_->streams[3].stale_after_s = safety.handle_stale_s;
  s_->tuned = ctx_.config.control;

  auto server = std::make_unique<view::ViewServer>(ctx_.io, o, [this] { return ctx_.Now(); });
  server->set_hello([this] { return Hello().dump(); });
  server->set_on_request([this](const view::Request& r) { return OnRequest(r); });
  server->set_log([this](const std::string& line) { ctx_.Log("view", line); });
  if (const Status st = server->Start(); !st.ok()) {
    // The view is for the people beside the user, never in the way of guiding: without it
    // iDog guides as before, and the log says why there is no page.
    ctx_.Warn("view", "live view: " + st.message() + "; guiding goes on without it");
    return Status::Ok();
  }
  s_->server = std::move(server);
  s_->address = "http://" + (host.find(':') != std::string::npos ? "[" + host + "]" : host) + ":" +
                std::to_string(s_->server->port()) + "/";
  ctx_.Log("view", "live view at " + s_->address +
                       (o.token.empty() ? " (Stop only: no token file)"
                                        : " (Stop for anyone; start, speed and tuning with the "
                                          "token in " +
                                              vc.token_file + ")"));

  ctx_.bus.Subscribe<msg::Status>([this](const msg::Status& m) {
    s_->status = m;
    s_->status_seen = true;
    if (m.transition) {
      json c = {{"type", "change"},
                {"t_s", Round(ctx_.Now(), 0.01)},
                {"sent_us", msg::NowMicros()},  // The wall clock: a viewer can time the link.
                {"from", nav::ToString(m.transition->from)},
                {"to", nav::ToString(m.transition->to)},
                {"reason", access::ReasonWords(m.transition->reason)}};
      Keep(s_->changes, c, kKeepChanges);
      Send(c);
      Send(StateJson());  // At once: a state change must not wait for the next tick.
    }
  });
  ctx_.bus.Subscribe<msg::Base>([this](const msg::Base& m) {
    s_->base = m;
    s_->base_seen = true;
    s_->streams[2].Heard(ctx_.Now());
  });
  ctx_.bus.Subscribe<msg::Vision>([this](const msg::Vision& m) {
    s_->vision = m;
    s_->vision_seen = true;
    s_->streams[0].Heard(ctx_.Now());
  });
  ctx_.bus.Subscribe<msg::Obstacles>([this](const msg::Obstacles& m) {
    s_->points = m.points;
    s_->streams[1].Heard(ctx_.Now());
  });
  ctx_.bus.Subscribe<msg::Handle>([this](const msg::Handle& m) {
    s_->handle = m;
    s_->streams[3].Heard(ctx_.Now());
  });
  ctx_.bus.Subscribe<msg::Drive>([this](const msg::Drive& m) { s_->drive = m; });
  ctx_.bus.Subscribe<msg::Speech>([this](const msg::Speech& m) {
    if (m.kind != msg::Speech::Kind::kSay) return;
    json j = {{"type", "speech"}, {"t_s", Round(ctx_.Now(), 0.01)}, {"text", m.announcement.text}};
    Keep(s_->speech, j, kKeepSpeech);
    Send(j);
  });
  ctx_.bus.Subscribe<msg::Event>([this](const msg::Event& m) {
    json j = {
        {"type", "log"}, {"t_s", Round(ctx_.Now(), 0.01)}, {"module", m.module}, {"text", m.text}};
    Keep(s_->log, j, kKeepLog);
    Send(j);
  });
  ctx_.bus.Subscribe<msg::Frame>([this](const msg::Frame& f) {
    if (!s_->server || s_->server->picture_viewers() == 0) return;
    s_->server->BroadcastPicture(std::make_shared<const std::vector<std::uint8_t>>(f.jpeg));
  });
  s_->ticker.expires_after(Seconds(kStateEvery_s));
  Tick();
  return Status::Ok();
}

void ViewModule::Stop() {
  if (!s_) return;
  s_->ticker.cancel();
  s_->announce.cancel();
  if (s_->server) s_->server->Stop();
}

void ViewModule::Keep(std::deque<json>& list, const json& item, std::size_t most) {
  list.push_back(item);
  while (list.size() > most) list.pop_front();
}

void ViewModule::Send(const json& j) {
  if (s_->server && s_->server->viewers() > 0) s_->server->Broadcast(j.dump());
}

void ViewModule::Tick() {
  s_->ticker.async_wait([this](const boost::system::error_code& e) {
    if (e || !s_->server) return;
    s_->ticker.expires_at(s_->ticker.expiry() + Seconds(kStateEvery_s));
    if (s_->server->viewers() > 0) {
      Send(StateJson());
      Send(ScanJson());
    }
    // Pictures cost the vision thread an overlay and a JPEG: only while someone watches them.
    const double now = ctx_.Now();
    if (s_->server->picture_viewers() > 0 && now - s_->last_picture_wish_s >= 1.0) {
      s_->last_picture_wish_s = now;
      ctx_.bus.Publish(msg::ViewWanted{msg::NowMicros(), ctx_.config.view.frames_per_s});
    }
    Tick();
  });
}

json ViewModule::StateJson() {
  State& s = *s_;
  const double now = ctx_.Now();
  json j = {{"type", "state"}, {"t_s", Round(now, 0.01)}};
  if (s.status_seen) {
    j["state"] = nav::ToString(s.status.state);
    if (s.status.reason) j["reason"] = access::ReasonWords(*s.status.reason);
    j["speed_mps"] = Round(s.status.speed_mps, 0.001);
    j["set_speed_mps"] = Round(s.status.set_speed_mps, 0.001);
    j["heading_error_deg"] = Round(s.status.heading_error_rad * 180 / 3.14159265358979, 0.1);
    j["envelope_points"] = s.status.envelope_points;
    j["single_file"] = s.status.single_file;
  } else {
    j["state"] = "unknown";
    j["reason"] = "no word from the controller yet";
  }
  if (s.base_seen) {
    json b = {{"ready", s.base.ready},
              {"bump", s.base.bump},
              {"cliff", s.base.cliff},
              {"wheel_drop", s.base.wheel_drop},
              {"x_m", Round(s.base.x_m, 0.01)},
              {"y_m", Round(s.base.y_m, 0.01)},
              {"yaw_deg", Round(s.base.yaw_rad * 180 / 3.14159265358979, 0.1)},
              {"simulated", s.base.simulated}};
    if (s.base.battery_percent) b["battery_percent"] = *s.base.battery_percent;
    j["base"] = b;
  }
  if (s.vision_seen) {
    json v = {{"found", s.vision.found},
              {"confidence", Round(s.vision.confidence, 0.01)},
              {"ms", Round(s.vision.ms, 0.1)},
              {"frame", s.vision.frame}};
    if (s.vision.deviation) v["deviation"] = *s.vision.deviation;
    if (!s.vision.why.empty()) v["why"] = s.vision.why;
    j["vision"] = v;
  }
  if (s.drive) {
    const nav::DriveCommand& c = s.drive->command;
    j["drive"] = c.kind == nav::DriveCommand::Kind::kDirect
                     ? json{{"left_mm_s", c.left_mm_s}, {"right_mm_s", c.right_mm_s}}
                     : json{{"velocity_mm_s", c.velocity_mm_s}, {"radius_mm", c.radius_mm}};
    j["drive"]["manual"] = s.drive->manual;
  }
  j["handle"] = {{"connected", s.handle.connected}, {"device", s.handle.device}};
  json streams = json::array();
  for (StreamHealth& h : s.streams) streams.push_back(h.ToJson(now));
  j["streams"] = streams;
  json link = json::object();
  if (ctx_.link_counts)
    for (const auto& [k, v] : ctx_.link_counts()) link[k] = v;
  j["link"] = link;
  j["view"] = {{"viewers", s.server ? s.server->viewers() : 0},
               {"refused", s.server ? s.server->counters().ToJson() : json::object()}};
  return j;
}

json ViewModule::ScanJson() {
  const nav::EnvelopeOptions& env = s_->tuned.envelope;
  const double length = env.LengthM(s_->status.speed_mps);
  const double half = env.HalfWidthM();
  json pts = json::array();
  int inside = 0;
  double nearest = 1e9;
  for (const cv::Point2d& p : s_->points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    const bool in = p.x > 0 && p.x <= length && std::abs(p.y) <= half;
    inside += in ? 1 : 0;
    if (p.x > 0 && std::abs(p.y) <= half) nearest = std::min(nearest, p.x);
    pts.push_back({Round(p.x, 0.01), Round(p.y, 0.01), in ? 1 : 0});
  }
  json j = {{"type", "scan"},
            {"points", pts},
            {"inside", inside},
            {"envelope", {{"length_m", Round(length, 0.01)}, {"half_width_m", Round(half, 0.01)}}}};
  if (nearest < 1e9) j["nearest_ahead_m"] = Round(nearest, 0.01);
  return j;
}

json ViewModule::Hello() {
  json j = StateJson();
  j["type"] = "hello";
  j["version"] = 1;
  j["token_configured"] = s_->server && !ctx_.config.view.token_file.empty();
  json tunables = json::array();
  for (const Tunable& t : Tunables()) {
    tunables.push_back({{"name", t.name()},
                        {"section", t.section},
                        {"key", t.key},
                        {"min", t.min},
                        {"max", t.max},
                        {"integer", t.integer},
                        {"what", t.what},
                        {"value", t.get(s_->tuned)}});
  }
  j["tunables"] = tunables;
  // Pictures are not carried over LCM (a JPEG is larger than a datagram should be): over the
  // bus the view shows everything else.
  j["pictures_available"] = !ctx_.link_counts;
  j["speech"] = json(std::vector<json>(s_->speech.begin(), s_->speech.end()));
  j["changes"] = json(std::vector<json>(s_->changes.begin(), s_->changes.end()));
  j["log"] = json(std::vector<json>(s_->log.begin(), s_->log.end()));
  j["scan"] = ScanJson();
  return j;
}

view::Outcome ViewModule::OnRequest(const view::Request& r) {
  using access::MessageId;
  using access::UserAction;
  if (r.type == "tune") {
    const Tunable* t = FindTunable(r.name);
    if (!t) return {false, "there is no setting called " + r.name};
    if (const std::string why = TunableRefusal(*t, r.value); !why.empty()) return {false, why};
    nav::ControlOptions next = s_->tuned;
    t->set(next, r.value);
    if (const Status st = next.Validate(); !st.ok()) return {false, st.message()};
    s_->tuned = next;
    s_->server->Log(r.viewer + ": " + t->name() + " set to " + TunableLine(*t, r.value));
    ctx_.bus.Publish(msg::Tune{msg::NowMicros(), t->name(), r.value, "web page"});
    SayLater(MessageId::kWebTuned);
    return {};
  }
  UserAction action = UserAction::kStop;
  MessageId said = MessageId::kWebStopped;
  if (r.command == "start") {
    action = UserAction::kStart;
    said = MessageId::kWebStarted;
  } else if (r.command == "pause") {
    said = MessageId::kWebPaused;
  } else if (r.command == "faster" || r.command == "slower") {
    action = r.command == "faster" ? UserAction::kFaster : UserAction::kSlower;
    said = MessageId::kWebSpeed;
  }
  s_->server->Log(r.viewer + ": " + r.command);
  msg::User u;
  u.t_us = msg::NowMicros();
  u.kind = msg::User::Kind::kAction;
  u.action = action;
  u.source = "web page";
  ctx_.bus.Publish(u);
  // A flood of stops stops once and is said once.
  const double now = ctx_.Now();
  if (action != UserAction::kStop || now - s_->last_stop_said_s > 3.0) {
    if (action == UserAction::kStop) s_->last_stop_said_s = now;
    SayLater(said);
  }
  return {};
}

void ViewModule::SayLater(access::MessageId id) {
  // After the controller's own words for the change ("Paused."), so that neither cuts the other.
  s_->to_say = id;
  s_->announce.expires_after(Seconds(0.4));
  s_->announce.async_wait([this](const boost::system::error_code& e) {
    if (e || !s_->to_say) return;
    const access::MessageId said = *s_->to_say;
    s_->to_say.reset();
    // Normal, not urgent: queued after the controller's urgent "Paused.", never cutting it.
    ctx_.Say({messages_.Text(said), access::Priority::kNormal, "web", "", {}});
  });
}

}  // namespace idog::app
