// The last layers of "every exit path stops the base" (DESIGN.md, safety rules). A Create keeps
// driving at its last command when the program that sent it dies (the Open Interface has no
// watchdog of its own), so:
// - in the process that drives, a crash (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, and
//   std::terminate, which ends in SIGABRT) writes the stop sequence to every open Create port
//   before the process goes. Async-signal-safe: the handler only calls write() on file
//   descriptors registered here, then lets the signal take its default course;
// - for what no handler sees (SIGKILL, the OOM killer, a hang ended by systemd), the base's
//   guardian (app/guardian.hpp) and `idog base-stop` write the same sequence from outside, with
//   WriteBaseStop.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace idog::devices::create {

// The OI mode the base is left in after an abnormal end.
enum class StopMode {
  kPassive,  // Start (128): actuator commands ignored, the robot can be pushed by hand.
  kSafe,     // Safe (131): ready for the next program to drive.
};

// The stop sequence, resynchronising the OI first. The OI has no framing: a command the dead
// program left half written (its data bytes not all sent) would take the first bytes of a plain
// Drive 0 as its own data and the rest would be misread. So the sequence begins with kResyncBytes
// zero bytes, more than the data of any command iDog sends (a 16-note song: 34 bytes); zeros
// complete any such command and are then no opcode at all (the OI ignores them, spec 3). Then
// Drive 0 straight, twice, Pause Stream, and the mode.
inline constexpr std::size_t kResyncBytes = 40;
inline constexpr std::size_t kStopSequenceBytes = kResyncBytes + 5 + 5 + 2 + 1;
std::span<const std::uint8_t> StopSequence(StopMode mode);

// Installs the handlers once per process (idog's main does this).
void InstallCrashStop();
// The driver registers its port when it opens it and unregisters it before closing it.
void RegisterCrashStopFd(int fd);
void UnregisterCrashStopFd(int fd);
// What the handler does, callable directly: the stop sequence (Passive) to every registered
// port.
void CrashStopNow() noexcept;

// Async-signal-safe and allocation-free. Discards what is queued for the port but not yet sent
// (so the stop goes out at once), then writes the stop sequence to `fd`; true when all of it was
// accepted by the port.
bool WriteStopSequence(int fd, StopMode mode) noexcept;
// Opens the serial port at `path` (without waiting for a carrier), sets 57600 8N1 raw, writes the
// stop sequence and closes it. Allocation-free. 0 on success, else the errno of what failed.
int WriteBaseStop(const char* path, StopMode mode) noexcept;

}  // namespace idog::devices::create
