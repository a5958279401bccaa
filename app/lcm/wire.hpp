// Checking LCM bytes before anything decodes them (issue 15: hostile input). lcm-gen's
// decoders trust the lengths they read: a string length of 0 or below throws
// std::length_error, and an array count is allocated (and zeroed) before the bytes behind it
// are looked at, so one datagram can end a module or stall its loop for seconds. Here every
// length and count is checked against the bytes that are really there and against a bound of
// its own, with no allocation, before lcm-gen's code runs.
//
// The envelope (idog_lcm::signed_t) is read here in place: its sender, payload and MAC are
// views into the datagram, so the MAC is verified before any byte is copied. The payload of
// each channel's type is then walked by a layout that mirrors its schema in app/lcm/schemas;
// tests/app/lcm_wire_test.cpp proves each layout consumes exactly what lcm-gen encodes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace idog::app::lcmbus {

// Bounds on what a peer may send. A scan is 682 ranges (1.4 kB), obstacles 682 points
// (5.5 kB); nothing iDog sends is near these.
inline constexpr std::size_t kMaxPayloadBytes = 64 * 1024;
inline constexpr std::size_t kMaxSenderBytes = 128;
inline constexpr std::size_t kMaxTextBytes = 4096;  // Any string field in a payload.
inline constexpr std::int32_t kMaxArrayCount = 4096;

// Big-endian reads with bounds; every call fails (and stays failed) past the end.
class WireReader {
 public:
  WireReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool ok() const { return ok_; }
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return ok_ ? size_ - pos_ : 0; }

  std::optional<std::int64_t> I64();
  std::optional<std::int32_t> I32();
  bool Skip(std::size_t n);
  // An LCM string: an int32 length that counts a terminating NUL, the bytes, the NUL. Refused:
  // a length below 1 or above max_bytes + 1, bytes past the end, no NUL at the end, a NUL
  // inside. The view excludes the NUL.
  std::optional<std::string_view> String(std::size_t max_bytes);
  std::optional<std::span<const std::uint8_t>> Bytes(std::size_t n);

 private:
  bool Fail() {
    ok_ = false;
    return false;
  }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

// The envelope, read in place: views into the datagram it was parsed from.
struct EnvelopeView {
  std::string_view sender;
  std::int64_t seq = 0;
  std::int64_t t_us = 0;
  std::span<const std::uint8_t> payload;
  std::span<const std::uint8_t> mac;
};

// The whole datagram must be one signed_t: its type hash, a sender of 1..kMaxSenderBytes, a
// payload_size of 0..kMaxPayloadBytes that matches the bytes present, 32 MAC bytes and
// nothing after them. nullopt otherwise.
std::optional<EnvelopeView> ParseEnvelope(const std::uint8_t* data, std::size_t size);

// A field of a payload layout, in schema order. kCount is an int32 array length (0 to
// kMaxArrayCount); kArray16 and kArray32 are arrays of 2- and 4-byte elements sized by the
// last kCount.
enum class WireField { kI8, kI16, kI32, kI64, kF32, kF64, kString, kCount, kArray16, kArray32 };

// True when the payload is exactly one message of `layout` behind its 8-byte `hash`, with
// every string and count in bounds.
bool PayloadFits(const std::uint8_t* data, std::size_t size, std::int64_t hash,
                 std::span<const WireField> layout);

}  // namespace idog::app::lcmbus
