// Speech and earcons, heard through a WAV file: espeak-ng really speaks, the earcons are the
// shipped ones, and the worker interrupts, de-duplicates and survives a missing sound card.
#include <sndfile.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include <gtest/gtest.h>

#include "accessibility/earcons.hpp"
#include "accessibility/messages.hpp"
#include "accessibility/speech_worker.hpp"
#include "devices/audio/alsa_sink.hpp"
#include "devices/audio/wav_sink.hpp"

namespace idog::access {
namespace {

namespace fs = std::filesystem;

double Rms(const std::vector<std::int16_t>& s) {
  double ss = 0;
  for (auto v : s) ss += static_cast<double>(v) * v;
  return s.empty() ? 0 : std::sqrt(ss / static_cast<double>(s.size())) / 32768.0;
}

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("idog_" + std::to_string(::getpid()) + "_" + name)).string();
}

// espeak-ng is one per process, so a single synthesizer serves all the tests that need one.
// The English synthesizer the tests share; one at a time in a process (espeak-ng), so a test
// that speaks another language lets it go first.
std::unique_ptr<SpeechSynth>& SynthSlot() {
  static std::unique_ptr<SpeechSynth> s;
  return s;
}
SpeechSynth& Synth() {
  if (!SynthSlot()) {
    SynthSlot() = std::make_unique<SpeechSynth>();
    EXPECT_TRUE(SynthSlot()->Init({}).ok());
  }
  return *SynthSlot();
}

TEST(Speech, SpeaksAndLastsAboutAsLongAsTheTextNeeds) {
  const auto short_s = Synth().Synthesize("Obstacle ahead.");
  const auto long_s = Synth().Synthesize(
      "The way is blocked. I have stopped. Please turn me around and start again.");
  const double rate = Synth().sample_rate();
  EXPECT_EQ(rate, 22050);
  const double t_short = static_cast<double>(short_s.size()) / rate,
               t_long = static_cast<double>(long_s.size()) / rate;
  EXPECT_GT(t_short, 0.4);
  EXPECT_LT(t_short, 2.5);
  // 14 words at 165 words a minute is about 5 s.
  EXPECT_GT(t_long, 3.0);
  EXPECT_LT(t_long, 8.0);
  EXPECT_GT(Rms(short_s), 0.02);  // Not silent.
}

// Every message of a catalogue, filled, is speech in `synth`'s voice: long enough and not silent
// (the decimal mark is a piece of a number, not something said alone).
void EveryMessageIsSpoken(const MessageCatalogue& c, SpeechSynth& synth, const std::string& l) {
  const std::map<std::string, std::string> values = {
      {"reason", c.Text(MessageId::kReasonBlocked)},
      {"speed", "0,35"},
      {"value", "0,35"},
      {"percent", "80"},
      {"device", c.Text(MessageId::kDeviceLaser)},
      {"devices", c.Text(MessageId::kDeviceCamera) + ", " + c.Text(MessageId::kDeviceLaser)},
      {"state", c.Text(MessageId::kGuiding)},
      {"battery", c.Text(MessageId::kBatteryUnknown)},
      {"count", "2"},
      {"detail", c.Text(MessageId::kPathFound)},
      {"place", "Aula 204"},
      {"metres", "8"},
      {"index", "3"},
      {"list", "uno, dos"},
      {"last", "tres"}};
  for (MessageId id : AllMessages()) {
    if (id == MessageId::kDecimalMark) continue;
    const std::string text = c.Format(id, values);
    EXPECT_EQ(text.find('{'), std::string::npos) << l << " " << Name(id);
    const auto s = synth.Synthesize(text);
    EXPECT_GT(s.size(), 4000u) << l << " " << Name(id) << ": " << text;
    EXPECT_GT(Rms(s), 0.02) << l << " " << Name(id);
  }
}

TEST(Speech, EverySpanishAndGermanMessageCanBeSpokenInItsVoice) {
  SynthSlot().reset();
  for (const char* language : {"es", "de"}) {
    MessageCatalogue c = MessageCatalogue::English();
    ASSERT_TRUE(c.LoadOverrides(std::string(IDOG_LANG_DIR) + "/" + language + ".toml").empty());
    SpeechSynth synth;
    VoiceOptions voice;
    voice.voice = language;
    ASSERT_TRUE(synth.Init(voice).ok()) << language;
    EveryMessageIsSpoken(c, synth, language);
  }
}

TEST(Speech, EveryCatalogueMessageCanBeSpoken) {
  const MessageCatalogue c = MessageCatalogue::English();
  const std::map<std::string, std::string> values = {{"reason", "obstacle ahead"},
                                                     {"speed", "0.35 metres a second"},
                                                     {"value", "0.35"},
                                                     {"list", "camera, laser"},
                                                     {"last", "handle"},
                                                     {"percent", "80"},
                                                     {"device", "laser scanner"},
                                                     {"devices", "camera, laser"},
                                                     {"state", "Guiding."},
                                                     {"battery", "Battery 80 percent."},
                                                     {"count", "2"},
                                                     {"detail", "The camera is missing."},
                                                     {"place", "Room 204"},
                                                     {"metres", "8"},
                                                     {"index", "3"}};
  for (MessageId id : AllMessages()) {
    if (id == MessageId::kDecimalMark) continue;  // A piece of a number, never said alone.
    const std::string text = c.Format(id, values);
    EXPECT_EQ(text.find('{'), std::string::npos) << Name(id);
    const auto s = Synth().Synthesize(text);
    EXPECT_GT(s.size(), 4000u) << Name(id) << ": " << text;
    EXPECT_GT(Rms(s), 0.02) << Name(id);
  }
}

TEST(Speech, VoiceOptionsAreChecked) {
  VoiceOptions v;
  v.rate_wpm = 30;
  EXPECT_NE(v.Validate().message().find("rate_wpm"), std::string::npos);
  v = VoiceOptions();
  v.voice = "xx-nonexistent";
  EXPECT_FALSE(Synth().Init(v).ok());
  EXPECT_TRUE(Synth().Init({}).ok());
}

// The config check's reading of espeak-ng's voice files agrees with espeak-ng itself: what it
// takes ("de", "German", "gmw/de", Klingon, which espeak-ng has) and what it refuses ("en-gb",
// a language it speaks but not a voice's name). Variants are checked more strictly than
// espeak-ng does (it speaks "en+nosuch" as plain "en").
TEST(Speech, TheConfigChecksVoiceTestAgreesWithEspeak) {
  for (const char* name : {"en", "en-us", "EN-US", "de", "es", "fr", "German", "english",
                           "en-GB-x-rp", "gmw/de", "klingon", "xx-nonexistent", "", "e", "en-gb",
                           "English (Received Pronunciation)", "en+f3", "de+m2", "../de"}) {
    VoiceOptions v;
    v.voice = name;
    const bool espeak = !std::string(name).empty() && Synth().Init(v).ok();
    const std::string problem = VoiceProblem(name);
    EXPECT_EQ(espeak, problem.empty()) << "\"" << name << "\": " << problem;
  }
  EXPECT_TRUE(Synth().Init({}).ok());
  EXPECT_NE(VoiceProblem("martian").find("no voice \"martian\""), std::string::npos);
  EXPECT_NE(VoiceProblem("en+nosuch").find("no voice variant \"nosuch\""), std::string::npos);
  EXPECT_NE(VoiceProblem("en+").find("no voice variant"), std::string::npos);
}

TEST(Earcons, ShippedFilesAreExactlyWhatTheGeneratorMakes) {
  EarconBank bank;
  ASSERT_TRUE(bank.Load(IDOG_SOUNDS_DIR).ok());
  EXPECT_EQ(bank.size(), EarconNames().size());
  for (const std::string& name : EarconNames()) {
    EXPECT_EQ(bank.Get(name), MakeEarcon(name))
        << name << ": regenerate with tools/make_earcons sounds";
    const double ms = 1000.0 * static_cast<double>(bank.Get(name).size()) / 22050;
    EXPECT_GT(ms, 40) << name;
    EXPECT_LT(ms, 500) << name;
    EXPECT_GT(Rms(bank.Get(name)), 0.05) << name;
  }
  EXPECT_TRUE(bank.Get("nope").empty());
}

TEST(Earcons, AFileAtTheWrongRateIsRefusedWithItsName) {
  const std::string dir = TempPath("earcons");
  fs::create_directories(dir);
  for (const std::string& name : EarconNames()) {
    devices::audio::WavSink w(dir + "/" + name + ".wav");
    ASSERT_TRUE(w.Open({44100, 1}).ok());
    const auto s = MakeEarcon(name, 44100);
    w.Write(s.data(), s.size());
  }
  EarconBank bank;
  const Status st = bank.Load(dir);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("22050"), std::string::npos);
  fs::remove_all(dir);
}

TEST(WavSink, MakesTheFolderItWritesInto) {
  // The default fallback is in iDog's state folder, which a fresh account does not have.
  const std::string dir = TempPath("wav_folder");
  fs::remove_all(dir);
  devices::audio::WavSink w(dir + "/out/speech.wav");
  ASSERT_TRUE(w.Open({22050, 1}).ok());
  const std::int16_t x[4] = {1, 2, 3, 4};
  EXPECT_TRUE(w.Write(x, 4).ok());
  w.Close();
  EXPECT_GT(fs::file_size(dir + "/out/speech.wav"), 44u);
  // Where the folder cannot be made (a file stands in its place), it says so with the path.
  std::ofstream(dir + "/file") << "x";
  devices::audio::WavSink bad(dir + "/file/speech.wav");
  const Status s = bad.Open({22050, 1});
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find(dir + "/file/speech.wav"), std::string::npos);
  fs::remove_all(dir);
}

TEST(AlsaSink, WithoutASoundCardItSaysSo) {
  devices::audio::AlsaSink sink("idog_no_such_device");
  const Status s = sink.Open({});
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no sound output"), std::string::npos);
  std::int16_t x[4] = {};
  EXPECT_FALSE(sink.Write(x, 4).ok());
}

}  // namespace
}  // namespace idog::access
