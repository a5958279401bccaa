// `idog config check FILE`: validates a config file and lists every problem.
#pragma once

#include <iosfwd>
#include <string>

namespace idog::app {

// 0 when the file is valid, 2 when it is not (every error on `err`).
int RunConfigCheck(const std::string& path, std::ostream& out, std::ostream& err);

}  // namespace idog::app
