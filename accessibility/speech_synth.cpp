#include "accessibility/speech_synth.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <espeak-ng/espeak_ng.h>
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

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

std::string VoiceProblem(const std::string& voice) {
  // espeak-ng's SetVoiceByName, read from its files: the name (lower-cased) as a voice file's
  // path under voices/ or lang/ ("gmw/de"), else a voice whose name ("German"), path or file
  // name ("de", "en-GB-x-rp") is it, ignoring case. A variant after '+' must be one of
  // voices/!v (espeak-ng itself would quietly speak without it).
  namespace fs = std::filesystem;
  const char* data = nullptr;
  espeak_ng_InitializePath(nullptr);
  espeak_Info(&data);
  if (!data || !*data) return "espeak-ng's voices (espeak-ng-data) are not installed";
  const fs::path root(data);
  const std::size_t plus = voice.find('+');
  const std::string base = Lower(voice.substr(0, plus));
  const std::string others =
      " (`espeak-ng --voices` lists them: \"en\", \"en-us\", \"de\", \"es\", \"fr\", ...)";
  if (base.empty()) return "the voice has no name before its '+'" + others;
  std::error_code ec;
  if (plus != std::string::npos) {
    const std::string variant = voice.substr(plus + 1);
    if (variant.empty() || variant.find('/') != std::string::npos ||
        !fs::is_regular_file(root / "voices" / "!v" / variant, ec)) {
      return "espeak-ng has no voice variant \"" + variant + "\" (after the '+'; " +
             "`espeak-ng --voices=variant` lists them: \"f3\", \"m2\", \"klatt\", ...)";
    }
  }
  if (base.find("..") == std::string::npos && (fs::is_regular_file(root / "voices" / base, ec) ||
                                                fs::is_regular_file(root / "lang" / base, ec)))
    return "";
  fs::recursive_directory_iterator it(root / "lang", ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const std::string id = Lower(fs::relative(it->path(), root / "lang", ec).generic_string());
    if (id == base || Lower(it->path().filename().string()) == base) return "";
    std::ifstream in(it->path());
    for (std::string line; std::getline(in, line);) {
      std::istringstream words(line);
      std::string key, name;
      words >> key;
      if (key != "name") continue;
      std::getline(words >> std::ws, name);
      if (Lower(name) == base) return "";
      break;
    }
  }
  if (ec) return "espeak-ng's voices cannot be read (" + ec.message() + ")";
  return "espeak-ng has no voice \"" + voice + "\"" + others;
}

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
