// The iRobot Create's sensor stream (devices/create/oi_codec): whatever arrives on its port,
// fed whole and in small pieces, for the packet list the driver streams and for others.
#include <cstddef>
#include <cstdint>

#include "devices/create/oi_codec.hpp"

using namespace idog::devices::create;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  // The first byte picks a packet list, as a misconfigured driver might.
  static const std::vector<std::vector<std::uint8_t>> lists = {
      {7, 9, 10, 11, 12, 13, 14, 19, 20, 21, 22, 23, 24, 25, 26, 34, 35},
      {6},
      {7, 19, 20},
      {100},
      {}};
  const auto& ids = lists[data[0] % lists.size()];
  SensorState whole_state, piece_state;
  StreamParser whole(ids), pieces(ids);
  whole.Feed(data + 1, size - 1, whole_state);
  for (std::size_t i = 1; i < size; i += 3) {
    pieces.Feed(data + i, std::min<std::size_t>(3, size - i), piece_state);
  }
  for (std::uint8_t id = 0; id < 60; ++id) {
    (void)EncodePacket(id, whole_state);
  }
  return 0;
}
