// Log lines with journald's priorities when the journal takes them (app/bus/journal.hpp), plain
// otherwise: the buffer, the stream's recognition, and the real program under JOURNAL_STREAM.
#include "app/bus/journal.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace idog::app {
namespace {

TEST(Journal, EachLineBeginsWithItsPriorityAndAListWithItsFirstLines) {
  std::ostringstream to;
  {
    JournalBuffer buffer(to.rdbuf());
    std::ostream log(&buffer);
    log << "idog: started" << std::endl;
    log << "<3>idog: the config has errors:\n  first\n  second\n";
    log << "<4>robot: stopped the base" << std::flush << ", at once\n";
    log << "after\n";
    log << "unfinished";
  }
  EXPECT_EQ(to.str(),
            "<6>idog: started\n<3>idog: the config has errors:\n<3>  first\n<3>  second\n"
            "<4>robot: stopped the base, at once\n<6>after\n<6>unfinished");
}

TEST(Journal, TheJournalsStreamIsKnownByItsDeviceAndInode) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "idog-journal-fd";
  const int fd = open(file.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0600);
  ASSERT_GE(fd, 0);
  struct stat st {};
  ASSERT_EQ(fstat(fd, &st), 0);
  const std::string mine = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  const std::string other = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino + 1);
  EXPECT_TRUE(IsJournalStream(fd, mine.c_str()));
  EXPECT_FALSE(IsJournalStream(fd, other.c_str()));
  EXPECT_FALSE(IsJournalStream(fd, nullptr));
  EXPECT_FALSE(IsJournalStream(fd, "junk"));
  close(fd);
  std::filesystem::remove(file);
  EXPECT_EQ(Priority(LogLevel::kError), "");  // This process's stderr is not the journal.
}

// The program, its stderr a file that JOURNAL_STREAM names (as systemd does), or not.
std::vector<std::string> RunIdog(const std::vector<std::string>& args, bool journal,
                                 int expect_status = 0) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "idog-journal-log";
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(file.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0600);
    dup2(fd, 2);
    dup2(fd, 1);
    struct stat st {};
    fstat(fd, &st);
    const std::string stream = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
    if (journal)
      setenv("JOURNAL_STREAM", stream.c_str(), 1);
    else
      unsetenv("JOURNAL_STREAM");
    std::vector<char*> argv = {const_cast<char*>(IDOG_BINARY)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(IDOG_BINARY, argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status)) << "ended by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), expect_status);
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::filesystem::remove(file);
  return lines;
}

TEST(Journal, TheProgramMarksItsLinesForTheJournalOnly) {
  const std::string config = std::string(IDOG_CONFIG_DIR) + "/idog.toml";
  const std::vector<std::string> journal =
      RunIdog({"run", "--config", config, "--duration", "1"}, true);
  ASSERT_FALSE(journal.empty());
  bool started = false, ended = false;
  for (const std::string& line : journal) {
    ended = ended || line == "<6>idog: ended in state guiding";
    ASSERT_GE(line.size(), 3u) << line;
    EXPECT_TRUE(line[0] == '<' && line[1] >= '2' && line[1] <= '7' && line[2] == '>') << line;
    started =
        started || (line.rfind("<6>idog: ", 0) == 0 && line.find("started") != std::string::npos);
  }
  EXPECT_TRUE(started);
  EXPECT_TRUE(ended);  // Standard output's last line too, whole.
  for (const std::string& line : RunIdog({"run", "--config", config, "--duration", "1"}, false)) {
    EXPECT_NE(line.rfind("<", 0), 0u) << line;
  }
  // A config with errors: the errors are errors, every line of the list.
  const std::filesystem::path bad = std::filesystem::temp_directory_path() / "idog-journal.toml";
  std::ofstream(bad) << "[control]\nset_speed_mps = 9\n[camera]\nfps = -1\n";
  const std::vector<std::string> refused = RunIdog({"run", "--config", bad.string()}, true, 2);
  std::filesystem::remove(bad);
  int errors = 0;
  for (const std::string& line : refused) {
    if (line.find("set_speed_mps") != std::string::npos ||
        line.find("has errors") != std::string::npos) {
      EXPECT_EQ(line.rfind("<3>", 0), 0u) << line;
      ++errors;
    }
  }
  EXPECT_GE(errors, 2);
}

}  // namespace
}  // namespace idog::app
