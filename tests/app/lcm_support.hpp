// Shared by the LCM tests (lcm_test.cpp, lcm_daemons_test.cpp): the multicast URL they use
// inside their private network namespace, a folder per test, keys, and an LCM instance of the
// test's own that publishes raw bytes and keeps what arrives.
#pragma once

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "app/bus/messages.hpp"
#include "app/lcm/auth.hpp"
#include "app/lcm/convert.hpp"
#include "idog_lcm/signed_t.hpp"

namespace idog::app::lcmbus::test {

namespace fs = std::filesystem;

inline const char* kUrl = "udpm://239.255.76.67:7667?ttl=0";

inline fs::path TempDir() {
  const fs::path d =
      fs::temp_directory_path() / ("idog_lcm_" + std::to_string(::getpid()) + "_" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline Key TestKey(std::uint8_t fill) {
  Key k;
  k.fill(fill);
  return k;
}

// An LCM instance of the test's own: publishes raw bytes and keeps what arrives.
class RawLcm {
 public:
  RawLcm() : lcm_(kUrl) {
    EXPECT_TRUE(lcm_.good());
    thread_ = std::thread([this] {
      while (!stop_) lcm_.handleTimeout(20);
    });
  }
  ~RawLcm() {
    stop_ = true;
    thread_.join();
  }
  void Keep(const std::string& channel) {
    lcm_.subscribeFunction(
        channel,
        +[](const lcm::ReceiveBuffer* rbuf, const std::string& ch, RawLcm* self) {
          std::lock_guard<std::mutex> lock(self->mu_);
          const auto* p = static_cast<const std::uint8_t*>(rbuf->data);
          self->kept_[ch].push_back(
              {rbuf->recv_utime, std::vector<std::uint8_t>(p, p + rbuf->data_size)});
        },
        this);
  }
  std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>> Kept(const std::string& ch) {
    std::lock_guard<std::mutex> lock(mu_);
    return kept_[ch];
  }
  void PublishRaw(const std::string& channel, const std::vector<std::uint8_t>& bytes) {
    lcm_.publish(channel, bytes.data(), static_cast<unsigned>(bytes.size()));
  }
  // Any payload bytes, signed with `key` as `sender` on `channel`.
  void PublishSigned(const Key& key, const std::string& channel, const std::string& sender,
                     std::int64_t seq, std::int64_t t_us,
                     const std::vector<std::uint8_t>& payload) {
    idog_lcm::signed_t s;
    s.sender = sender;
    s.seq = seq;
    s.t_us = t_us;
    s.payload_size = static_cast<std::int32_t>(payload.size());
    s.payload = payload;
    const Mac m = ComputeMac(key, channel, sender, seq, t_us, payload.data(), payload.size());
    std::copy(m.begin(), m.end(), s.mac);
    lcm_.publish(channel, &s);
  }
  // A drive command signed with `key` as `sender`.
  void PublishDrive(const Key& key, const std::string& sender, std::int64_t seq, std::int64_t t_us,
                    const nav::DriveCommand& c) {
    const idog_lcm::drive_t d = ToLcm(msg::Drive{t_us, c, false});
    idog_lcm::signed_t s;
    s.sender = sender;
    s.seq = seq;
    s.t_us = t_us;
    s.payload_size = d.getEncodedSize();
    s.payload.resize(static_cast<std::size_t>(s.payload_size));
    d.encode(s.payload.data(), 0, s.payload_size);
    const Mac m =
        ComputeMac(key, "IDOG_DRIVE", sender, seq, t_us, s.payload.data(), s.payload.size());
    std::copy(m.begin(), m.end(), s.mac);
    lcm_.publish("IDOG_DRIVE", &s);
  }

 private:
  lcm::LCM lcm_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::mutex mu_;
  std::map<std::string, std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>>> kept_;
};

// The messages kept on a channel, out of their signed envelopes.
template <class L>
std::vector<L> Payloads(RawLcm& raw, const std::string& channel) {
  std::vector<L> out;
  for (const auto& [t, bytes] : raw.Kept(channel)) {
    idog_lcm::signed_t s;
    L l;
    if (s.decode(bytes.data(), 0, static_cast<int>(bytes.size())) > 0 &&
        l.decode(s.payload.data(), 0, s.payload_size) > 0) {
      out.push_back(l);
    }
  }
  return out;
}

// A test folder with a fresh key in it.
class WithKey : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = TempDir();
    key_path_ = (dir_ / "key").string();
    ASSERT_TRUE(WriteNewKey(key_path_).ok());
    std::string e;
    key_ = *LoadKey(key_path_, &e);
  }
  fs::path dir_;
  std::string key_path_;
  Key key_{};
};

}  // namespace idog::app::lcmbus::test
