// Where iDog finds what it ships (the earcons, the default config, the scenarios) and where it
// writes what it makes unasked, found from the program's own place and never from the folder it
// was started in: a caregiver runs it from /, systemd from anywhere.
#pragma once

#include <filesystem>
#include <string>

namespace idog::app {

// The shipped data (config/, sounds/): $IDOG_DATA_DIR when set; the source tree for a program
// run from its build tree (a developer's); else share/idog beside the program's bin/ (any
// install prefix, a Debian package, a copied tree); else the folder the build was configured
// to install into.
const std::filesystem::path& DataDir();

// A writable folder for what iDog writes when the config names no place (the speech WAV when
// there is no sound card): systemd's $STATE_DIRECTORY (StateDirectory=idog), else
// $XDG_STATE_HOME/idog, else ~/.local/state/idog; for a developer's build, the source tree's
// out/. Not made here: the writer makes it when it writes.
const std::filesystem::path& StateDir();

// The config `idog run`, `idog selftest` and `idog daemon` use when none is named: the first
// that exists of $XDG_CONFIG_HOME/idog/idog.toml (~/.config/idog/idog.toml), the system's
// /etc/idog/idog.toml, and the shipped default (DataDir()/config/idog.toml, the simulated
// world). `system_dir` stands for /etc/idog (tests).
std::string DefaultConfigPath(const std::filesystem::path& system_dir = "/etc/idog");

// A path as written in a file in `folder`: unchanged when it is empty or absolute (or `folder`
// is empty), else `folder`/path. A "wav:PATH" sound output keeps its "wav:".
std::string ResolveFrom(const std::filesystem::path& folder, const std::string& path);
std::string ResolveSoundOutput(const std::filesystem::path& folder, const std::string& output);

}  // namespace idog::app
