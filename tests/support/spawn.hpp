// Starting a program for an end-to-end test: stdin and stdout on /dev/null, stderr into a file
// (truncated or appended), found on PATH when the name has no slash. -1 when it cannot start.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace idog::testing {

pid_t SpawnWithLog(const std::vector<std::string>& argv, const std::string& stderr_path,
                   bool append = false);
// Waits for it; its exit status, or -1 when a signal ended it.
int WaitExit(pid_t pid);

}  // namespace idog::testing
