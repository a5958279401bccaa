// The handle's bytes: input_event structs from the kernel (devices/handle/input_events) and,
// at a terminal, keys (accessibility/keyboard). First byte picks which; fed whole and in
// pieces of every size from 1 to 7 bytes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "accessibility/keyboard.hpp"
#include "devices/handle/input_events.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t* p = data + 1;
  const std::size_t n = size - 1;
  const std::size_t piece = 1 + data[0] % 7;
  if (data[0] & 0x80) {
    idog::devices::handle::InputEventDecoder whole, pieces;
    (void)whole.Feed(p, n);
    for (std::size_t i = 0; i < n; i += piece) (void)pieces.Feed(p + i, std::min(piece, n - i));
  } else {
    const std::string bytes(reinterpret_cast<const char*>(p), n);
    idog::access::KeyboardDecoder whole, pieces;
    (void)whole.Feed(bytes);
    for (std::size_t i = 0; i < n; i += piece) (void)pieces.Feed(bytes.substr(i, piece));
  }
  return 0;
}
