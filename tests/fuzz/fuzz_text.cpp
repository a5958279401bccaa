// The caregiver's files (issue 15): config, scenario and message overrides, as TOML text. One
// program, three decoders, picked by the first byte; every error is a message, never a crash.
#include <cstddef>
#include <cstdint>
#include <string>

#include "accessibility/messages.hpp"
#include "app/config.hpp"
#include "devices/sim/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 3) {
    case 0:
      (void)idog::app::ParseConfig(text, "fuzz.toml");
      break;
    case 1:
      (void)idog::devices::sim::ParseScenario(text, "fuzz.toml");
      break;
    case 2: {
      auto m = idog::access::MessageCatalogue::English();
      (void)m.ParseOverrides(text, "fuzz.toml");
      for (const auto id : idog::access::AllMessages()) (void)m.Format(id, {{"device", "x"}});
      break;
    }
  }
  return 0;
}
