// The live view's page (app/view/page/: HTML, CSS, script), built into the binary so that the
// robot needs no network and no CDN (the files are turned into page_files.cpp at build time).
#pragma once

#include <optional>
#include <string_view>

namespace idog::app::view {

struct PageFile {
  std::string_view body;
  const char* content_type;
};

// The file served at `target` ("/", "/app.js", "/style.css"), or none.
std::optional<PageFile> FindPageFile(std::string_view target);

}  // namespace idog::app::view
