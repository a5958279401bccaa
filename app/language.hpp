// The language iDog speaks: `[audio] language` chooses a catalogue of every sentence
// (DataDir()/lang/LANG.toml; English is built in, and lang/en.toml is its template) and, unless
// `[audio] voice` says otherwise, espeak-ng's voice of the same name. A caregiver's own
// `[audio] messages` file rewords any sentence over it. What a language file leaves out is
// said in English, message by message; `idog config check` names what is left out.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "accessibility/messages.hpp"

namespace idog::app {

std::filesystem::path LanguageDir();  // DataDir()/lang.
// The languages shipped: "en" and every LANG.toml in LanguageDir().
std::vector<std::string> Languages();
// "" when iDog speaks `language`, else why not (with the languages it speaks).
std::string LanguageProblem(const std::string& language);

struct CatalogueLoad {
  access::MessageCatalogue catalogue = access::MessageCatalogue::English();
  std::vector<std::string> errors;   // "FILE:LINE: ...", from the language's file and the own.
  std::vector<std::string> missing;  // Names the language's file leaves out (said in English).
};
CatalogueLoad LoadCatalogue(const std::string& language, const std::string& messages_file);

}  // namespace idog::app
