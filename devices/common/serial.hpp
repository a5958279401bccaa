// Opening a serial port the way every iDog driver wants it: 8 data bits, no parity, one stop
// bit, no flow control, at the given rate (a pty or a USB CDC device ignores the rate, which is
// not an error), and held by this program alone: an exclusive advisory lock (flock) that every
// iDog and most serial tools honour, and TIOCEXCL, which makes the kernel refuse other opens by
// anyone but root. Two programs driving one robot would each take the other's bytes (a self-test
// beside a running guide made the guide's base "stop answering").
#pragma once

#include <utility>  // Before Asio under C++20 with Boost 1.74.

#include <string>

#include <boost/asio/serial_port.hpp>

namespace idog::devices {

// On error the port is closed. A port another program holds is device_or_resource_busy, and
// *holder (when given) says who: "idog (pid 1234)", or "another program" when it cannot tell.
boost::system::error_code OpenSerial(boost::asio::serial_port& port, const std::string& path,
                                     unsigned baud, std::string* holder = nullptr);

// Which other process has `path` open ("idog (pid 1234)"), from /proc; "" when none is seen.
std::string SerialPortHolder(const std::string& path);

}  // namespace idog::devices
