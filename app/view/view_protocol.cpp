#include "app/view/view_protocol.hpp"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdint>
#include <iterator>

#include <utility>

#include <boost/asio/ip/address.hpp>

namespace idog::app::view {

using nlohmann::json;

namespace {

bool IsUnspecified(const std::string& address) {
  boost::system::error_code ec;
  const auto a = boost::asio::ip::make_address(address, ec);
  return !ec && a.is_unspecified();
}

}  // namespace

json Counters::ToJson() const {
  return {{"connections", connections},     {"viewers_refused", viewers_refused},
          {"requests", requests},           {"bad_requests", bad_requests},
          {"bad_host", bad_host},           {"bad_origin", bad_origin},
          {"bad_messages", bad_messages},   {"oversized", oversized},
          {"rate_limited", rate_limited},   {"floods", floods},
          {"auth_failures", auth_failures}, {"refused_commands", refused_commands},
          {"dropped_slow", dropped_slow}};
}

std::optional<ListenAddress> ParseListen(std::string_view text) {
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0) return std::nullopt;
  std::string_view host = text.substr(0, colon);
  const std::string_view p = text.substr(colon + 1);
  if (p.empty() || p.size() > 5 || p.find_first_not_of("0123456789") != std::string_view::npos) {
    return std::nullopt;
  }
  const int port = std::stoi(std::string(p));
  if (port > 65535) return std::nullopt;
  const bool bracketed = host.size() >= 2 && host.front() == '[' && host.back() == ']';
  if (bracketed) host = host.substr(1, host.size() - 2);
  boost::system::error_code ec;
  const auto a = boost::asio::ip::make_address(std::string(host), ec);
  if (ec || a.is_v6() != bracketed) return std::nullopt;
  return ListenAddress{a.to_string(), static_cast<unsigned short>(port)};
}

std::vector<std::string> AllowedHostNames(const std::string& address,
                                          const std::vector<std::string>& machine_names,
                                          const std::vector<std::string>& extra) {
  std::vector<std::string> names = {"127.0.0.1", "localhost", "[::1]"};
  auto add = [&](std::string n) {
    std::transform(n.begin(), n.end(), n.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    boost::system::error_code ec;
    const auto a = boost::asio::ip::make_address(n, ec);
    if (!ec && a.is_v6()) n = "[" + a.to_string() + "]";
    if (!n.empty() && std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  };
  add(address);
  if (IsUnspecified(address)) {
    for (const auto& n : machine_names) add(n);
  }
  for (const auto& n : extra) add(n);
  return names;
}

bool HostAllowed(const std::string& host, const std::vector<std::string>& names,
                 unsigned short port) {
  if (host.empty() || host.size() > 255) return false;
  std::string lower;
  for (const char c : host) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' ||
                    c == ':' || c == '[' || c == ']';
    if (!ok) return false;
    lower.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  }
  const std::string suffix = ":" + std::to_string(port);
  std::string name;
  if (lower.size() > suffix.size() && lower.ends_with(suffix)) {
    name = lower.substr(0, lower.size() - suffix.size());
  } else if (port == 80 && lower.find(':') == std::string::npos) {
    name = lower;
  } else if (port == 80 && lower.front() == '[' && lower.back() == ']') {
    name = lower;
  } else {
    return false;
  }
  return std::find(names.begin(), names.end(), name) != names.end();
}

bool OriginAllowed(const std::string& origin, const std::string& host) {
  return origin.empty() || origin == "http://" + host;
}

ViewerMessage ParseViewerMessage(std::string_view text) {
  ViewerMessage m;
  const auto bad = [&](const char* why) {
    m.kind = ViewerMessage::Kind::kBad;
    m.error = why;
    return m;
  };
  if (text.size() > kMaxViewerMessageBytes) return bad("too big");
  const json j = json::parse(text.begin(), text.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return bad("not a JSON object");
  if (const auto it = j.find("id"); it != j.end()) {
    // A whole number that fits 64 signed bits (18446744073709551615 would come back as -1).
    if (!it->is_number_integer() ||
        (it->is_number_unsigned() && it->get<std::uint64_t>() > INT64_MAX)) {
      return bad("\"id\" must be a whole number");
    }
    m.id = it->get<std::int64_t>();
  }
  const auto type_it = j.find("type");
  if (type_it == j.end() || !type_it->is_string()) return bad("no \"type\"");
  const std::string& type = type_it->get_ref<const std::string&>();
  if (type == "pictures") {
    const auto on = j.find("on");
    if (on == j.end() || !on->is_boolean()) return bad("\"pictures\" needs \"on\": true or false");
    m.kind = ViewerMessage::Kind::kPictures;
    m.on = on->get<bool>();
    return m;
  }
  if (type == "auth") {
    const auto tok = j.find("token");
    if (tok == j.end() || !tok->is_string()) return bad("\"auth\" needs a \"token\"");
    m.kind = ViewerMessage::Kind::kAuth;
    m.token = tok->get<std::string>();
    return m;
  }
  if (type != "command" && type != "tune") return bad("unknown \"type\"");
  m.kind = ViewerMessage::Kind::kRequest;
  m.request.type = type;
  if (type == "command") {
    const auto c = j.find("command");
    if (c == j.end() || !c->is_string()) return bad("\"command\" needs a \"command\"");
    m.request.command = c->get<std::string>();
    static const char* kKnown[] = {"stop", "start", "pause", "faster", "slower"};
    if (std::none_of(std::begin(kKnown), std::end(kKnown),
                     [&](const char* k) { return m.request.command == k; }))
      return bad("unknown command");
    return m;
  }
  const auto n = j.find("name");
  const auto v = j.find("value");
  if (n == j.end() || !n->is_string() || v == j.end() || !v->is_number())
    return bad("\"tune\" needs a \"name\" and a numeric \"value\"");
  m.request.name = n->get<std::string>();
  if (m.request.name.size() > 64) return bad("no such setting");
  m.request.value = v->get<double>();
  if (!std::isfinite(m.request.value)) return bad("the value must be a number");
  return m;
}

}  // namespace idog::app::view
