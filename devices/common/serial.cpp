#include "devices/common/serial.hpp"

namespace idog::devices {

boost::system::error_code OpenSerial(boost::asio::serial_port& port, const std::string& path,
                                     unsigned baud) {
  boost::system::error_code ec;
  port.open(path, ec);
  if (ec) return ec;
  using sp = boost::asio::serial_port_base;
  boost::system::error_code ignored;
  port.set_option(sp::baud_rate(baud), ignored);
  port.set_option(sp::character_size(8), ignored);
  port.set_option(sp::parity(sp::parity::none), ignored);
  port.set_option(sp::stop_bits(sp::stop_bits::one), ignored);
  port.set_option(sp::flow_control(sp::flow_control::none), ignored);
  return ec;
}

}  // namespace idog::devices
