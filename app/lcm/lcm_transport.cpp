#include "app/lcm/lcm_transport.hpp"

#include <unistd.h>

#include <sodium.h>
#include <lcm/lcm-cpp.hpp>

#include "app/bus/messages.hpp"
#include "app/lcm/convert.hpp"
#include "app/lcm/receive.hpp"
#include "idog_lcm/signed_t.hpp"

namespace idog::app::lcmbus {
namespace {
constexpr int kMaxMessagesPerWake = 64;
}  // namespace

LcmTransport::LcmTransport(boost::asio::io_context& io, Bus& bus, LcmOptions options)
    : io_(io),
      bus_(bus),
      options_(std::move(options)),
      fd_(io),
      report_timer_(io),
      guard_(
          FreshnessOptions{static_cast<std::int64_t>(options_.max_age_s * 1e6), options_.replay}) {}

LcmTransport::~LcmTransport() {
  report_timer_.cancel();
  if (fd_.is_open()) {
    boost::system::error_code ignored;
    fd_.cancel(ignored);
    fd_.close(ignored);
  }
  sodium_memzero(key_.data(), key_.size());
}

Status LcmTransport::Start() {
  if (options_.key_file.empty()) {
    return Status::Error(
        "the LCM bus needs a key: set [lcm] key_file (make one with `idog keygen FILE`)");
  }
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

  lcm_ = std::make_unique<lcm::LCM>(options_.url);
  if (!lcm_->good()) return Status::Error("LCM cannot open " + options_.url);
  const int fd = dup(lcm_->getFileno());
  if (fd < 0) return Status::Error("LCM's socket cannot be watched");
  fd_.assign(fd);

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
  Wait();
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
  auto receiver = std::make_unique<Receiver>();
  receiver->self = this;
  receiver->channel = channel;
  receiver->deliver = [this](const std::uint8_t* data, std::size_t n) {
    auto m = DecodePayload<M>({data, n});
    if (!m) return false;
    bus_.Inject(std::move(*m));
    return true;
  };
  lcm_->subscribeFunction(
      channel,
      +[](const lcm::ReceiveBuffer* rbuf, const std::string&, Receiver* r) {
        r->self->Receive(r->channel, static_cast<const std::uint8_t*>(rbuf->data), rbuf->data_size,
                         r->deliver);
      },
      receiver.get());
  receivers_.push_back(std::move(receiver));
}

void LcmTransport::Receive(const std::string& channel, const std::uint8_t* data, std::size_t size,
                           const std::function<bool(const std::uint8_t*, std::size_t)>& deliver) {
  // The envelope is read in place, with every length checked, and the MAC verified before
  // anything is copied or allocated for the payload (issue 15; app/lcm/receive.hpp).
  const CheckedEnvelope c =
      CheckEnvelope(key_, sender_, channel, guard_, data, size, msg::NowMicros());
  if (c.verdict != Verdict::kAccepted) return Count(c.verdict, channel);
  const EnvelopeView& e = *c.envelope;
  if (!deliver(e.payload.data(), e.payload.size())) return Count(Verdict::kMalformed, channel);
  Count(Verdict::kAccepted, channel);
}

void LcmTransport::Count(Verdict v, const std::string& channel) {
  ++counters_.by_verdict[v];
  if (v == Verdict::kAccepted || v == Verdict::kOwn) return;
  // Say it at once the first time, then at most once a second with the totals.
  if (reported_dropped_ == 0) {
    reported_dropped_ = counters_.dropped();
    bus_.Publish(msg::Event{msg::NowMicros(), "lcm",
                            std::string("dropped a message on ") + channel + ": " + ToString(v) +
                                " (" + counters_.Summary() + ")"});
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

void LcmTransport::Wait() {
  fd_.async_wait(boost::asio::posix::stream_descriptor::wait_read,
                 [this](const boost::system::error_code& e) {
                   if (e) return;
                   // What is waiting, without blocking, and at most a bounded batch: a flood
                   // of datagrams must not hold the loop (the drive watchdog, the bumpers).
                   for (int i = 0; i < kMaxMessagesPerWake && lcm_->handleTimeout(0) > 0; ++i) {
                   }
                   Wait();
                 });
}

}  // namespace idog::app::lcmbus
