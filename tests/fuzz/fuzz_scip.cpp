// SCIP 2.0 replies (devices/hokuyo/scip_codec): the bytes a URG-04LX, or anything on its
// port, may send. Fed whole and byte by byte; every reply is taken apart as the driver does.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "devices/hokuyo/scip_codec.hpp"

using namespace idog::devices::hokuyo;

namespace {

void Drain(ReplyParser& p) {
  while (auto r = p.Next()) {
    int bad = 0;
    const auto items = ParseInfo(*r, &bad);
    const GeometryResult g = GeometryFromPp(items);
    if (g.geometry) {
      (void)ReadingCount(g.geometry->first_step, g.last_step, 1);
      (void)DecodeScan(*r, ReadingCount(g.geometry->first_step, g.last_step, 1), 3);
    }
    (void)DecodeScan(*r, 682, 3);
    (void)DecodeScan(*r, 682, 2);
    (void)DecodeScan(*r, static_cast<int>(r->lines.size()), 3);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  ReplyParser whole;
  whole.Feed(bytes);
  Drain(whole);
  ReplyParser one;
  for (std::size_t i = 0; i < size; ++i) {
    one.Feed(bytes.substr(i, 1));
    Drain(one);
  }
  return 0;
}
