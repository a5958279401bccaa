#include "app/commands/spoken_exit.hpp"

#include <filesystem>
#include <optional>
#include <vector>

#include <toml++/toml.h>

#include "accessibility/earcons.hpp"
#include "accessibility/speech_synth.hpp"
#include "app/config.hpp"
#include "app/language.hpp"
#include "app/paths.hpp"
#include "devices/audio/audio_sink.hpp"
#include "devices/common/small_file.hpp"

namespace idog::app {
namespace {

// The [audio] keys that can be read from a file with errors elsewhere: each only when it is
// there with the right type (a broken file gives the defaults).
struct Audio {
  std::vector<std::string> outputs = {"default", AudioConfig{}.fallback};
  std::string language = "en";
  access::VoiceOptions voice;
  std::string messages;
};

Audio ReadAudio(const std::string& config_path) {
  Audio a;
  std::string why;
  const auto text = devices::ReadSmallFile(config_path, 1 << 20, "config file", &why);
  if (!text) return a;
  toml::table t;
  try {
    t = toml::parse(*text, config_path);
  } catch (const toml::parse_error&) {
    return a;
  }
  const auto str = [&](const char* key) -> std::optional<std::string> {
    if (const auto* s = t.at_path(std::string("audio.") + key).as_string()) return s->get();
    return std::nullopt;
  };
  // Relative paths from the config's own folder, as the config reader takes them.
  std::error_code ec;
  const std::filesystem::path folder = std::filesystem::absolute(config_path, ec).parent_path();
  const auto sink = str("sink"), fallback = str("fallback");
  if (sink && !sink->empty()) a.outputs[0] = ResolveSoundOutput(folder, *sink);
  if (fallback) a.outputs[1] = ResolveSoundOutput(folder, *fallback);
  if (const auto l = str("language"); l && LanguageProblem(*l).empty()) {
    a.language = *l;
    if (access::VoiceProblem(*l).empty()) a.voice.voice = *l;
  }
  if (const auto v = str("voice"); v && access::VoiceProblem(*v).empty()) a.voice.voice = *v;
  if (const auto* r = t.at_path("audio.rate_wpm").as_integer();
      r && r->get() >= 80 && r->get() <= 450)
    a.voice.rate_wpm = static_cast<int>(r->get());
  if (const auto m = str("messages")) a.messages = ResolveFrom(folder, *m);
  return a;
}

}  // namespace

std::string SayBeforeExit(const std::string& config_path, access::MessageId id) {
  const Audio audio = ReadAudio(config_path);
  // Each good sentence of the language's and the caregiver's files; the English for the rest.
  const access::MessageCatalogue messages = LoadCatalogue(audio.language, audio.messages).catalogue;
  access::SpeechSynth synth;
  if (const Status s = synth.Init(audio.voice); !s.ok()) return "nothing said: " + s.message();
  Status said = Status::Ok();
  const std::vector<std::int16_t> speech = synth.Synthesize(messages.Text(id), &said);
  if (!said.ok()) return "nothing said: " + said.message();
  const std::vector<std::int16_t> earcon = access::MakeEarcon("refused", synth.sample_rate());
  const std::vector<std::int16_t> gap(static_cast<std::size_t>(synth.sample_rate() / 5), 0);
  std::string tried;
  for (const std::string& output : audio.outputs) {
    if (output.empty()) continue;
    auto sink = devices::audio::MakeSink(output);
    Status s = sink->Open({synth.sample_rate(), 1});
    for (const auto* part : {&earcon, &gap, &speech}) {
      if (s.ok()) s = sink->Write(part->data(), part->size());
    }
    if (s.ok()) {
      sink->Drain();
      sink->Close();
      return "said \"" + messages.Text(id) + "\" through " + sink->Describe();
    }
    tried += (tried.empty() ? "" : "; ") + s.message();
  }
  return "could not say \"" + messages.Text(id) + "\": " +
         (tried.empty() ? std::string("no sound output is set") : tried);
}

std::string SayConfigRefused(const std::string& config_path) {
  std::error_code ec;
  return SayBeforeExit(config_path, std::filesystem::exists(config_path, ec)
                                        ? access::MessageId::kConfigInvalid
                                        : access::MessageId::kConfigMissing);
}

}  // namespace idog::app
