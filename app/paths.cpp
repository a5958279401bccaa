#include "app/paths.hpp"

#include <cstdlib>
#include <system_error>

namespace idog::app {
namespace fs = std::filesystem;
namespace {

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::string(v) : std::string();
}

fs::path ProgramFile() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe;
}

// The program lies inside the build tree it was built in (a developer's build, the tests).
bool RunFromBuildTree(const fs::path& exe) {
  if (exe.empty()) return false;
  std::error_code ec;
  const fs::path build = fs::weakly_canonical(IDOG_BUILD_DIR, ec);
  if (ec || build.empty()) return false;
  const fs::path rel = exe.lexically_relative(build);
  return !rel.empty() && *rel.begin() != "..";
}

fs::path FindDataDir() {
  if (const std::string env = Env("IDOG_DATA_DIR"); !env.empty()) return env;
  const fs::path exe = ProgramFile();
  if (RunFromBuildTree(exe)) return IDOG_SOURCE_DIR;
  std::error_code ec;
  if (!exe.empty()) {
    const fs::path beside = (exe.parent_path() / IDOG_DATA_RELPATH).lexically_normal();
    if (fs::is_directory(beside / "config", ec)) return beside;
  }
  return IDOG_DATA_INSTALL_DIR;
}

fs::path FindStateDir() {
  if (RunFromBuildTree(ProgramFile())) return fs::path(IDOG_SOURCE_DIR) / "out";
  // systemd's StateDirectory= may list several, separated by colons: the first is iDog's.
  if (std::string env = Env("STATE_DIRECTORY"); !env.empty()) {
    env = env.substr(0, env.find(':'));
    if (!env.empty()) return env;
  }
  if (const std::string xdg = Env("XDG_STATE_HOME"); !xdg.empty() && xdg.front() == '/')
    return fs::path(xdg) / "idog";
  if (const std::string home = Env("HOME"); !home.empty() && home.front() == '/')
    return fs::path(home) / ".local/state/idog";
  return "/var/lib/idog";
}

}  // namespace

const fs::path& DataDir() {
  static const fs::path dir = FindDataDir();
  return dir;
}

const fs::path& StateDir() {
  static const fs::path dir = FindStateDir();
  return dir;
}

std::string DefaultConfigPath(const fs::path& system_dir) {
  std::error_code ec;
  fs::path user;
  if (const std::string xdg = Env("XDG_CONFIG_HOME"); !xdg.empty() && xdg.front() == '/') {
    user = fs::path(xdg) / "idog/idog.toml";
  } else if (const std::string home = Env("HOME"); !home.empty() && home.front() == '/') {
    user = fs::path(home) / ".config/idog/idog.toml";
  }
  if (!user.empty() && fs::exists(user, ec)) return user.string();
  if (const fs::path sys = system_dir / "idog.toml"; fs::exists(sys, ec)) return sys.string();
  return (DataDir() / "config/idog.toml").string();
}

std::string ResolveFrom(const fs::path& folder, const std::string& path) {
  if (path.empty() || folder.empty() || fs::path(path).is_absolute()) return path;
  return (folder / path).lexically_normal().string();
}

std::string ResolveSoundOutput(const fs::path& folder, const std::string& output) {
  if (output.rfind("wav:", 0) != 0) return output;
  return "wav:" + ResolveFrom(folder, output.substr(4));
}

}  // namespace idog::app
