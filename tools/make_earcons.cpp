// Writes the earcons into a folder (sounds/ in the repository): tools/make_earcons sounds
// Deterministic: the same files every time (tests/accessibility checks the shipped ones).
#include <cstdio>

#include "accessibility/earcons.hpp"
#include "devices/audio/wav_sink.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_earcons DIR\n");
    return 2;
  }
  for (const std::string& name : idog::access::EarconNames()) {
    const std::string path = std::string(argv[1]) + "/" + name + ".wav";
    idog::devices::audio::WavSink sink(path);
    const auto samples = idog::access::MakeEarcon(name);
    if (!sink.Open({}).ok() || !sink.Write(samples.data(), samples.size()).ok()) {
      std::fprintf(stderr, "make_earcons: cannot write %s\n", path.c_str());
      return 1;
    }
    sink.Close();
    std::printf("%s: %.0f ms\n", path.c_str(),
                1000.0 * static_cast<double>(samples.size()) / 22050.0);
  }
  return 0;
}
