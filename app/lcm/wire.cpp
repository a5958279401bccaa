#include "app/lcm/wire.hpp"

#include <cstring>

#include "idog_lcm/signed_t.hpp"

namespace idog::app::lcmbus {

std::optional<std::int64_t> WireReader::I64() {
  if (!ok_ || size_ - pos_ < 8) return Fail(), std::nullopt;
  std::uint64_t u = 0;
  for (int i = 0; i < 8; ++i) u = (u << 8) | data_[pos_ + i];
  pos_ += 8;
  return static_cast<std::int64_t>(u);
}

std::optional<std::int32_t> WireReader::I32() {
  if (!ok_ || size_ - pos_ < 4) return Fail(), std::nullopt;
  std::uint32_t u = 0;
  for (int i = 0; i < 4; ++i) u = (u << 8) | data_[pos_ + i];
  pos_ += 4;
  return static_cast<std::int32_t>(u);
}

bool WireReader::Skip(std::size_t n) {
  if (!ok_ || size_ - pos_ < n) return Fail();
  pos_ += n;
  return true;
}

std::optional<std::string_view> WireReader::String(std::size_t max_bytes) {
  const auto length = I32();
  if (!length) return std::nullopt;
  if (*length < 1 || static_cast<std::size_t>(*length) > max_bytes + 1 ||
      static_cast<std::size_t>(*length) > size_ - pos_) {
    return Fail(), std::nullopt;
  }
  const auto n = static_cast<std::size_t>(*length) - 1;
  const char* s = reinterpret_cast<const char*>(data_ + pos_);
  if (s[n] != '\0' || std::memchr(s, '\0', n) != nullptr) return Fail(), std::nullopt;
  pos_ += n + 1;
  return std::string_view(s, n);
}

std::optional<std::span<const std::uint8_t>> WireReader::Bytes(std::size_t n) {
  if (!ok_ || size_ - pos_ < n) return Fail(), std::nullopt;
  std::span<const std::uint8_t> out(data_ + pos_, n);
  pos_ += n;
  return out;
}

std::optional<EnvelopeView> ParseEnvelope(const std::uint8_t* data, std::size_t size) {
  WireReader r(data, size);
  EnvelopeView e;
  const auto hash = r.I64();
  if (!hash || *hash != idog_lcm::signed_t::getHash()) return std::nullopt;
  const auto sender = r.String(kMaxSenderBytes);
  const auto seq = r.I64();
  const auto t_us = r.I64();
  const auto payload_size = r.I32();
  if (!sender || !seq || !t_us || !payload_size) return std::nullopt;
  if (*payload_size < 0 || static_cast<std::size_t>(*payload_size) > kMaxPayloadBytes ||
      r.remaining() != static_cast<std::size_t>(*payload_size) + 32) {
    return std::nullopt;
  }
  const auto payload = r.Bytes(static_cast<std::size_t>(*payload_size));
  const auto mac = r.Bytes(32);
  if (!payload || !mac || r.remaining() != 0) return std::nullopt;
  e.sender = *sender;
  e.seq = *seq;
  e.t_us = *t_us;
  e.payload = *payload;
  e.mac = *mac;
  return e;
}

bool PayloadFits(const std::uint8_t* data, std::size_t size, std::int64_t hash,
                 std::span<const WireField> layout) {
  WireReader r(data, size);
  const auto h = r.I64();
  if (!h || *h != hash) return false;
  std::int32_t count = 0;
  for (const WireField f : layout) {
    switch (f) {
      case WireField::kI8:
        r.Skip(1);
        break;
      case WireField::kI16:
        r.Skip(2);
        break;
      case WireField::kI32:
      case WireField::kF32:
        r.Skip(4);
        break;
      case WireField::kI64:
      case WireField::kF64:
        r.Skip(8);
        break;
      case WireField::kString:
        r.String(kMaxTextBytes);
        break;
      case WireField::kCount: {
        const auto c = r.I32();
        if (!c || *c < 0 || *c > kMaxArrayCount) return false;
        count = *c;
        break;
      }
      case WireField::kArray16:
        r.Skip(static_cast<std::size_t>(count) * 2);
        break;
      case WireField::kArray32:
        r.Skip(static_cast<std::size_t>(count) * 4);
        break;
    }
    if (!r.ok()) return false;
  }
  return r.remaining() == 0;
}

}  // namespace idog::app::lcmbus
