// The bus carried over LCM (paper 3.1: modules as daemons exchanging UDP packets; here on LCM's
// UDP multicast with lcm-gen types). Every message published on the local bus is converted,
// encoded, signed (app/lcm/auth.hpp) and published on its channel; every message received is
// checked (MAC, sequence, age), decoded, converted and injected into the local bus. LCM's
// socket is waited on by the io_context (a dup() of its file descriptor), so everything stays
// on the loop thread. Dropped messages are counted and, when the count changes, logged.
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
#include "nav_core/status.hpp"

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
  void Wait();
  void Receive(const std::string& channel, const std::uint8_t* data, std::size_t size,
               const std::function<bool(const std::uint8_t*, std::size_t)>& deliver);
  void Count(Verdict v, const std::string& channel);

  struct Receiver {
    LcmTransport* self;
    std::string channel;
    std::function<bool(const std::uint8_t*, std::size_t)> deliver;  // False: malformed.
  };

  boost::asio::io_context& io_;
  Bus& bus_;
  LcmOptions options_;
  std::unique_ptr<lcm::LCM> lcm_;
  boost::asio::posix::stream_descriptor fd_;
  boost::asio::steady_timer report_timer_;
  Key key_{};
  std::string sender_;
  std::map<std::string, std::int64_t> next_seq_;
  ReplayGuard guard_;
  AuthCounters counters_;
  long reported_dropped_ = 0;
  std::vector<std::unique_ptr<Receiver>> receivers_;
};

}  // namespace idog::app::lcmbus
