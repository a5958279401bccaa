#include "devices/common/small_file.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace idog::devices {

namespace fs = std::filesystem;

std::string SmallFileProblem(const std::string& path, std::uintmax_t max_bytes,
                             const std::string& what, bool may_be_missing) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) {
    return may_be_missing ? "" : path + ": cannot open the " + what + ": it does not exist";
  }
  if (!fs::is_regular_file(status)) {
    return path + ": the " + what + " must be a file; this is " +
           (fs::is_directory(status) ? "a folder" : "a device, a pipe or a socket");
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) return path + ": cannot read the " + what;
  if (size > max_bytes) {
    return path + ": the " + what + " is " + std::to_string(size) + " bytes; at most " +
           std::to_string(max_bytes) + " are allowed";
  }
  return "";
}

std::optional<std::string> ReadSmallFile(const std::string& path, std::uintmax_t max_bytes,
                                         const std::string& what, std::string* why) {
  if (std::string p = SmallFileProblem(path, max_bytes, what, false); !p.empty()) {
    *why = std::move(p);
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *why = path + ": cannot open the " + what;
    return std::nullopt;
  }
  // Read no more than the bound even if the file grew since it was measured.
  std::string text(static_cast<std::size_t>(max_bytes) + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) {
    *why = path + ": cannot read the " + what;
    return std::nullopt;
  }
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > max_bytes) {
    *why = path + ": the " + what + " is over " + std::to_string(max_bytes) + " bytes";
    return std::nullopt;
  }
  return text;
}

}  // namespace idog::devices
