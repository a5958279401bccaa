// A live-view client for tests (issue 16): a WebSocket viewer and a plain HTTP GET on Boost.Beast,
// driven by the caller's io_context.
#pragma once

#include <utility>

#include <chrono>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

namespace idog::app::test {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using nlohmann::json;
using namespace std::chrono_literals;

// Runs the loop until `done` or the time is up; whether `done`.
inline bool RunUntil(asio::io_context& io, const std::function<bool()>& done,
                     std::chrono::milliseconds most = 3000ms) {
  const auto end = std::chrono::steady_clock::now() + most;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    io.restart();
    io.run_for(5ms);
  }
  return true;
}

// A viewer: connects, reads everything into `texts` (and counts pictures), sends in order.
class Viewer {
 public:
  Viewer(asio::io_context& io, unsigned short port, std::string origin = "", std::string host = "")
      : ws_(io), port_(port), origin_(std::move(origin)), host_(std::move(host)) {
    if (host_.empty()) host_ = "127.0.0.1:" + std::to_string(port_);
  }
  void Connect() {
    beast::get_lowest_layer(ws_).async_connect(
        tcp::endpoint(asio::ip::make_address("127.0.0.1"), port_), [this](beast::error_code ec) {
          if (ec) return Fail(ec);
          ws_.set_option(websocket::stream_base::decorator([this](websocket::request_type& r) {
            if (!origin_.empty()) r.set(http::field::origin, origin_);
          }));
          ws_.async_handshake(response_, host_, "/ws", [this](beast::error_code e) {
            if (e) return Fail(e);
            open = true;
            Read();
          });
        });
  }
  void Send(const json& j) { SendRaw(j.dump()); }
  void SendRaw(std::string text, bool binary = false) {
    out_.push_back({std::move(text), binary});
    if (out_.size() == 1) Write();
  }
  // The first message of `type` after `from` (an index into texts), if one came.
  const json* Find(const std::string& type, std::size_t from = 0) const {
    for (std::size_t i = from; i < texts.size(); ++i)
      if (texts[i].value("type", "") == type) return &texts[i];
    return nullptr;
  }
  const json* Reply(int id) const {
    for (const json& t : texts)
      if (t.value("type", "") == "reply" && t.value("id", -1) == id) return &t;
    return nullptr;
  }
  void StopReading() { reading_ = false; }

  std::vector<json> texts;
  int pictures = 0;
  bool open = false, closed = false, failed = false;
  beast::error_code error;
  http::response<http::string_body> response_body;
  websocket::response_type response_;

 private:
  void Fail(beast::error_code ec) {
    failed = true;
    error = ec;
  }
  void Read() {
    if (!reading_) return;
    ws_.async_read(buffer_, [this](beast::error_code ec, std::size_t) {
      if (ec) {
        closed = true;
        error = ec;
        return;
      }
      if (ws_.got_text()) {
        texts.push_back(json::parse(beast::buffers_to_string(buffer_.data())));
      } else {
        ++pictures;
      }
      buffer_.consume(buffer_.size());
      Read();
    });
  }
  void Write() {
    ws_.binary(out_.front().second);
    ws_.async_write(asio::buffer(out_.front().first), [this](beast::error_code ec, std::size_t) {
      out_.pop_front();
      if (ec) {
        closed = true;
        return;
      }
      if (!out_.empty()) Write();
    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  unsigned short port_;
  std::string origin_, host_;
  beast::flat_buffer buffer_;
  std::deque<std::pair<std::string, bool>> out_;
  bool reading_ = true;
};

// One plain HTTP request; the status and body.
inline std::pair<int, std::string> Get(asio::io_context& io, unsigned short port,
                                       const std::string& target, const std::string& host = "") {
  beast::tcp_stream s(io);
  s.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  http::request<http::empty_body> req(http::verb::get, target, 11);
  req.set(http::field::host, host.empty() ? "127.0.0.1:" + std::to_string(port) : host);
  bool done = false;
  http::response<http::string_body> res;
  beast::flat_buffer b;
  http::async_write(s, req, [&](beast::error_code ec, std::size_t) {
    if (ec) {
      done = true;
      return;
    }
    http::async_read(s, b, res, [&](beast::error_code, std::size_t) { done = true; });
  });
  RunUntil(io, [&] { return done; });
  return {static_cast<int>(res.result_int()), res.body()};
}

}  // namespace idog::app::test
