// Measures speech: espeak-ng synthesis time per catalogue phrase (and the audio's length), and
// the delay from handing an announcement to the speech worker to its first sample reaching the
// sink, for a button earcon and for a spoken answer. The sink is a paced WAV file, which takes
// as long as a sound card would.
//   tools/speech_figures SOUNDS_DIR OUT.wav
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "accessibility/earcons.hpp"
#include "accessibility/messages.hpp"
#include "accessibility/speech_worker.hpp"
#include "devices/audio/wav_sink.hpp"

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  using namespace idog::access;
  if (argc != 3) {
    std::fprintf(stderr, "usage: speech_figures SOUNDS_DIR OUT.wav\n");
    return 2;
  }
  const MessageCatalogue c = MessageCatalogue::English();
  const std::map<std::string, std::string> values = {{"reason", "obstacle ahead"},
                                                     {"speed", "0.35 metres a second"},
                                                     {"percent", "80"},
                                                     {"device", "laser scanner"},
                                                     {"count", "2"},
                                                     {"detail", "The camera is missing."}};
  std::vector<double> synth_ms, audio_ms;
  {
    SpeechSynth synth;
    if (!synth.Init({}).ok()) return 1;
    for (MessageId id : AllMessages()) {
      const std::string text = c.Format(id, values);
      const auto t0 = std::chrono::steady_clock::now();
      const auto s = synth.Synthesize(text);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      synth_ms.push_back(ms);
      audio_ms.push_back(1000.0 * static_cast<double>(s.size()) / synth.sample_rate());
    }
  }
  std::printf(
      "synthesis of %zu catalogue phrases: median %.1f ms, max %.1f ms (audio median %.0f ms, max "
      "%.0f ms)\n",
      synth_ms.size(), Median(synth_ms), *std::max_element(synth_ms.begin(), synth_ms.end()),
      Median(audio_ms), *std::max_element(audio_ms.begin(), audio_ms.end()));

  EarconBank bank;
  if (!bank.Load(argv[1]).ok()) return 1;
  SpeechWorker w(std::make_unique<idog::devices::audio::WavSink>(argv[2], true), {}, &bank);
  if (!w.Start().ok()) return 1;
  std::vector<double> earcon_latency, speech_latency;
  for (int i = 0; i < 10; ++i) {
    w.Say({"", Priority::kUrgent, "", "button", {}});
    w.Flush();
    earcon_latency.push_back(w.stats().latency_ms.back());
    w.Say({c.Format(MessageId::kStatus,
                    {{"speed", "0.35 metres a second"}, {"percent", std::to_string(80 - i)}}),
           Priority::kNormal,
           "status",
           "",
           {}});
    w.Flush();
    speech_latency.push_back(w.stats().latency_ms.back());
  }
  std::printf("press to first sample, button earcon: median %.2f ms, max %.2f ms\n",
              Median(earcon_latency),
              *std::max_element(earcon_latency.begin(), earcon_latency.end()));
  std::printf("press to first sample, spoken answer: median %.2f ms, max %.2f ms\n",
              Median(speech_latency),
              *std::max_element(speech_latency.begin(), speech_latency.end()));
  w.Stop();
  return 0;
}
