// Text to speech with espeak-ng, synchronously, into 16-bit mono samples at the library's rate
// (22050 Hz). espeak-ng keeps global state, so there is one synthesizer at a time per process,
// used from one thread (the speech worker); a second one's Init() fails with a message. The
// library is initialised once and kept for the life of the process. espeak-ng's own playback
// is not used: it reports success with no sound card. The samples go to an AudioSink instead,
// where device errors are seen.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "nav_core/common/status.hpp"

namespace idog::access {

struct VoiceOptions {
  std::string voice = "en";  // An espeak-ng voice's name or file ("en", "en-us", "de", "German").
  int rate_wpm = 165;        // Words per minute, 80..450.
  int pitch = 50;            // 0..100.
  int volume = 100;          // 0..200.
  Status Validate() const;
};

// Why espeak-ng would not take `voice` ("" when it would): a voice's name ("German") or its file
// ("de", "en-GB-x-rp", "gmw/de"), with an optional variant ("en+f3"). A language it speaks is
// not enough: "en-gb" is no voice's name.
// Read from espeak-ng's data files, without starting the synthesizer (a config check runs it).
std::string VoiceProblem(const std::string& voice);

class SpeechSynth {
 public:
  SpeechSynth() = default;
  ~SpeechSynth();
  SpeechSynth(const SpeechSynth&) = delete;
  SpeechSynth& operator=(const SpeechSynth&) = delete;

  Status Init(const VoiceOptions& options);
  int sample_rate() const { return rate_; }

  // Streams the samples of `text` to `sink` as they are made; `sink` returns false to stop
  // (an interruption). Returns an error if the text cannot be synthesised.
  using ChunkSink = std::function<bool(const std::int16_t* samples, std::size_t count)>;
  Status Speak(const std::string& text, const ChunkSink& sink);
  // All the samples at once (for tests and the self-test).
  std::vector<std::int16_t> Synthesize(const std::string& text, Status* status = nullptr);

 private:
  bool initialised_ = false;
  int rate_ = 22050;
};

}  // namespace idog::access
