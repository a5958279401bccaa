// The last layer of "every exit path stops the base" (DESIGN.md, safety rules). A Create keeps
// driving at its last command when the program that sent it dies, so a crash (SIGSEGV, SIGBUS,
// SIGFPE, SIGILL, SIGABRT, and std::terminate, which ends in SIGABRT) writes a Drive 0 to every
// open Create port before the process goes. Async-signal-safe: the handler only calls write()
// on file descriptors registered here, then lets the signal take its default course.
#pragma once

namespace idog::devices::create {

// Installs the handlers once per process (idog's main does this).
void InstallCrashStop();
// The driver registers its port when it opens it and unregisters it before closing it.
void RegisterCrashStopFd(int fd);
void UnregisterCrashStopFd(int fd);
// What the handler does, callable directly: Drive 0 to every registered port.
void CrashStopNow() noexcept;

}  // namespace idog::devices::create
