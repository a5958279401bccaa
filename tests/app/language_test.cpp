// The languages iDog speaks (app/language.hpp): every sentence from the language's catalogue,
// the catalogues complete, a wrong line costing only that line, and the simulated demo heard
// in Spanish and German with no English in it.
#include "app/language.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "accessibility/guide_voice.hpp"
#include "app/commands/sim_runner.hpp"
#include "app/config.hpp"
#include "app/paths.hpp"
#include "devices/sim/scenario.hpp"

namespace idog::app {
namespace {

#ifdef IDOG_SANITIZED
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

using access::MessageCatalogue;
using access::MessageId;

std::map<std::string, std::string> ReadLines(const std::filesystem::path& file) {
  std::map<std::string, std::string> lines;
  MessageCatalogue probe = MessageCatalogue::English();
  std::vector<MessageId> set;
  EXPECT_TRUE(probe.LoadOverrides(file.string(), &set).empty()) << file;
  for (const MessageId id : set) lines[access::Name(id)] = probe.Text(id);
  return lines;
}

MessageCatalogue Language(const std::string& language) {
  const CatalogueLoad load = LoadCatalogue(language, "");
  EXPECT_TRUE(load.errors.empty()) << language << ": " << load.errors.front();
  EXPECT_TRUE(load.missing.empty()) << language << " leaves out " << load.missing.front();
  return load.catalogue;
}

std::string Escape(const std::string& text) {
  static const std::regex special(R"([.^$|()\[\]{}*+?\\])");
  return std::regex_replace(text, special, R"(\$&)");
}

std::string Alternatives(const MessageCatalogue& m, const std::vector<MessageId>& ids) {
  std::string alt;
  for (const MessageId id : ids) alt += (alt.empty() ? "" : "|") + Escape(m.Text(id));
  return "(?:" + alt + ")";
}

// Whether a line iDog said is the catalogue's: one or more of its sentences, each filled with
// what iDog fills it with (a reason's words, a device's name, a number written the language's
// way, the speed in its words, a caregiver's place name, another of its sentences).
class CatalogueSpeech {
 public:
  explicit CatalogueSpeech(const MessageCatalogue& m) {
    std::vector<MessageId> reasons, devices;
    for (const MessageId id : access::AllMessages()) {
      const std::string name = access::Name(id);
      if (name.rfind("reason_", 0) == 0) reasons.push_back(id);
      if ((name.rfind("device_", 0) == 0 && m.Text(id).find('{') == std::string::npos) ||
          name.rfind("check_", 0) == 0) {
        devices.push_back(id);
      }
    }
    const std::string number = "[0-9]+(?:" + Escape(m.Text(MessageId::kDecimalMark)) + "[0-9]+)?";
    const std::string device = Alternatives(m, devices);
    std::string speed = Escape(m.Text(MessageId::kSpeedWords));
    const std::string value = Escape("{value}");
    if (const std::size_t v = speed.find(value); v != std::string::npos) {
      speed.replace(v, value.size(), number);
    }
    const std::map<std::string, std::string> fills = {
        {"reason", Alternatives(m, reasons)},
        {"device", device},
        {"devices", device + "(?:, " + device + ")+"},
        {"speed", speed},
        {"value", number},
        {"metres", "[0-9]+"},
        {"percent", "[0-9]+"},
        {"index", "[0-9]+"},
        {"count", "[0-9]+"},
        {"place", ".+"},
        {"list", ".+"},
        {"last", ".+"},
    };
    for (const MessageId id : access::AllMessages()) {
      const std::string& text = m.Text(id);
      Sentence s;
      std::string pattern;
      std::size_t at = 0;
      for (std::size_t open = text.find('{'); open != std::string::npos;
           open = text.find('{', at)) {
        const std::size_t close = text.find('}', open);
        pattern += Escape(text.substr(at, open - at));
        const std::string name = text.substr(open + 1, close - open - 1);
        if (const auto f = fills.find(name); f != fills.end()) {
          pattern += f->second;
        } else {  // {state}, {battery}, {detail}: sentences of the catalogue themselves.
          pattern += "(.*)";
          ++s.nested;
        }
        at = close + 1;
      }
      pattern += Escape(text.substr(at));
      s.pattern = std::regex(pattern);
      sentences_.push_back(std::move(s));
    }
  }

  // One line as said: a sentence, or several joined by spaces.
  bool Speech(const std::string& line) const {
    if (line.empty()) return false;
    if (One(line)) return true;
    for (std::size_t i = line.find(' '); i != std::string::npos; i = line.find(' ', i + 1)) {
      if (One(line.substr(0, i)) && Speech(line.substr(i + 1))) return true;
    }
    return false;
  }

 private:
  struct Sentence {
    std::regex pattern;
    int nested = 0;
  };

  bool One(const std::string& text) const {
    // A sentence that begins with what fills it begins with a capital (MessageCatalogue::Format).
    std::string lowered = text;
    if (!lowered.empty() && lowered[0] >= 'A' && lowered[0] <= 'Z') {
      lowered[0] = static_cast<char>(lowered[0] - 'A' + 'a');
    }
    for (const Sentence& s : sentences_) {
      for (const std::string* t : std::vector<const std::string*>{&text, &lowered}) {
        std::smatch match;
        if (!std::regex_match(*t, match, s.pattern)) continue;
        bool nested = true;
        for (std::size_t g = 1; g < match.size() && nested; ++g) {
          nested = match[g].length() == 0 || Speech(match[g].str());
        }
        if (nested) return true;
      }
    }
    return false;
  }

  std::vector<Sentence> sentences_;
};

TEST(Languages, EnglishSpanishAndGermanAreShipped) {
  const std::vector<std::string> all = Languages();
  for (const char* l : {"en", "es", "de"}) {
    EXPECT_NE(std::find(all.begin(), all.end(), l), all.end()) << l;
    EXPECT_EQ(LanguageProblem(l), "");
  }
  const std::string why = LanguageProblem("klingon");
  EXPECT_NE(why.find("\"klingon\""), std::string::npos) << why;
  EXPECT_NE(why.find("\"es\""), std::string::npos) << why;
}

TEST(Languages, TheTemplateIsEveryMessageInItsEnglish) {
  const std::map<std::string, std::string> lines = ReadLines(LanguageDir() / "en.toml");
  const MessageCatalogue english = MessageCatalogue::English();
  EXPECT_EQ(lines.size(), access::AllMessages().size());
  for (const MessageId id : access::AllMessages()) {
    const auto line = lines.find(access::Name(id));
    ASSERT_NE(line, lines.end()) << access::Name(id) << " is not in the template";
    EXPECT_EQ(line->second, english.Text(id)) << access::Name(id);
  }
}

TEST(Languages, SpanishAndGermanHaveEveryMessageInTheirOwnWords) {
  const MessageCatalogue english = MessageCatalogue::English();
  for (const char* l : {"es", "de"}) {
    const std::map<std::string, std::string> lines =
        ReadLines(LanguageDir() / (std::string(l) + ".toml"));
    EXPECT_EQ(lines.size(), access::AllMessages().size()) << l;
    for (const MessageId id : access::AllMessages()) {
      const auto line = lines.find(access::Name(id));
      ASSERT_NE(line, lines.end()) << l << " leaves out " << access::Name(id);
      if (id != MessageId::kDecimalMark) {
        EXPECT_NE(line->second, english.Text(id)) << l << ": " << access::Name(id);
      }
      // The placeholders the English fills, no others (LoadOverrides refuses those).
      for (const std::string& p : access::Placeholders(line->second)) {
        const std::vector<std::string> has = access::Placeholders(english.Text(id));
        EXPECT_NE(std::find(has.begin(), has.end(), p), has.end()) << l << ": " << p;
      }
    }
  }
}

TEST(Languages, AWrongLineCostsThatLineOnly) {
  MessageCatalogue m = Language("es");
  std::vector<MessageId> set;
  const std::vector<std::string> errors = m.ParseOverrides(
      "guiding = \"Vamos.\"\nstoped = \"Alto.\"\nwhy = \"Porque {reasn}.\"\npaused = 3\n",
      "own.toml", &set);
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_NE(errors[0].find("own.toml:2: 'stoped' is not a message name"), std::string::npos)
      << errors[0];
  EXPECT_NE(errors[1].find("own.toml:3: 'why' has {reasn}"), std::string::npos) << errors[1];
  EXPECT_NE(errors[1].find("{reason}"), std::string::npos) << errors[1];
  EXPECT_NE(errors[2].find("own.toml:4: 'paused'"), std::string::npos) << errors[2];
  ASSERT_EQ(set, std::vector<MessageId>{MessageId::kGuiding});
  EXPECT_EQ(m.Text(MessageId::kGuiding), "Vamos.");                     // The good line counts.
  EXPECT_EQ(m.Text(MessageId::kStopped), "Parado.");                    // The rest: the language's.
  EXPECT_EQ(m.Text(MessageId::kWhy), "Me he parado porque {reason}.");  // Not the broken line.
}

TEST(Languages, NumbersReasonsAndDevicesAreSaidInTheLanguage) {
  const MessageCatalogue en = MessageCatalogue::English(), es = Language("es"), de = Language("de");
  EXPECT_EQ(en.Number(0.40, 2), "0.4");
  EXPECT_EQ(en.Number(0.35, 2), "0.35");
  EXPECT_EQ(en.Number(1.0, 2), "1");
  EXPECT_EQ(es.Number(0.35, 2), "0,35");
  EXPECT_EQ(de.Number(0.4, 2), "0,4");
  EXPECT_EQ(access::SpeedSetting::Words(0.35, de), "0,35 Meter pro Sekunde");
  EXPECT_EQ(access::SpeedSetting::Words(0.4, en), "0.4 metres a second");
  EXPECT_EQ(access::ReasonWords(nav::GuideReason::kUserStop, de),
            "Sie mich gebeten haben anzuhalten");
  EXPECT_EQ(
      es.Format(MessageId::kWhy, {{"reason", access::ReasonWords(nav::GuideReason::kBlocked, es)}}),
      "Me he parado porque el camino está bloqueado.");
  // A sentence that begins with a device's name begins with a capital; a list's words do not.
  EXPECT_EQ(
      de.Format(MessageId::kDeviceNotAnswering, {{"device", de.Text(MessageId::kDeviceLaser)}}),
      "Der Laser antwortet nicht. Prüfen Sie das Kabel.");
  EXPECT_EQ(
      es.Format(MessageId::kTestMode, {{"device", es.List({es.Text(MessageId::kDeviceCamera),
                                                           es.Text(MessageId::kDeviceLaser)})}}),
      "Modo de prueba. En simulación: la cámara y el láser. Las ruedas del robot no deben "
      "tocar el suelo.");
  EXPECT_EQ(en.List({"a", "b", "c"}), "a, b and c");
  // The English stays the log's and the JSON's language.
  EXPECT_EQ(access::ReasonWords(nav::GuideReason::kUserStop), "you asked me to stop");
}

TEST(Languages, TheConfigChoosesTheLanguageAndItsVoice) {
  const ConfigLoad es = ParseConfig("[audio]\nlanguage = \"es\"\n", "es.toml");
  ASSERT_TRUE(es.config) << es.errors.front();
  EXPECT_EQ(es.config->audio.language, "es");
  EXPECT_EQ(es.config->audio.voice.voice, "es");
  EXPECT_TRUE(es.notes.empty());
  const ConfigLoad latin =
      ParseConfig("[audio]\nlanguage = \"es\"\nvoice = \"es-419\"\n", "l.toml");
  ASSERT_TRUE(latin.config) << latin.errors.front();
  EXPECT_EQ(latin.config->audio.voice.voice, "es-419");
  const ConfigLoad none = ParseConfig("[audio]\nlanguage = \"tlh\"\n", "k.toml");
  ASSERT_FALSE(none.config);
  ASSERT_EQ(none.errors.size(), 1u);
  EXPECT_NE(none.errors[0].find("k.toml:2:"), std::string::npos) << none.errors[0];
  EXPECT_NE(none.errors[0].find("'audio.language'"), std::string::npos) << none.errors[0];
  EXPECT_NE(none.errors[0].find("it speaks \"en\""), std::string::npos) << none.errors[0];
}

TEST(Languages, ACaregiversOwnWordsGoOverTheLanguageAndAreChecked) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "idog-language-test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "own.toml") << "ready = \"Listo, Pedro.\"\nredy = \"x\"\n";
  const ConfigLoad bad = ParseConfig("[audio]\nlanguage = \"es\"\nmessages = \"own.toml\"\n",
                                     (dir / "c.toml").string(), dir);
  ASSERT_FALSE(bad.config);
  ASSERT_EQ(bad.errors.size(), 1u);
  EXPECT_NE(bad.errors[0].find("'audio.messages'"), std::string::npos) << bad.errors[0];
  EXPECT_NE(bad.errors[0].find("'redy' is not a message name"), std::string::npos) << bad.errors[0];
  std::ofstream(dir / "own.toml") << "ready = \"Listo, Pedro.\"\n";
  const ConfigLoad good = ParseConfig("[audio]\nlanguage = \"es\"\nmessages = \"own.toml\"\n",
                                      (dir / "c.toml").string(), dir);
  ASSERT_TRUE(good.config) << good.errors.front();
  const CatalogueLoad c = LoadCatalogue(good.config->audio.language, good.config->audio.messages);
  EXPECT_EQ(c.catalogue.Text(MessageId::kReady), "Listo, Pedro.");
  EXPECT_EQ(c.catalogue.Text(MessageId::kGuiding), "Guiando.");
  std::filesystem::remove_all(dir);
}

// The demo (the shipped default's simulated corridor) and the scenarios that make iDog say the
// most kinds of sentence, run in the language: every line said is the language's own.
struct Heard {
  std::vector<std::string> lines;
};

Heard RunIn(const std::string& language) {
  Config config = SimDefaultConfig();
  config.audio.language = language;
  Heard heard;
  // Under the sanitizers (ten times slower) the demo and the blocked corridor only.
  std::vector<std::string> files = {"straight_offset.toml", "blocked_corridor.toml"};
  if (!kSanitized) files.push_back("box_in_middle.toml");  // Going round, single file.
  if (!kSanitized &&
      std::filesystem::exists(DataDir() / "config/scenarios/go_intel_south_to_north.toml")) {
    files.push_back("go_intel_south_to_north.toml");  // Places, routes, turns, arrival.
  }
  for (const std::string& file : files) {
    auto load = devices::sim::LoadScenario((DataDir() / "config/scenarios" / file).string());
    if (!load.scenario) {
      ADD_FAILURE() << file << ": " << load.errors.front();
      continue;
    }
    devices::sim::Scenario& sc = *load.scenario;
    if (file == "straight_offset.toml") {  // The user asks: faster, slower, status, why.
      for (const auto& [t, button, gesture] :
           std::vector<std::tuple<double, const char*, const char*>>{{6, "up", "click1"},
                                                                     {9, "down", "click1"},
                                                                     {12, "up", "hold1"},
                                                                     {18, "main", "click2"}}) {
        devices::sim::ScriptedPress p;
        p.t_s = t;
        p.button = button;
        p.gesture = gesture;
        sc.presses.push_back(p);
      }
    }
    if (file == "blocked_corridor.toml") {  // "Why did you stop?" once it is blocked.
      devices::sim::ScriptedPress p;
      p.t_s = sc.duration_s - 4;
      p.gesture = "click2";
      sc.presses.push_back(p);
    }
    const SimResult r = RunScenario(sc, config);
    for (const auto& s : r.speech) heard.lines.push_back(s.text);
  }
  return heard;
}

TEST(Languages, TheDemoHeardInEnglishIsTheEnglishCatalogue) {
  const CatalogueSpeech english(MessageCatalogue::English());
  const Heard heard = RunIn("en");
  EXPECT_GE(heard.lines.size(), kSanitized ? 8u : 12u);
  for (const std::string& line : heard.lines) EXPECT_TRUE(english.Speech(line)) << line;
  // The matcher is no yes-man.
  EXPECT_FALSE(english.Speech("Stopped because of gremlins."));
  EXPECT_FALSE(english.Speech("Faster, 0,4 metres a second."));
  EXPECT_FALSE(english.Speech("I stopped because you asked me to stop. Bye."));
}

TEST(Languages, TheDemoInSpanishAndGermanSaysNoEnglish) {
  const CatalogueSpeech english(MessageCatalogue::English());
  // Under the sanitizers one language runs the demo (69 s there): the same code says both.
  const std::vector<const char*> languages =
      kSanitized ? std::vector<const char*>{"de"} : std::vector<const char*>{"es", "de"};
  for (const char* language : languages) {
    const CatalogueSpeech own(Language(language));
    const Heard heard = RunIn(language);
    std::set<std::string> distinct(heard.lines.begin(), heard.lines.end());
    EXPECT_GE(distinct.size(), kSanitized ? 7u : 10u) << language;
    bool said_why = false, said_speed = false;
    for (const std::string& line : heard.lines) {
      EXPECT_TRUE(own.Speech(line)) << language << ": \"" << line << "\" is not its catalogue's";
      EXPECT_FALSE(english.Speech(line)) << language << ": \"" << line << "\" is English";
      said_why = said_why ||
                 line.find(language == std::string("es") ? "porque" : "weil") != std::string::npos;
      said_speed = said_speed || line.find(language == std::string("es")
                                               ? "metros por segundo"
                                               : "Meter pro Sekunde") != std::string::npos;
    }
    EXPECT_TRUE(said_why) << language;
    EXPECT_TRUE(said_speed) << language;
  }
}

}  // namespace
}  // namespace idog::app
