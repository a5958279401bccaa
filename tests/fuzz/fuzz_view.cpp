// The live view's input (issue 16): a viewer's WebSocket messages, the Host and Origin headers,
// and an HTTP request under the server's limits. The first byte picks which. Whatever arrives
// is refused or accepted, never a crash, and what is accepted is within the protocol.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include <boost/beast/http.hpp>

#include "app/view/view_protocol.hpp"

namespace view = idog::app::view;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 3) {
    case 0: {
      const view::ViewerMessage m = view::ParseViewerMessage(text);
      if (m.kind == view::ViewerMessage::Kind::kRequest) {
        const auto& r = m.request;
        if (r.type == "command") {
          if (r.command != "stop" && r.command != "start" && r.command != "pause" &&
              r.command != "faster" && r.command != "slower")
            std::abort();
        } else if (r.type != "tune" || !std::isfinite(r.value) || r.name.size() > 64) {
          std::abort();
        }
      }
      if (m.kind == view::ViewerMessage::Kind::kBad && m.error.empty()) std::abort();
      break;
    }
    case 1: {
      const auto split = text.find('\n');
      const std::string a(text.substr(0, split));
      const std::string b(split == std::string_view::npos ? "" : text.substr(split + 1));
      (void)view::HostAllowed(a, view::AllowedHostNames("127.0.0.1", {b}, {}), 8080);
      (void)view::HostAllowed(a, view::AllowedHostNames("0.0.0.0", {b}, {b}), 80);
      (void)view::HostAllowed(a, view::AllowedHostNames(b, {}, {}), 8080);
      (void)view::ParseListen(a);
      if (view::OriginAllowed(a, b) && !a.empty() && a != "http://" + b) std::abort();
      break;
    }
    case 2: {
      namespace http = boost::beast::http;
      http::request_parser<http::string_body> parser;
      parser.header_limit(8192);
      parser.body_limit(1024);
      boost::beast::error_code ec;
      std::size_t used = 0;
      while (used < text.size() && !ec && !parser.is_done()) {
        const std::size_t n =
            parser.put(boost::asio::buffer(text.data() + used, text.size() - used), ec);
        if (n == 0 && ec == http::error::need_more) break;
        used += n;
        if (ec == http::error::need_more) ec = {};
      }
      if (parser.is_done() && parser.get().body().size() > 1024) std::abort();
      break;
    }
  }
  return 0;
}
