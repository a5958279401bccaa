// Where iDog finds its data and its config, and how a config's relative paths are read: from
// the config's own folder, never from the folder iDog was started in.
#include "app/paths.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "app/config.hpp"

namespace idog::app {
namespace {
namespace fs = std::filesystem;

fs::path FreshDir(const char* name) {
  const fs::path d = fs::temp_directory_path() / (std::string("idog_paths_") + name + "_" +
                                                   std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Paths, ATestInTheBuildTreeTakesTheSourceTreesData) {
  // This program lies in the build tree: the developer's shipped files, not an install's.
  EXPECT_TRUE(fs::exists(DataDir() / "config/idog.toml")) << DataDir();
  EXPECT_TRUE(fs::exists(DataDir() / "sounds")) << DataDir();
  EXPECT_EQ(fs::weakly_canonical(DataDir() / "config"), fs::weakly_canonical(IDOG_CONFIG_DIR));
  EXPECT_EQ(StateDir(), DataDir() / "out");
  // The defaults a config leaves out are there, whatever folder this test started in.
  const Config c;
  EXPECT_TRUE(fs::path(c.audio.earcons).is_absolute()) << c.audio.earcons;
  EXPECT_TRUE(fs::is_directory(c.audio.earcons)) << c.audio.earcons;
  EXPECT_TRUE(fs::is_regular_file(c.sim.scenario)) << c.sim.scenario;
  EXPECT_EQ(c.audio.fallback, "wav:" + (StateDir() / "idog-speech.wav").string());
}

TEST(Paths, RelativeIsFromTheFolderAbsoluteAndWordsAsWritten) {
  EXPECT_EQ(ResolveFrom("/etc/idog", "scenarios/a.toml"), "/etc/idog/scenarios/a.toml");
  EXPECT_EQ(ResolveFrom("/etc/idog", "../share/a.toml"), "/etc/share/a.toml");
  EXPECT_EQ(ResolveFrom("/etc/idog", "/var/lib/idog/a"), "/var/lib/idog/a");
  EXPECT_EQ(ResolveFrom("/etc/idog", ""), "");
  EXPECT_EQ(ResolveFrom("", "a.toml"), "a.toml");
  EXPECT_EQ(ResolveSoundOutput("/etc/idog", "wav:said.wav"), "wav:/etc/idog/said.wav");
  EXPECT_EQ(ResolveSoundOutput("/etc/idog", "wav:/tmp/s.wav"), "wav:/tmp/s.wav");
  EXPECT_EQ(ResolveSoundOutput("/etc/idog", "default"), "default");
  EXPECT_EQ(ResolveSoundOutput("/etc/idog", "plughw:1,0"), "plughw:1,0");
}

TEST(Paths, TheConfigIsTheUsersThenTheSystemsThenTheShippedOne) {
  const fs::path d = FreshDir("find");
  const char* old_xdg = std::getenv("XDG_CONFIG_HOME");
  const std::string keep = old_xdg ? old_xdg : "";
  ::setenv("XDG_CONFIG_HOME", (d / "xdg").c_str(), 1);
  const fs::path system = d / "etc";
  // Neither: the shipped simulated world.
  EXPECT_EQ(DefaultConfigPath(system), (DataDir() / "config/idog.toml").string());
  fs::create_directories(system);
  std::ofstream(system / "idog.toml") << "[guide]\nautostart = true\n";
  EXPECT_EQ(DefaultConfigPath(system), (system / "idog.toml").string());
  fs::create_directories(d / "xdg/idog");
  std::ofstream(d / "xdg/idog/idog.toml") << "[guide]\nautostart = true\n";
  EXPECT_EQ(DefaultConfigPath(system), (d / "xdg/idog/idog.toml").string());
  if (old_xdg) {
    ::setenv("XDG_CONFIG_HOME", keep.c_str(), 1);
  } else {
    ::unsetenv("XDG_CONFIG_HOME");
  }
  fs::remove_all(d);
}

TEST(Paths, AConfigsRelativePathsAreFromItsOwnFolder) {
  const fs::path d = FreshDir("relative");
  fs::create_directories(d / "scenarios");
  fs::copy_file(fs::path(IDOG_CONFIG_DIR) / "scenarios/straight_offset.toml",
                d / "scenarios/mine.toml");
  std::ofstream(d / "words.toml") << "";
  // The earcons a folder up and back down (they must be there: config check loads them).
  fs::copy(fs::path(IDOG_CONFIG_DIR) / "../sounds", d / "my-sounds");
  const std::string earcons = "../" + d.filename().string() + "/my-sounds";
  std::ofstream(d / "idog.toml")
      << "[audio]\nsink = \"wav:said/speech.wav\"\nfallback = \"wav:/tmp/x.wav\"\n"
         "earcons = \"" +
             earcons + "\"\n[sim]\nscenario = \"scenarios/mine.toml\"\n";
  // Loaded from another folder than the config's: the paths are the config's.
  const fs::path was = fs::current_path();
  fs::current_path("/");
  const ConfigLoad load = LoadConfig((d / "idog.toml").string());
  fs::current_path(was);
  ASSERT_TRUE(load.config) << (load.errors.empty() ? "" : load.errors[0]);
  EXPECT_EQ(load.config->audio.sink, "wav:" + (d / "said/speech.wav").string());
  EXPECT_EQ(load.config->audio.fallback, "wav:/tmp/x.wav");
  EXPECT_EQ(load.config->audio.earcons, (d / "my-sounds").string());
  EXPECT_EQ(load.config->sim.scenario, (d / "scenarios/mine.toml").string());
  // A scenario the simulated robot would run that is not there is a mistake in the config,
  // said with where it was looked for; for a real robot it is not used.
  std::ofstream(d / "gone.toml") << "[sim]\nscenario = \"scenarios/gone.toml\"\n";
  const ConfigLoad gone = LoadConfig((d / "gone.toml").string());
  EXPECT_FALSE(gone.config);
  ASSERT_FALSE(gone.errors.empty());
  EXPECT_NE(gone.errors[0].find((d / "scenarios/gone.toml").string()), std::string::npos)
      << gone.errors[0];
  // Text with no folder (a test's, a pipe's) keeps what it says.
  const ConfigLoad text = ParseConfig("[audio]\nsink = \"wav:said.wav\"\n", "text.toml");
  ASSERT_TRUE(text.config);
  EXPECT_EQ(text.config->audio.sink, "wav:said.wav");
  fs::remove_all(d);
}

}  // namespace
}  // namespace idog::app
