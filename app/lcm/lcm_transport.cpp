#include "app/lcm/lcm_transport.hpp"

#include <ifaddrs.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>

#include <sodium.h>
#include <lcm/lcm-cpp.hpp>

#include "app/bus/messages.hpp"
#include "app/lcm/convert.hpp"
#include "idog_lcm/signed_t.hpp"

namespace idog::app::lcmbus {
namespace {

namespace asio = boost::asio;
using asio::ip::udp;

// At one wake, at most this many datagrams are read before the loop turns again (the drive
// watchdog, the bumpers); the rest wait in the socket's buffer for the next turn.
constexpr int kMaxDatagramsPerWake = 512;
// The socket's receive buffer: a burst of forged datagrams waits here instead of pushing the
// genuine ones out (the kernel drops what does not fit).
constexpr int kReceiveBufferBytes = 4 * 1024 * 1024;
// A UDP datagram's largest payload, and how many are read with one system call.
constexpr std::size_t kMaxDatagramBytes = 65536;
constexpr std::size_t kBatch = 16;

// This computer's IPv4 addresses: on a bus with ttl 0 the only senders there can be. And
// 0.0.0.0, the source the kernel gives a datagram when no address of the interface suits (the
// multicast group routed on loopback alone); it never accepts that source from the network for
// a group beyond 224.0.0.x.
std::vector<asio::ip::address_v4> LocalAddresses() {
  std::vector<asio::ip::address_v4> out = {asio::ip::address_v4::any()};
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return out;
  for (const ifaddrs* i = list; i; i = i->ifa_next) {
    if (!i->ifa_addr || i->ifa_addr->sa_family != AF_INET) continue;
    const auto* in = reinterpret_cast<const sockaddr_in*>(i->ifa_addr);
    out.push_back(asio::ip::address_v4(ntohl(in->sin_addr.s_addr)));
  }
  freeifaddrs(list);
  return out;
}

}  // namespace

LcmTransport::LcmTransport(boost::asio::io_context& io, Bus& bus, LcmOptions options)
    : bus_(bus),
      options_(std::move(options)),
      socket_(io),
      report_timer_(io),
      datagram_(kMaxDatagramBytes * kBatch) {}

LcmTransport::~LcmTransport() {
  report_timer_.cancel();
  boost::system::error_code ignored;
  socket_.close(ignored);
  sodium_memzero(key_.data(), key_.size());
}

Status LcmTransport::Start() {
  if (options_.key_file.empty()) {
    return Status::Error(
        "the LCM bus needs a key: set [lcm] key_file (make one with `idog keygen FILE`)");
  }
  std::string why;
  const auto url = ParseUdpmUrl(options_.url, &why);
  if (!url) return Status::Error("the LCM URL " + options_.url + " is not usable: " + why);
  std::string error;
  const auto key = LoadKey(options_.key_file, &error);
  if (!key) return Status::Error(error);
  key_ = *key;
  char host[64] = "host";
  gethostname(host, sizeof host - 1);
  std::uint8_t tag[4];
  randombytes_buf(tag, sizeof tag);
  char hex[9];
  sodium_bin2hex(hex, sizeof hex, tag, sizeof tag);
  sender_ = options_.sender_name + "/" + host + "/" + std::to_string(getpid()) + "/" + hex;
  receive_ = std::make_unique<ReceivePath>(
      key_, sender_,
      FreshnessOptions{static_cast<std::int64_t>(options_.max_age_s * 1e6), options_.replay});

  // liblcm publishes; it is never subscribed, nor asked for its socket, so it never receives.
  lcm_ = std::make_unique<lcm::LCM>(options_.url);
  if (!lcm_->good()) return Status::Error("LCM cannot open " + options_.url);
  if (const Status s = OpenSocket(*url); !s.ok()) return s;

  Carry<msg::Vision>();
  Carry<msg::Scan>();
  Carry<msg::Obstacles>();
  Carry<msg::Drive>();
  Carry<msg::Base>();
  Carry<msg::User>();
  Carry<msg::Status>();
  Carry<msg::Speech>();
  Carry<msg::Haptic>();
  Carry<msg::Handle>();
  Carry<msg::Event>();
  Carry<msg::Tune>();
  Carry<msg::Localization>();
  Carry<msg::Destination>();
  Wait();
  return Status::Ok();
}

Status LcmTransport::OpenSocket(const UdpmUrl& url) {
  boost::system::error_code ec;
  const auto group = asio::ip::make_address_v4(url.group, ec);
  if (ec) return Status::Error("the LCM group " + url.group + " is not an address");
  auto fail = [&](const char* what) {
    return Status::Error(std::string("the LCM bus cannot ") + what + " " + url.group + ":" +
                         std::to_string(url.port) + ": " + ec.message());
  };
  socket_.open(udp::v4(), ec);
  if (ec) return fail("open a socket for");
  // Every LCM process on this computer binds the same port.
  socket_.set_option(udp::socket::reuse_address(true), ec);
  // Bound to the group's address, not to any: a datagram sent to one of this computer's own
  // addresses (unicast, from anywhere) never arrives.
  socket_.bind(udp::endpoint(group, url.port), ec);
  if (ec) return fail("listen on");
  socket_.set_option(asio::ip::multicast::join_group(group), ec);
  if (ec) return fail("join");
  // Root may raise the buffer past the system's default limit; others get what it allows.
  const int size = kReceiveBufferBytes;
  if (setsockopt(socket_.native_handle(), SOL_SOCKET, SO_RCVBUFFORCE, &size, sizeof size) != 0) {
    setsockopt(socket_.native_handle(), SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
  }
  socket_.non_blocking(true, ec);
  local_only_ = url.ttl == 0;
  if (local_only_) local_addresses_ = LocalAddresses();
  return Status::Ok();
}

template <class M>
void LcmTransport::Carry() {
  using L = typename LcmType<M>::type;
  const std::string channel = M::kChannel;
  // Out: what this process publishes.
  bus_.SubscribeLocal<M>([this, channel](const M& m) {
    const L l = ToLcm(m);
    idog_lcm::signed_t s;
    s.sender = sender_;
    s.seq = next_seq_[channel]++;
    s.t_us = msg::NowMicros();
    s.payload_size = l.getEncodedSize();
    s.payload.resize(static_cast<std::size_t>(s.payload_size));
    if (l.encode(s.payload.data(), 0, s.payload_size) != s.payload_size) return;
    const Mac mac =
        ComputeMac(key_, channel, s.sender, s.seq, s.t_us, s.payload.data(), s.payload.size());
    std::copy(mac.begin(), mac.end(), s.mac);
    lcm_->publish(channel, &s);
  });
  // In: decode the payload and hand it to the local bus.
  receive_->Carry(channel, [this](const std::uint8_t* data, std::size_t n, std::int64_t shift_us) {
    auto m = DecodePayload<M>({data, n});
    if (!m) return false;
    // A replay's stamps, as of now: staleness is judged by them. (A sum past int64: malformed.)
    if (__builtin_add_overflow(m->t_us, shift_us, &m->t_us)) return false;
    bus_.Inject(std::move(*m));
    return true;
  });
}

void LcmTransport::Wait() {
  socket_.async_wait(udp::socket::wait_read, [this](const boost::system::error_code& e) {
    if (e) return;
    Drain();
    Wait();
  });
}

void LcmTransport::Drain() {
  std::array<mmsghdr, kBatch> headers{};
  std::array<iovec, kBatch> pieces{};
  std::array<sockaddr_in, kBatch> senders{};
  for (int read = 0; read < kMaxDatagramsPerWake;) {
    for (std::size_t i = 0; i < kBatch; ++i) {
      pieces[i] = {datagram_.data() + i * kMaxDatagramBytes, kMaxDatagramBytes};
      headers[i].msg_hdr = {};
      headers[i].msg_hdr.msg_iov = &pieces[i];
      headers[i].msg_hdr.msg_iovlen = 1;
      headers[i].msg_hdr.msg_name = &senders[i];
      headers[i].msg_hdr.msg_namelen = sizeof senders[i];
    }
    // Every datagram waiting, a batch a system call, without blocking.
    const int n = recvmmsg(socket_.native_handle(), headers.data(), kBatch, MSG_DONTWAIT, nullptr);
    if (n <= 0) return;  // Nothing more waiting (or a passing error: the next wake reads on).
    for (int i = 0; i < n; ++i) {
      const auto& h = headers[static_cast<std::size_t>(i)];
      const auto& from = senders[static_cast<std::size_t>(i)];
      if ((h.msg_hdr.msg_flags & MSG_TRUNC) || from.sin_family != AF_INET) {
        Count(Verdict::kMalformed, "", "a datagram larger than any LCM sends");
        continue;
      }
      Take(static_cast<const std::uint8_t*>(pieces[static_cast<std::size_t>(i)].iov_base),
           h.msg_len, asio::ip::address_v4(ntohl(from.sin_addr.s_addr)), ntohs(from.sin_port));
    }
    read += n;
    if (static_cast<std::size_t>(n) < kBatch) return;
  }
}

void LcmTransport::Take(const std::uint8_t* data, std::size_t size,
                        const asio::ip::address_v4& address, std::uint16_t port) {
  if (local_only_ && std::find(local_addresses_.begin(), local_addresses_.end(), address) ==
                         local_addresses_.end()) {
    return Count(Verdict::kNotLocal, "");
  }
  const std::uint64_t source = (std::uint64_t{address.to_uint()} << 16) | port;
  const ReceivePath::Outcome o = receive_->Take(data, size, source, msg::NowMicros());
  if (!o.partial) Count(o.verdict, o.channel, o.channel.empty() ? o.why : nullptr);
}

void LcmTransport::Count(Verdict v, std::string_view channel, const char* why) {
  ++counters_.by_verdict[v];
  if (v == Verdict::kAccepted || v == Verdict::kOwn || v == Verdict::kOtherChannel) return;
  // Say it at once the first time, then at most once a second with the totals.
  if (reported_dropped_ == 0) {
    reported_dropped_ = counters_.dropped();
    bus_.Publish(msg::Event{msg::NowMicros(), "lcm",
                            std::string("dropped a message") +
                                (channel.empty() ? "" : " on " + std::string(channel)) + ": " +
                                ToString(v) + (why ? std::string(", ") + why : "") + " (" +
                                counters_.Summary() + ")"});
    report_timer_.expires_after(std::chrono::seconds(1));
    report_timer_.async_wait([this](const boost::system::error_code& e) {
      if (e) return;
      if (counters_.dropped() != reported_dropped_) {
        bus_.Publish(
            msg::Event{msg::NowMicros(), "lcm", "dropped messages so far: " + counters_.Summary()});
      }
      reported_dropped_ = 0;
    });
  }
}

}  // namespace idog::app::lcmbus
