#include "app/view/view_server.hpp"

#include <algorithm>
#include <cmath>
#include <climits>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <unistd.h>

#include <sodium.h>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "app/view/page.hpp"

namespace idog::app::view {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using nlohmann::json;

constexpr std::size_t kMaxHeaderBytes = 8192;
constexpr std::size_t kMaxBodyBytes = 1024;  // The page sends no bodies; a GET has none.

std::string Endpoint(const tcp::socket& s) {
  boost::system::error_code ec;
  const auto e = s.remote_endpoint(ec);
  if (ec) return "?";
  return e.address().to_string() + ":" + std::to_string(e.port());
}

std::string Address(const tcp::socket& s) {
  boost::system::error_code ec;
  const auto e = s.remote_endpoint(ec);
  return ec ? "?" : e.address().to_string();
}

// The machine's hostname and every address of its interfaces: the names the page may be asked
// for under when it listens on every address.
std::vector<std::string> MachineNames() {
  std::vector<std::string> names;
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) == 0 && host[0]) names.emplace_back(host);
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) == 0) {
    for (const ifaddrs* i = list; i; i = i->ifa_next) {
      if (!i->ifa_addr) continue;
      char text[INET6_ADDRSTRLEN] = {};
      if (i->ifa_addr->sa_family == AF_INET) {
        inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(i->ifa_addr)->sin_addr, text,
                  sizeof text);
      } else if (i->ifa_addr->sa_family == AF_INET6) {
        const auto* in6 = reinterpret_cast<const sockaddr_in6*>(i->ifa_addr);
        if (in6->sin6_scope_id != 0) continue;  // Link-local: a browser cannot name it anyway.
        inet_ntop(AF_INET6, &in6->sin6_addr, text, sizeof text);
      }
      if (text[0]) names.emplace_back(text);
    }
    freeifaddrs(list);
  }
  return names;
}

}  // namespace

class WsSession;
class HttpSession;

struct ViewServer::Core : std::enable_shared_from_this<ViewServer::Core> {
  Core(asio::io_context& context, ServerOptions o, std::function<double()> n)
      : io(context), options(std::move(o)), now(std::move(n)), acceptor(context) {}

  void Accept();
  // Every log line of the server, all viewers together, through one bucket: past it lines are
  // counted, and the count is said with the next line that goes.
  void Log(const std::string& line) {
    if (!log || stopped) return;
    const double t = now();
    log_tokens = std::min(options.log_burst, log_tokens + (t - log_refill_s) * options.log_lines_per_s);
    log_refill_s = t;
    if (log_tokens < 1) {
      ++log_suppressed;
      return;
    }
    log_tokens -= 1;
    if (log_suppressed > 0) {
      log("view: " + std::to_string(log_suppressed) + " more lines not logged (too many at once)");
      log_suppressed = 0;
    }
    log(line);
  }
  // Room for one more socket from `address`: closes the oldest connection of that address when
  // it is at its limit, or the oldest of the address holding the most when all are in use.
  void MakeRoomForConnection(const std::string& address);
  // Room for one more viewer from `address`, likewise among the viewers.
  void MakeRoomForViewer(const std::string& address);
  void OnText(const std::shared_ptr<WsSession>& s, const std::string& text);
  void Reply(const std::shared_ptr<WsSession>& s, const json& id, bool ok,
             const std::string& error);
  void Forget(const WsSession* s) {
    viewers.erase(std::remove_if(viewers.begin(), viewers.end(),
                                 [s](const std::weak_ptr<WsSession>& w) {
                                   auto l = w.lock();
                                   return !l || l.get() == s;
                                 }),
                  viewers.end());
  }

  asio::io_context& io;
  ServerOptions options;
  std::function<double()> now;
  tcp::acceptor acceptor;
  std::function<std::string()> hello;
  std::function<Outcome(const Request&)> on_request;
  std::function<void(const std::string&)> log;
  std::vector<std::weak_ptr<WsSession>> viewers;
  std::vector<std::weak_ptr<HttpSession>> pages;
  std::size_t open_sockets = 0;
  long next_id = 1;
  Counters counters;
  bool stopped = false;
  std::vector<std::string> host_names;  // What a Host header may name (AllowedHostNames).
  double log_tokens = 0, log_refill_s = 0;
  long log_suppressed = 0;
};

// One viewer on the WebSocket.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(std::shared_ptr<ViewServer::Core> core, tcp::socket socket, long id)
      : core_(std::move(core)), ws_(std::move(socket)), id_(id) {
    name_ = "viewer " + std::to_string(id_) + " (" +
            Endpoint(beast::get_lowest_layer(ws_).socket()) + ")";
    address_ = Address(beast::get_lowest_layer(ws_).socket());
    tokens_ = core_->options.command_burst;
    last_refill_ = core_->now();
  }
  ~WsSession() {
    --core_->open_sockets;
    core_->Forget(this);
  }

  void Accept(http::request<http::string_body> req) {
    beast::get_lowest_layer(ws_).expires_never();
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(core_->options.max_message_bytes);
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::server, "idog"); }));
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
      if (ec || self->core_->stopped) return;
      self->core_->viewers.push_back(self);
      self->core_->Log(self->name_ + " connected");
      if (self->core_->hello)
        self->SendText(std::make_shared<const std::string>(self->core_->hello()));
      self->Read();
    });
  }

  void SendText(std::shared_ptr<const std::string> text) { Queue({std::move(text), nullptr}); }
  void SendPicture(std::shared_ptr<const std::vector<std::uint8_t>> jpeg) {
    if (!pictures_ || picture_pending_) return;  // The last one is still on its way.
    picture_pending_ = true;
    Queue({nullptr, std::move(jpeg)});
  }
  // Closes at once (the socket, not the handshake): for a viewer that is not reading.
  void Drop() {
    if (closed_) return;
    closed_ = true;
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).socket().close(ec);
    core_->Forget(this);
  }
  // Closes with a reason the viewer's page can show.
  void Close(websocket::close_code code, const std::string& why) {
    if (closed_) return;
    closed_ = true;
    core_->Forget(this);
    ws_.async_close(websocket::close_reason(code, why),
                    [self = shared_from_this()](beast::error_code) { self->Drop(); });
  }

  const std::string& name() const { return name_; }
  const std::string& address() const { return address_; }
  long id() const { return id_; }
  bool authorized = false;
  int bad_messages = 0, auth_failures = 0;
  double rate_logged_s = -1;  // When "commands refused" was last logged for this viewer.
  bool pictures() const { return pictures_ && !closed_; }
  void set_pictures(bool on) { pictures_ = on; }
  bool closed() const { return closed_; }

  // The command bucket: true when a command may go now.
  bool TakeCommand() {
    Refill();
    if (tokens_ < 1) return false;
    tokens_ -= 1;
    return true;
  }
  // Every message counts toward the flood limit: true while under it.
  bool CountMessage() {
    const double t = core_->now();
    if (t - window_start_ >= 1.0) {
      window_start_ = t;
      window_count_ = 0;
    }
    return ++window_count_ <= core_->options.max_messages_per_s;
  }

 private:
  struct Out {
    std::shared_ptr<const std::string> text;
    std::shared_ptr<const std::vector<std::uint8_t>> picture;
    std::size_t size() const { return text ? text->size() : picture->size(); }
  };

  void Refill() {
    const double t = core_->now();
    tokens_ = std::min(core_->options.command_burst,
                       tokens_ + (t - last_refill_) * core_->options.commands_per_s);
    last_refill_ = t;
  }

  void Queue(Out out) {
    if (closed_) return;
    const double t = core_->now();
    if (queued_bytes_ + out.size() > core_->options.max_queued_bytes ||
        (writing_ && t - write_started_ > core_->options.max_write_s)) {
      ++core_->counters.dropped_slow;
      core_->Log(name_ + " stopped reading: dropped");
      Drop();
      return;
    }
    queued_bytes_ += out.size();
    queue_.push_back(std::move(out));
    if (!writing_) Write();
  }

  void Write() {
    if (closed_ || queue_.empty()) {
      writing_ = false;
      return;
    }
    writing_ = true;
    write_started_ = core_->now();
    const Out& o = queue_.front();
    ws_.binary(o.picture != nullptr);
    const asio::const_buffer b =
        o.text ? asio::buffer(*o.text) : asio::buffer(o.picture->data(), o.picture->size());
    ws_.async_write(b, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      Out done = std::move(self->queue_.front());
      self->queue_.pop_front();
      self->queued_bytes_ -= done.size();
      if (done.picture) self->picture_pending_ = false;
      if (ec) {
        self->writing_ = false;
        self->Drop();
        return;
      }
      self->Write();
    });
  }

  void Read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        if (ec == websocket::error::message_too_big) {
          ++self->core_->counters.oversized;
          self->core_->Log(self->name_ + " sent a message over " +
                           std::to_string(self->core_->options.max_message_bytes) +
                           " bytes: closed");
        } else if (!self->closed_) {
          self->core_->Log(self->name_ + " left");
        }
        self->Drop();
        return;
      }
      if (self->closed_ || self->core_->stopped) return;
      const bool text = self->ws_.got_text();
      std::string message = beast::buffers_to_string(self->buffer_.data());
      self->buffer_.consume(self->buffer_.size());
      if (!text) message = std::string("\x01", 1);  // Binary from a viewer: not a message.
      self->core_->OnText(self, message);
      if (!self->closed_) self->Read();
    });
  }

  std::shared_ptr<ViewServer::Core> core_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  long id_;
  std::string name_, address_;
  std::deque<Out> queue_;
  std::size_t queued_bytes_ = 0;
  bool writing_ = false, closed_ = false, pictures_ = false, picture_pending_ = false;
  double write_started_ = 0;
  double tokens_ = 0, last_refill_ = 0;
  double window_start_ = -1e9;
  int window_count_ = 0;
};

// One HTTP connection: the page's files, /state.json, or the upgrade to /ws.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(std::shared_ptr<ViewServer::Core> core, tcp::socket socket, long order)
      : core_(std::move(core)), stream_(std::move(socket)), order_(order) {
    address_ = Address(stream_.socket());
  }
  const std::string& address() const { return address_; }
  long order() const { return order_; }
  bool open() const { return !handed_over_ && !closed_; }
  ~HttpSession() {
    if (!handed_over_) --core_->open_sockets;
  }

  void Read() {
    parser_.emplace();
    parser_->header_limit(kMaxHeaderBytes);
    parser_->body_limit(kMaxBodyBytes);
    // A request not whole within idle_s (an idle keep-alive, a slow sender) closes it.
    stream_.expires_after(std::chrono::milliseconds(static_cast<long>(core_->options.idle_s * 1000)));
    http::async_read(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnRead(ec); });
  }
  void Close() {
    closed_ = true;
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
    stream_.socket().close(ec);
  }

 private:
  void OnRead(beast::error_code ec) {
    if (core_->stopped) return;
    if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
        ec == asio::error::operation_aborted || ec == asio::error::connection_reset) {
      Close();
      return;
    }
    if (ec) {
      ++core_->counters.bad_requests;
      Respond(http::status::bad_request, "text/plain; charset=utf-8",
              "iDog's live view: that request is malformed or too big.\n", false);
      return;
    }
    http::request<http::string_body> req = parser_->release();
    const std::string host(req[http::field::host]);
    if (!HostAllowed(host, core_->host_names, core_->acceptor.local_endpoint().port())) {
      ++core_->counters.bad_host;
      core_->Log("view: refused a request for host \"" + host.substr(0, 60) + "\"");
      Respond(http::status::misdirected_request, "text/plain; charset=utf-8",
              "iDog's live view answers only under its own address.\n", false);
      return;
    }
    const std::string target(req.target());
    if (websocket::is_upgrade(req)) {
      const std::string origin(req[http::field::origin]);
      if (target != "/ws") {
        Respond(http::status::not_found, "text/plain; charset=utf-8", "No such place.\n", false);
        return;
      }
      if (!OriginAllowed(origin, host)) {
        ++core_->counters.bad_origin;
        core_->Log("view: refused a viewer from another site's page (origin \"" +
                   origin.substr(0, 60) + "\")");
        Respond(http::status::forbidden, "text/plain; charset=utf-8",
                "Only iDog's own page may connect.\n", false);
        return;
      }
      core_->MakeRoomForViewer(address_);
      handed_over_ = true;
      auto ws = std::make_shared<WsSession>(core_, stream_.release_socket(), core_->next_id++);
      ws->Accept(std::move(req));
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      ++core_->counters.bad_requests;
      Respond(http::status::method_not_allowed, "text/plain; charset=utf-8",
              "The live view only serves its page.\n", false);
      return;
    }
    ++core_->counters.requests;
    const bool keep = req.keep_alive();
    if (target == "/state.json") {
      Respond(http::status::ok, "application/json", core_->hello ? core_->hello() : "{}", keep);
      return;
    }
    if (target == "/favicon.ico") {  // Browsers ask; the page has none.
      Respond(http::status::no_content, "text/plain", "", keep);
      return;
    }
    if (const auto file = FindPageFile(target)) {
      Respond(http::status::ok, file->content_type, std::string(file->body), keep,
              req.method() == http::verb::head);
      return;
    }
    Respond(http::status::not_found, "text/plain; charset=utf-8", "No such page.\n", keep);
  }

  void Respond(http::status status, const char* type, std::string body, bool keep_alive,
               bool head = false) {
    auto res = std::make_shared<http::response<http::string_body>>(status, 11);
    res->set(http::field::server, "idog");
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-store");
    res->set("X-Content-Type-Options", "nosniff");
    res->set("X-Frame-Options", "DENY");
    res->set("Referrer-Policy", "no-referrer");
    res->set("Content-Security-Policy",
             "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob:; "
             "connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'");
    res->keep_alive(keep_alive);
    const std::size_t n = body.size();
    if (!head) res->body() = std::move(body);
    res->content_length(n);
    if (head) res->body().clear();
    http::async_write(
        stream_, *res,
        [self = shared_from_this(), res, keep_alive](beast::error_code ec, std::size_t) {
          if (ec || !keep_alive || self->core_->stopped) {
            self->Close();
            return;
          }
          self->Read();
        });
  }

  std::shared_ptr<ViewServer::Core> core_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_{kMaxHeaderBytes + kMaxBodyBytes};
  std::optional<http::request_parser<http::string_body>> parser_;
  bool handed_over_ = false, closed_ = false;
  long order_;
  std::string address_;
};

void ViewServer::Core::Accept() {
  acceptor.async_accept([self = shared_from_this()](beast::error_code ec, tcp::socket s) {
    if (self->stopped) return;
    if (!ec) {
      ++self->counters.connections;
      self->pages.erase(std::remove_if(self->pages.begin(), self->pages.end(),
                                       [](const auto& w) {
                                         auto p = w.lock();
                                         return !p || !p->open();
                                       }),
                        self->pages.end());
      self->MakeRoomForConnection(Address(s));
      ++self->open_sockets;
      auto page = std::make_shared<HttpSession>(self, std::move(s), self->next_id++);
      self->pages.push_back(page);
      page->Read();
    }
    self->Accept();
  });
}

namespace {

// Whose socket gives way when a limit is reached: `address` itself when it holds `per_address`
// already, else (all `total` taken) the address holding the most; "" when there is room.
std::string WhoGivesWay(const std::map<std::string, std::size_t>& held, std::size_t all,
                        const std::string& address, std::size_t per_address, std::size_t total) {
  const auto it = held.find(address);
  if (it != held.end() && it->second >= per_address) return address;
  if (all < total) return "";
  std::string most;
  std::size_t n = 0;
  for (const auto& [a, k] : held) {
    if (k > n) n = k, most = a;
  }
  return most;
}

// The oldest (lowest order) of `items` from `address`.
template <class T, class Order>
std::shared_ptr<T> OldestFrom(const std::vector<std::shared_ptr<T>>& items,
                              const std::string& address, Order order) {
  std::shared_ptr<T> oldest;
  for (const auto& i : items) {
    if (i->address() == address && (!oldest || order(*i) < order(*oldest))) oldest = i;
  }
  return oldest;
}

}  // namespace

void ViewServer::Core::MakeRoomForConnection(const std::string& address) {
  std::vector<std::shared_ptr<HttpSession>> open_pages;
  for (const auto& w : pages)
    if (auto p = w.lock(); p && p->open()) open_pages.push_back(p);
  std::vector<std::shared_ptr<WsSession>> live;
  for (const auto& w : viewers)
    if (auto v = w.lock(); v && !v->closed()) live.push_back(v);
  std::map<std::string, std::size_t> held;
  for (const auto& p : open_pages) ++held[p->address()];
  for (const auto& v : live) ++held[v->address()];
  const std::string from =
      WhoGivesWay(held, open_pages.size() + live.size(), address,
                  options.max_connections_per_address, options.max_connections);
  if (from.empty()) return;
  ++counters.viewers_refused;
  // A page connection gives way before a viewer: it is idle or about to be.
  if (auto page = OldestFrom(open_pages, from, [](const HttpSession& p) { return p.order(); })) {
    Log("view: closed the oldest connection from " + from + " to make room for another");
    page->Close();
  } else if (auto v = OldestFrom(live, from, [](const WsSession& w) { return w.id(); })) {
    Log("view: closed " + v->name() + " to make room for another connection");
    v->Close(websocket::close_code::try_again_later, "room needed for another connection");
  }
}

void ViewServer::Core::MakeRoomForViewer(const std::string& address) {
  std::vector<std::shared_ptr<WsSession>> live;
  for (const auto& w : viewers)
    if (auto v = w.lock(); v && !v->closed()) live.push_back(v);
  std::map<std::string, std::size_t> held;
  for (const auto& v : live) ++held[v->address()];
  const std::string from = WhoGivesWay(held, live.size(), address,
                                       options.max_viewers_per_address, options.max_viewers);
  if (from.empty()) return;
  if (auto v = OldestFrom(live, from, [](const WsSession& w) { return w.id(); })) {
    ++counters.viewers_refused;
    Log("view: closed " + v->name() + ", the oldest, to make room for a new viewer");
    v->Close(websocket::close_code::try_again_later, "another viewer took this place");
  }
}

void ViewServer::Core::Reply(const std::shared_ptr<WsSession>& s, const json& id, bool ok,
                             const std::string& error) {
  json r = {{"type", "reply"}, {"ok", ok}};
  if (!id.is_null()) r["id"] = id;
  if (!ok) r["error"] = error;
  s->SendText(std::make_shared<const std::string>(r.dump()));
}

void ViewServer::Core::OnText(const std::shared_ptr<WsSession>& s, const std::string& text) {
  if (!s->CountMessage()) {
    ++counters.floods;
    Log(s->name() + " sent more than " +
        std::to_string(static_cast<int>(options.max_messages_per_s)) +
        " messages in a second: closed");
    s->Close(websocket::close_code::policy_error, "too many messages");
    return;
  }
  const ViewerMessage m = ParseViewerMessage(text);
  const json id = m.id ? json(*m.id) : json();
  if (m.kind == ViewerMessage::Kind::kBad) {
    ++counters.bad_messages;
    if (s->bad_messages == 0) Log(s->name() + " sent a malformed message: " + m.error);
    if (++s->bad_messages > options.max_bad_messages) {
      Log(s->name() + " sent " + std::to_string(s->bad_messages) + " malformed messages: closed");
      s->Close(websocket::close_code::policy_error, "malformed messages");
      return;
    }
    return Reply(s, id, false, m.error);
  }
  if (m.kind == ViewerMessage::Kind::kPictures) {
    s->set_pictures(m.on);
    return Reply(s, id, true, "");
  }
  if (m.kind == ViewerMessage::Kind::kAuth) {
    const std::string& want = options.token;
    const bool ok = !want.empty() && m.token.size() == want.size() &&
                    sodium_memcmp(m.token.data(), want.data(), want.size()) == 0;
    if (ok) {
      s->authorized = true;
      Log(s->name() + ": token accepted");
      return Reply(s, id, true, "");
    }
    ++counters.auth_failures;
    Log(s->name() + ": wrong token");
    if (++s->auth_failures >= options.max_auth_failures) {
      Log(s->name() + ": " + std::to_string(s->auth_failures) + " wrong tokens: closed");
      s->Close(websocket::close_code::policy_error, "wrong token");
      return;
    }
    return Reply(s, id, false,
                 want.empty() ? "this iDog has no token file: only Stop works from the page"
                              : "wrong token");
  }
  Request req = m.request;
  req.authorized = s->authorized;
  req.viewer = s->name();
  // A stop always goes: it is always safe, and the bucket must never stand between a viewer
  // and the brake. Everything else is counted against the viewer's rate.
  const bool stop = req.type == "command" && req.command == "stop";
  if (!stop && !s->TakeCommand()) {
    ++counters.rate_limited;
    if (s->rate_logged_s < 0 || now() - s->rate_logged_s >= 1.0) {
      s->rate_logged_s = now();
      Log(s->name() + ": commands over " +
          std::to_string(static_cast<int>(options.commands_per_s)) + " a second refused");
    }
    return Reply(s, id, false, "too many commands: wait a moment");
  }
  if (!stop && !req.authorized) {
    ++counters.refused_commands;
    Log(s->name() + ": " + (req.type == "tune" ? "tuning" : req.command) +
        " refused: it needs the token");
    return Reply(s, id, false, "this needs the token ([view] token_file)");
  }
  const Outcome o = on_request ? on_request(req) : Outcome{false, "not ready"};
  Reply(s, id, o.ok, o.error);
}

ViewServer::ViewServer(asio::io_context& io, ServerOptions options, std::function<double()> now)
    : core_(std::make_shared<Core>(io, std::move(options), std::move(now))) {}

ViewServer::~ViewServer() { Stop(); }

Status ViewServer::Start() {
  if (sodium_init() < 0) return Status::Error("libsodium cannot start");
  beast::error_code ec;
  const auto address = asio::ip::make_address(core_->options.address, ec);
  if (ec) return Status::Error("\"" + core_->options.address + "\" is not an address");
  const tcp::endpoint ep(address, core_->options.port);
  auto& a = core_->acceptor;
  a.open(ep.protocol(), ec);
  if (!ec) a.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) a.bind(ep, ec);
  if (!ec) a.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    beast::error_code ignored;
    a.close(ignored);
    return Status::Error("cannot listen on " + core_->options.address + ":" +
                         std::to_string(core_->options.port) + ": " + ec.message());
  }
  core_->host_names =
      AllowedHostNames(address.to_string(), MachineNames(), core_->options.hosts);
  core_->log_tokens = core_->options.log_burst;
  core_->log_refill_s = core_->now();
  core_->Accept();
  return Status::Ok();
}

void ViewServer::Stop() {
  if (core_->stopped) return;
  core_->stopped = true;
  beast::error_code ec;
  core_->acceptor.close(ec);
  for (auto& w : std::vector<std::weak_ptr<WsSession>>(core_->viewers))
    if (auto v = w.lock()) v->Drop();
  for (auto& w : core_->pages)
    if (auto p = w.lock()) p->Close();
  core_->viewers.clear();
  core_->hello = nullptr;
  core_->on_request = nullptr;
  core_->log = nullptr;
}

unsigned short ViewServer::port() const {
  beast::error_code ec;
  const auto e = core_->acceptor.local_endpoint(ec);
  return ec ? 0 : e.port();
}

void ViewServer::set_hello(std::function<std::string()> f) { core_->hello = std::move(f); }
void ViewServer::set_on_request(std::function<Outcome(const Request&)> f) {
  core_->on_request = std::move(f);
}
void ViewServer::set_log(std::function<void(const std::string&)> f) { core_->log = std::move(f); }
void ViewServer::Log(const std::string& line) { core_->Log(line); }

void ViewServer::Broadcast(const std::string& json_text) {
  if (core_->stopped || core_->viewers.empty()) return;
  const auto text = std::make_shared<const std::string>(json_text);
  for (auto& w : std::vector<std::weak_ptr<WsSession>>(core_->viewers))
    if (auto v = w.lock()) v->SendText(text);
}

void ViewServer::BroadcastPicture(std::shared_ptr<const std::vector<std::uint8_t>> jpeg) {
  if (core_->stopped) return;
  for (auto& w : std::vector<std::weak_ptr<WsSession>>(core_->viewers))
    if (auto v = w.lock()) v->SendPicture(jpeg);
}

std::size_t ViewServer::viewers() const {
  std::size_t n = 0;
  for (const auto& w : core_->viewers)
    if (auto v = w.lock(); v && !v->closed()) ++n;
  return n;
}

std::size_t ViewServer::picture_viewers() const {
  std::size_t n = 0;
  for (const auto& w : core_->viewers)
    if (auto v = w.lock(); v && v->pictures()) ++n;
  return n;
}

const Counters& ViewServer::counters() const { return core_->counters; }

}  // namespace idog::app::view
