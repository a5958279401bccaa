// The bus carried over LCM (paper 3.1: modules as daemons exchanging UDP packets; here on LCM's
// UDP multicast with lcm-gen types). Every message published on the local bus is converted,
// encoded, signed (app/lcm/auth.hpp) and published on its channel by liblcm; every datagram
// received is read by iDog's own receive path (app/lcm/udpm.hpp: liblcm's crashes on a short
// fragment, so it is never given a received byte) on a socket of the io_context's, so everything
// stays on the loop thread: the datagram's header and channel, the reassembly of long messages,
// then the envelope (MAC, sequence, age), the payload's bounds, lcm-gen's decoder and the
// conversion, and only then the local bus. Cheap checks come first and every datagram waiting
// is read at each wake, up to a bound, into a large socket buffer: a flood of forged datagrams
// costs a MAC each and does not crowd out the genuine ones. On a bus for this computer only
// (ttl 0) a datagram from another computer's address is dropped unread. Dropped messages are
// counted and, when the count changes, logged (the first at once, then totals once a second).
#pragma once

#include <utility>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <boost/asio.hpp>

#include "app/bus/bus.hpp"
#include "app/lcm/auth.hpp"
#include "app/lcm/receive.hpp"
#include "nav_core/common/status.hpp"

namespace lcm {
class LCM;
}

namespace idog::app::lcmbus {

struct LcmOptions {
  std::string url = "udpm://239.255.76.67:7667?ttl=0";
  std::string key_file;
  double max_age_s = 0.5;
  bool replay = false;      // Accept a recorded session's old timestamps (never on a robot).
  std::string sender_name;  // The module's name; the host, pid and a random tag are added.
};

class LcmTransport {
 public:
  LcmTransport(boost::asio::io_context& io, Bus& bus, LcmOptions options);
  ~LcmTransport();
  LcmTransport(const LcmTransport&) = delete;
  LcmTransport& operator=(const LcmTransport&) = delete;

  // Loads the key, opens LCM, carries every message type both ways.
  Status Start();
  const AuthCounters& counters() const { return counters_; }
  const std::string& sender() const { return sender_; }

 private:
  template <class M>
  void Carry();
  Status OpenSocket(const UdpmUrl& url);
  void Wait();
  void Drain();
  // One datagram from `address`:`port`, as it came off the socket.
  void Take(const std::uint8_t* data, std::size_t size, const boost::asio::ip::address_v4& address,
            std::uint16_t port);
  // `channel`: where it was dropped, or "" before any channel was known (then `why` says what
  // was wrong with the datagram).
  void Count(Verdict v, std::string_view channel, const char* why = nullptr);

  Bus& bus_;
  LcmOptions options_;
  std::unique_ptr<lcm::LCM> lcm_;  // Publishing only.
  boost::asio::ip::udp::socket socket_;
  boost::asio::steady_timer report_timer_;
  std::unique_ptr<ReceivePath> receive_;
  std::vector<std::uint8_t> datagram_;
  bool local_only_ = true;
  std::vector<boost::asio::ip::address_v4> local_addresses_;
  Key key_{};
  std::string sender_;
  std::map<std::string, std::int64_t> next_seq_;
  AuthCounters counters_;
  long reported_dropped_ = 0;
};

}  // namespace idog::app::lcmbus
