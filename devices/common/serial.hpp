// Opening a serial port the way every iDog driver wants it: 8 data bits, no parity, one stop
// bit, no flow control, at the given rate (a pty or a USB CDC device ignores the rate, which is
// not an error).
#pragma once

#include <utility>  // Before Asio under C++20 with Boost 1.74.

#include <string>

#include <boost/asio/serial_port.hpp>

namespace idog::devices {

boost::system::error_code OpenSerial(boost::asio::serial_port& port, const std::string& path,
                                     unsigned baud);

}  // namespace idog::devices
