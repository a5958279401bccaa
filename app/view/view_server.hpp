// The live view's server (issue 16; the paper's control window, its figures 6 and 7, as a local
// web page): HTTP for the page and a WebSocket at /ws for the live state, on the io_context's
// thread (Boost.Beast). This file knows the protocol and its policy, not the robot: what comes
// from a viewer is checked here (size, form, origin, host, token, rate) and only what passes is
// handed to the module (app/view/view_module.cpp), which carries it out on the bus.
//
// A viewer sends JSON text messages:
//   {"type":"command","command":"stop"}                  anyone: a stop is always safe
//   {"type":"auth","token":"..."}                         the token in [view] token_file
//   {"type":"command","command":"start"|"pause"|"faster"|"slower"}   with the token
//   {"type":"tune","name":"control.kp","value":1.5}       with the token
//   {"type":"pictures","on":true}                         camera pictures (binary JPEG messages)
// each may carry an "id" (a whole number), echoed in the reply
//   {"type":"reply","id":N,"ok":true|false,"error":"..."}.
// The server sends the module's JSON (state, scan, speech, log lines) and the pictures.
#pragma once

#include <utility>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <boost/asio.hpp>
#include <nlohmann/json.hpp>

#include "app/view/view_protocol.hpp"
#include "nav_core/common/status.hpp"

namespace idog::app::view {

struct ServerOptions {
  std::string address = "127.0.0.1";
  unsigned short port = 8080;              // 0: any free port (port() tells which).
  // Limits that make room rather than refuse: a new connection (or viewer) past a limit closes
  // the oldest one of the same address, or else the oldest of the address holding the most, so
  // that a Stop from anyone always finds a socket.
  std::size_t max_viewers = 8;                // WebSocket viewers at once.
  std::size_t max_viewers_per_address = 4;    // ... from one address.
  std::size_t max_connections = 32;           // Open sockets of any kind.
  std::size_t max_connections_per_address = 8;
  double idle_s = 5;                       // An HTTP connection without a whole request: closed.
  double log_lines_per_s = 2;              // The server's log lines, all viewers together ...
  double log_burst = 20;                   // ... and at once; the rest are counted, then said.
  std::vector<std::string> hosts;          // Host names beyond the loopback and machine's own.
  std::size_t max_message_bytes = 4096;    // From a viewer; a bigger message closes it.
  std::size_t max_queued_bytes = 1 << 20;  // To a viewer; beyond, it has stopped reading.
  double max_write_s = 5;                  // One message taking longer: the viewer is dropped.
  double commands_per_s = 5;               // Each viewer's commands, on average ...
  double command_burst = 10;               // ... and at once.
  double max_messages_per_s = 50;          // More than this from one viewer is a flood: closed.
  int max_bad_messages = 10;               // Malformed messages before the viewer is closed.
  int max_auth_failures = 3;               // Wrong tokens before the viewer is closed.
  std::string token;                       // "": no token works, only Stop.
};

class ViewServer {
 public:
  // `now`: the module's clock, in seconds (rates and write times).
  ViewServer(boost::asio::io_context& io, ServerOptions options, std::function<double()> now);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  // Binds and listens; an error means nothing listens.
  Status Start();
  // Closes the listener and every viewer; no handler is called after it.
  void Stop();
  unsigned short port() const;

  // Set before Start(). A new viewer's first message (the state now, as JSON).
  void set_hello(std::function<std::string()> f);
  // Carries out a checked request; its outcome is the viewer's reply.
  void set_on_request(std::function<Outcome(const Request&)> f);
  // A line for the program's log.
  void set_log(std::function<void(const std::string&)> f);
  // A line through the server's one log bucket (the module's lines about viewers' requests).
  void Log(const std::string& line);

  // To every viewer.
  void Broadcast(const std::string& json_text);
  // To the viewers who asked for pictures; one still receiving the last picture skips this one.
  void BroadcastPicture(std::shared_ptr<const std::vector<std::uint8_t>> jpeg);
  std::size_t viewers() const;
  std::size_t picture_viewers() const;
  const Counters& counters() const;

  struct Core;

 private:
  std::shared_ptr<Core> core_;
};

}  // namespace idog::app::view
