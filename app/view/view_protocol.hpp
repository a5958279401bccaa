// The live view's protocol (issue 16): what a viewer may send, parsed and checked for form;
// which Host and Origin headers name this server; the server's counts of what it refused. Pure
// (no sockets): the fuzzer (tests/fuzz/fuzz_view.cpp) and the tests link only this; the server
// (app/view/view_server.hpp) applies it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace idog::app::view {

// What the server refused or dropped, for the page's health panel and the log.
struct Counters {
  long connections = 0;       // Sockets accepted.
  long viewers_refused = 0;   // Over max_viewers or max_connections.
  long requests = 0;          // HTTP requests answered.
  long bad_requests = 0;      // Malformed HTTP, wrong method, too big.
  long bad_host = 0;          // A Host header that is not this server (DNS rebinding).
  long bad_origin = 0;        // A WebSocket from another site's page.
  long bad_messages = 0;      // Not JSON, not an object, unknown type or fields.
  long oversized = 0;         // Messages over max_message_bytes.
  long rate_limited = 0;      // Commands over the rate.
  long floods = 0;            // Viewers closed for flooding.
  long auth_failures = 0;     // Wrong tokens.
  long refused_commands = 0;  // Commands that need the token, without it.
  long dropped_slow = 0;      // Viewers that stopped reading.
  nlohmann::json ToJson() const;
};

// A viewer's request that passed the server's checks.
struct Request {
  std::string type;     // "command" or "tune".
  std::string command;  // "stop", "start", "pause", "faster", "slower".
  std::string name;     // tune: "control.kp".
  double value = 0;     // tune.
  bool authorized = false;
  std::string viewer;  // "viewer 3 (127.0.0.1:50412)", for the log.
};

// A viewer's message, parsed and checked for form (not yet for the token or the rate). Pure, for
// the fuzzer (tests/fuzz/fuzz_view.cpp) and the tests.
inline constexpr std::size_t kMaxViewerMessageBytes = 4096;
struct ViewerMessage {
  enum class Kind { kBad, kPictures, kAuth, kRequest };
  Kind kind = Kind::kBad;
  std::optional<std::int64_t> id;  // Echoed in the reply.
  std::string error;               // kBad: why, for the viewer.
  bool on = false;                 // kPictures.
  std::string token;               // kAuth.
  Request request;                 // kRequest: type, command or name and value.
};
ViewerMessage ParseViewerMessage(std::string_view text);

struct Outcome {
  bool ok = true;
  std::string error;  // For the viewer, when not ok.
};

// Whether a request's Host header names this server (`address`:`port` as listened on): on a
// loopback address only loopback names, so that another site's page cannot reach the robot
// through a name of its own pointing at 127.0.0.1 (DNS rebinding). Pure, for tests.
bool HostAllowed(const std::string& host, const std::string& address, unsigned short port);
// Whether a WebSocket's Origin header is this page's own: empty (not a browser) or
// "http://" + the Host header.
bool OriginAllowed(const std::string& origin, const std::string& host);

}  // namespace idog::app::view
