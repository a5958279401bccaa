// Reading a file a caregiver names (a scenario, a message file, a key) whole, with its bounds
// first: a regular file (not a device, a pipe or a folder, which could hang the reader or fill
// memory: "/dev/zero") of at most `max_bytes`. The reason in *why otherwise, naming the path.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace idog::devices {

std::optional<std::string> ReadSmallFile(const std::string& path, std::uintmax_t max_bytes,
                                         const std::string& what, std::string* why);
// The same checks without reading: "" when the file is usable, else the reason. A file that does
// not exist is usable here when `may_be_missing` (it is looked for again where it is used).
std::string SmallFileProblem(const std::string& path, std::uintmax_t max_bytes,
                             const std::string& what, bool may_be_missing);

}  // namespace idog::devices
