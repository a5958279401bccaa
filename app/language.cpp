#include "app/language.hpp"

#include <algorithm>
#include <system_error>

#include "app/paths.hpp"

namespace idog::app {

std::filesystem::path LanguageDir() { return DataDir() / "lang"; }

std::vector<std::string> Languages() {
  std::vector<std::string> all = {"en"};
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(LanguageDir(), ec)) {
    const std::filesystem::path& p = entry.path();
    if (p.extension() != ".toml") continue;
    const std::string name = p.stem().string();
    if (std::find(all.begin(), all.end(), name) == all.end()) all.push_back(name);
  }
  std::sort(all.begin() + 1, all.end());
  return all;
}

std::string LanguageProblem(const std::string& language) {
  const std::vector<std::string> all = Languages();
  if (std::find(all.begin(), all.end(), language) != all.end()) return "";
  std::string list;
  for (const std::string& l : all) list += (list.empty() ? "\"" : ", \"") + l + "\"";
  return "iDog has no sentences in \"" + language + "\" (no " +
         (LanguageDir() / (language + ".toml")).string() + "); it speaks " + list;
}

CatalogueLoad LoadCatalogue(const std::string& language, const std::string& messages_file) {
  CatalogueLoad load;
  if (!language.empty() && language != "en") {
    std::vector<access::MessageId> set;
    load.errors =
        load.catalogue.LoadOverrides((LanguageDir() / (language + ".toml")).string(), &set);
    for (const access::MessageId id : access::AllMessages()) {
      if (std::find(set.begin(), set.end(), id) == set.end()) {
        load.missing.push_back(access::Name(id));
      }
    }
  }
  if (!messages_file.empty()) {
    for (std::string& e : load.catalogue.LoadOverrides(messages_file)) {
      load.errors.push_back(std::move(e));
    }
  }
  return load;
}

}  // namespace idog::app
