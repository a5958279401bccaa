#include "accessibility/speech_synth.hpp"

#include <atomic>

#include <espeak-ng/speak_lib.h>

namespace idog::access {
namespace {

std::atomic<bool> g_in_use{false};  // espeak-ng is one per process.
// espeak-ng is initialised once per process and never terminated: initialising it again after
// espeak_Terminate() hangs. Its synchronous mode has no threads of its own.
int g_rate = 0;
thread_local const SpeechSynth::ChunkSink* t_sink = nullptr;
thread_local bool t_stopped = false;

int OnSynth(short* wav, int count, espeak_EVENT*) {
  if (!wav || count <= 0 || !t_sink) return 0;
  if (!(*t_sink)(reinterpret_cast<const std::int16_t*>(wav), static_cast<std::size_t>(count))) {
    t_stopped = true;
    return 1;  // Abort the synthesis.
  }
  return 0;
}

}  // namespace

Status VoiceOptions::Validate() const {
  if (rate_wpm < 80 || rate_wpm > 450)
    return Status::Error("audio option 'rate_wpm' must be 80 to 450 words a minute");
  if (pitch < 0 || pitch > 100) return Status::Error("audio option 'pitch' must be 0 to 100");
  if (volume < 0 || volume > 200) return Status::Error("audio option 'volume' must be 0 to 200");
  if (voice.empty()) return Status::Error("audio option 'voice' must name an espeak-ng voice");
  return Status::Ok();
}

SpeechSynth::~SpeechSynth() {
  if (initialised_) g_in_use = false;
}

Status SpeechSynth::Init(const VoiceOptions& o) {
  if (const Status s = o.Validate(); !s.ok()) return s;
  if (!initialised_) {
    if (g_in_use.exchange(true))
      return Status::Error("espeak-ng is already in use in this process");
    if (g_rate <= 0) {
      g_rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 100, nullptr, 0);
      if (g_rate <= 0) {
        g_in_use = false;
        return Status::Error("espeak-ng cannot start: are its voices (espeak-ng-data) installed?");
      }
      espeak_SetSynthCallback(OnSynth);
    }
    rate_ = g_rate;
    initialised_ = true;
  }
  if (espeak_SetVoiceByName(o.voice.c_str()) != EE_OK) {
    return Status::Error("espeak-ng has no voice '" + o.voice + "'");
  }
  espeak_SetParameter(espeakRATE, o.rate_wpm, 0);
  espeak_SetParameter(espeakPITCH, o.pitch, 0);
  espeak_SetParameter(espeakVOLUME, o.volume, 0);
  return Status::Ok();
}

Status SpeechSynth::Speak(const std::string& text, const ChunkSink& sink) {
  if (!initialised_) return Status::Error("speech is not initialised");
  t_sink = &sink;
  t_stopped = false;
  const espeak_ERROR e = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0,
                                      espeakCHARS_UTF8, nullptr, nullptr);
  if (e == EE_OK) espeak_Synchronize();
  t_sink = nullptr;
  if (e != EE_OK) return Status::Error("espeak-ng could not speak: \"" + text + "\"");
  return Status::Ok();
}

std::vector<std::int16_t> SpeechSynth::Synthesize(const std::string& text, Status* status) {
  std::vector<std::int16_t> out;
  const Status s = Speak(text, [&](const std::int16_t* p, std::size_t n) {
    out.insert(out.end(), p, p + n);
    return true;
  });
  if (status) *status = s;
  return out;
}

}  // namespace idog::access
