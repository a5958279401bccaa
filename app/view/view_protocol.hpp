// The live view's protocol (issue 16): what a viewer may send, parsed and checked for form;
// which Host and Origin headers name this server; the server's counts of what it refused. Pure
// (no sockets): the fuzzer (tests/fuzz/fuzz_view.cpp) and the tests link only this; the server
// (app/view/view_server.hpp) applies it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <optional>
#include <vector>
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

// "ADDRESS:PORT" for the live view's [view] listen: a numeric IPv4 address, or an IPv6 one in
// brackets ("[::]:8080"; a bare "::" would make the port ambiguous); port 0 to 65535. The one
// reader of it, for config check and the server.
struct ListenAddress {
  std::string host;  // Without brackets.
  unsigned short port = 0;
};
std::optional<ListenAddress> ParseListen(std::string_view text);

// The names a request's Host header may give for a server listening on `address`: the loopback
// names always; the address itself; for 0.0.0.0 or :: also `machine_names` (the machine's own
// hostname and addresses, found by the server); and the caregiver's `extra` ([view] hosts).
// Lower case; IPv6 addresses in brackets.
std::vector<std::string> AllowedHostNames(const std::string& address,
                                          const std::vector<std::string>& machine_names,
                                          const std::vector<std::string>& extra);
// Whether a request's Host header names this server: one of `names`, with `port` (or no port
// when it is 80). Any other name is refused, on every listen address, so that another site's
// page cannot reach the robot through a name of its own pointing at it (DNS rebinding). Pure.
bool HostAllowed(const std::string& host, const std::vector<std::string>& names,
                 unsigned short port);
// Whether a WebSocket's Origin header is this page's own: empty (not a browser) or
// "http://" + the Host header.
bool OriginAllowed(const std::string& origin, const std::string& host);

}  // namespace idog::app::view
