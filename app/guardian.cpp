#include "app/guardian.hpp"

#include "app/bus/journal.hpp"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>

namespace idog::app {
namespace {

using devices::create::StopMode;

// Everything the guardian needs after the fork, fixed in size before it.
struct GuardState {
  pid_t worker = -1;
  int port_fd = -1;
  char port[256] = {};
  char tag[64] = {};
  StopMode mode = StopMode::kPassive;
  bool have_terminal = false;
  termios terminal{};
  // The port has been there at some moment of the run (looked for at every wait, 50 ms): a base
  // whose port never was cannot have been driven.
  bool port_seen = false;
  bool journal = false;  // Lines begin with their priority (app/bus/journal.hpp).
};

// `priority` is journald's: 2 critical (the base may be moving), 4 warning, 5 notice.
void Say(const GuardState& g, int priority, const char* text) {
  char line[512];
  char mark[4] = {};
  if (g.journal) std::snprintf(mark, sizeof mark, "<%d>", priority);
  const int n = std::snprintf(line, sizeof line, "%s%s: %s\n", mark, g.tag, text);
  if (n > 0) {
    const ssize_t w = write(STDERR_FILENO, line, static_cast<std::size_t>(n) < sizeof line
                                                     ? static_cast<std::size_t>(n)
                                                     : sizeof line - 1);
    (void)w;
  }
}

const char* SignalName(int sig) {
  const char* abbrev = sigabbrev_np(sig);
  return abbrev ? abbrev : "an unknown signal";
}

// The worker has ended: stop the base, put the terminal back, exit as the worker did.
[[noreturn]] void StopAndExit(const GuardState& g, int status) {
  bool stopped = g.port_fd >= 0 && devices::create::WriteStopSequence(g.port_fd, g.mode);
  int err = 0;
  if (!stopped) {
    err = devices::create::WriteBaseStop(g.port, g.mode);
    stopped = err == 0;
  }
  if (g.have_terminal) tcsetattr(STDIN_FILENO, TCSANOW, &g.terminal);
  char text[400];
  int code = 0;
  if (WIFSIGNALED(status)) {
    code = 128 + WTERMSIG(status);
    std::snprintf(text, sizeof text, "the worker (pid %d) was ended by SIG%s; %s", g.worker,
                  SignalName(WTERMSIG(status)),
                  stopped ? "the base guardian stopped the base" : "the base guardian could not");
    Say(g, 4, text);
  } else {
    code = WIFEXITED(status) ? WEXITSTATUS(status) : 1;
    if (code != 0) {
      std::snprintf(text, sizeof text, "the worker (pid %d) ended with status %d; %s", g.worker,
                    code,
                    stopped ? "the base guardian stopped the base" : "the base guardian could not");
      Say(g, 4, text);
    }
  }
  if (!stopped && !g.port_seen && err == ENOENT) {
    std::snprintf(text, sizeof text,
                  "the base's port %s was never there while iDog ran (looked for every 50 ms): "
                  "the base was not driven, there was nothing to stop",
                  g.port);
    Say(g, 5, text);
  } else if (!stopped) {
    std::snprintf(text, sizeof text,
                  "THE BASE MAY STILL BE MOVING: its port %s cannot be written (%s); switch the "
                  "robot off",
                  g.port, strerrorname_np(err) ? strerrorname_np(err) : "error");
    Say(g, 2, text);
    if (code == 0) code = 1;
  }
  _exit(code);
}

[[noreturn]] void Guard(GuardState& g, const sigset_t& waited) {
  for (;;) {
    // A bounded wait, and the worker looked at every time: a lost SIGCHLD cannot hide its end.
    const timespec period{0, 50 * 1000 * 1000};
    siginfo_t info{};
    const int sig = sigtimedwait(&waited, &info, &period);
    if (!g.port_seen) g.port_seen = access(g.port, F_OK) == 0;
    int status = 0;
    const pid_t r = waitpid(g.worker, &status, WNOHANG);
    if (r == g.worker) StopAndExit(g, status);
    if (r < 0 && errno == ECHILD) StopAndExit(g, 0);
    if (sig <= 0 || sig == SIGCHLD) continue;
    // A signal sent to the guardian by a process (systemd's SIGTERM, kill): the worker's to act
    // on. One from the terminal (Ctrl-C: SI_KERNEL) went to the whole process group, the worker
    // included, already.
    if (info.si_code == SI_USER || info.si_code == SI_QUEUE || info.si_code == SI_TKILL) {
      kill(g.worker, sig);
    }
  }
}

}  // namespace

Status StartBaseGuardian(const GuardianOptions& options, std::ostream& log) {
  // Fixed before the fork: the guardian allocates nothing afterwards.
  static GuardState g;
  if (options.port.size() >= sizeof g.port) {
    return Status::Error("the base's port name is too long: " + options.port);
  }
  std::snprintf(g.port, sizeof g.port, "%s", options.port.c_str());
  std::snprintf(g.tag, sizeof g.tag, "%s", options.log_tag.c_str());
  g.journal = JournalPriorities();
  g.mode = options.stop_mode;
  g.port_fd = open(g.port, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  g.port_seen = g.port_fd >= 0 || access(g.port, F_OK) == 0;
  if (g.port_fd < 0) {
    log << options.log_tag << ": the base guardian cannot open " << options.port << " now ("
        << strerror(errno) << "); it will open it afresh to stop the base\n";
  }
  g.have_terminal = isatty(STDIN_FILENO) && tcgetattr(STDIN_FILENO, &g.terminal) == 0;

  sigset_t waited, before;
  sigemptyset(&waited);
  for (int s : {SIGCHLD, SIGTERM, SIGINT, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2}) sigaddset(&waited, s);
  log.flush();
  sigprocmask(SIG_BLOCK, &waited, &before);
  const pid_t guardian = getpid();
  const pid_t worker = fork();
  if (worker < 0) {
    const int err = errno;
    sigprocmask(SIG_SETMASK, &before, nullptr);
    if (g.port_fd >= 0) close(g.port_fd);
    return Status::Error(std::string("cannot start the worker beside the base guardian: ") +
                         strerror(err));
  }
  if (worker == 0) {
    if (g.port_fd >= 0) close(g.port_fd);
    // The guardian gone (killed), the worker stops the base itself and ends.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    sigprocmask(SIG_SETMASK, &before, nullptr);
    if (getppid() != guardian) raise(SIGTERM);
    return Status::Ok();
  }
  g.worker = worker;
  log << options.log_tag << ": the base guardian (pid " << guardian
      << ") stops the base on " << options.port << " if the worker (pid " << worker
      << ") ends for any reason\n";
  log.flush();
  Guard(g, waited);
}

}  // namespace idog::app
