// The base's guardian (DESIGN.md, "What must never happen": the base left driving). The Create's
// Open Interface keeps the last Drive until told otherwise, so whatever ends the process that
// drives it (SIGKILL, SIGSEGV, the OOM killer, an abort) must not leave it moving. A signal
// handler cannot see SIGKILL or the OOM killer; only another process can. So `idog run` and
// `idog daemon robot`, when they drive a real base, start as a small parent that:
// - opens the base's serial port (and keeps it open, so that it can still write when the port
//   would later be refused to a new open);
// - forks the real program, the worker, which goes on from StartBaseGuardian's return;
// - does nothing else: no network, no parsing, no allocation, one thread; it passes on the
//   signals sent to it (SIGTERM from systemd, SIGINT from kill) and waits;
// - when the worker ends by any cause, writes the stop sequence (devices/create/crash_stop.hpp:
//   resync, Drive 0, Pause Stream, the config's stop mode) to its descriptor, or, when that
//   write fails (the adapter was unplugged and came back), to the port opened afresh; puts the
//   terminal back as it was; and exits with the worker's status (128 + N for a signal N).
// The worker asks the kernel for SIGTERM when the guardian dies (PR_SET_PDEATHSIG), so a killed
// guardian makes the worker stop the base itself and end.
// Why a parent and not a sibling or systemd alone: a parent learns of its child's end at once
// (SIGCHLD), by any cause, with no polling and no pid file, also when no service manager runs it;
// systemd's ExecStopPost= (`idog base-stop`) covers the guardian itself.
#pragma once

#include <ostream>
#include <string>

#include "devices/create/crash_stop.hpp"
#include "nav_core/common/status.hpp"

namespace idog::app {

struct GuardianOptions {
  std::string port;  // The Create's serial device.
  devices::create::StopMode stop_mode = devices::create::StopMode::kPassive;
  std::string log_tag = "idog";
};

// Forks. Returns in the worker only (Ok), or with an error when no worker could be started (then
// nothing may drive). The guardian itself never returns: it exits when the worker has ended.
// Call it before any thread is started and before the io_context exists.
Status StartBaseGuardian(const GuardianOptions& options, std::ostream& log);

}  // namespace idog::app
