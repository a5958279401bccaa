#include "devices/hokuyo/scip_codec.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>

namespace idog::devices::hokuyo {
namespace {

constexpr std::size_t kMaxLine = 4096;  // Far beyond any SCIP line (64 + 1, or a long echo).

std::string Digits(int value, int width) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%0*d", width, value);
  return buf;
}

}  // namespace

char Checksum(std::string_view bytes) {
  unsigned sum = 0;
  for (unsigned char c : bytes) sum += c;
  return static_cast<char>((sum & 0x3F) + 0x30);
}

std::string EncodeValue(std::uint32_t value, int chars) {
  std::string out(static_cast<std::size_t>(chars), '0');
  for (int i = chars - 1; i >= 0; --i) {
    out[static_cast<std::size_t>(i)] = static_cast<char>((value & 0x3F) + 0x30);
    value >>= 6;
  }
  return out;
}

std::optional<std::uint32_t> DecodeValue(std::string_view chars) {
  std::uint32_t v = 0;
  for (unsigned char c : chars) {
    if (c < 0x30 || c > 0x6F) return std::nullopt;
    v = (v << 6) | (c - 0x30u);
  }
  return v;
}

std::string QtCommand() { return "QT\n"; }
std::string Scip20Command() { return "SCIP2.0\n"; }
std::string VvCommand() { return "VV\n"; }
std::string PpCommand() { return "PP\n"; }
std::string IiCommand() { return "II\n"; }
std::string BmCommand() { return "BM\n"; }

std::string MdCommand(int start, int end, int cluster, int interval, int scans) {
  return "MD" + Digits(start, 4) + Digits(end, 4) + Digits(cluster, 2) + Digits(interval, 1) +
         Digits(scans, 2) + "\n";
}

std::string GdCommand(int start, int end, int cluster) {
  return "GD" + Digits(start, 4) + Digits(end, 4) + Digits(cluster, 2) + "\n";
}

void ReplyParser::Feed(std::string_view bytes) {
  for (char c : bytes) {
    if (c == '\n') {
      if (last_cr_) {
        last_cr_ = false;  // The LF of a CR LF: the line already ended.
        continue;
      }
      EndLine();
    } else if (c == '\r') {
      EndLine();
      last_cr_ = true;
    } else {
      last_cr_ = false;
      if (line_.size() < kMaxLine) {
        line_.push_back(c);
      } else if (line_.size() == kMaxLine) {
        line_.push_back('\0');  // Mark it as oversized; it is dropped at its end.
      }
    }
  }
}

void ReplyParser::EndLine() {
  if (line_.size() > kMaxLine) {
    ++dropped_lines_;
    line_.clear();
    pending_.clear();  // The reply it belonged to is lost.
    return;
  }
  if (line_.empty()) {
    // The empty line closes a reply; an empty line with nothing before it is noise.
    if (!pending_.empty()) {
      Reply r;
      r.echo = pending_[0];
      if (pending_.size() >= 2) {
        const std::string& s = pending_[1];
        if (s.size() == 3) {
          r.status = s.substr(0, 2);
          r.status_sum_ok = Checksum(r.status) == s[2];
        } else {
          r.status = s;  // "0" of the SCIP2.0 switch, or something unexpected.
          r.status_sum_ok = s.size() == 1;
        }
        r.lines.assign(pending_.begin() + 2, pending_.end());
      } else {
        r.status_sum_ok = false;
      }
      ready_.push_back(std::move(r));
      pending_.clear();
    }
    return;
  }
  pending_.push_back(std::move(line_));
  line_.clear();
  if (pending_.size() > 256) {  // No reply is that long: garbage without empty lines.
    dropped_lines_ += static_cast<int>(pending_.size());
    pending_.clear();
  }
}

std::optional<Reply> ReplyParser::Next() {
  if (ready_head_ >= ready_.size()) {
    ready_.clear();
    ready_head_ = 0;
    return std::nullopt;
  }
  return std::move(ready_[ready_head_++]);
}

void ReplyParser::Clear() {
  line_.clear();
  pending_.clear();
  ready_.clear();
  ready_head_ = 0;
  last_cr_ = false;
}

bool LineSumOk(std::string_view line) {
  if (line.size() < 2) return false;
  const char sum = line.back();
  const std::string_view body = line.substr(0, line.size() - 1);
  if (Checksum(body) == sum) return true;
  return body.back() == ';' && Checksum(body.substr(0, body.size() - 1)) == sum;
}

std::map<std::string, std::string> ParseInfo(const Reply& reply, int* bad_lines) {
  std::map<std::string, std::string> items;
  for (const std::string& line : reply.lines) {
    const auto colon = line.find(':');
    const auto semi = line.rfind(';');
    if (!LineSumOk(line) || colon == std::string::npos || semi == std::string::npos ||
        semi < colon) {
      if (bad_lines) ++*bad_lines;
      continue;
    }
    items[line.substr(0, colon)] = line.substr(colon + 1, semi - colon - 1);
  }
  return items;
}

GeometryResult GeometryFromPp(const std::map<std::string, std::string>& items) {
  GeometryResult r;
  nav::ScanGeometry g;
  auto number = [&](const char* label, int& out) {
    const auto it = items.find(label);
    if (it == items.end()) {
      r.status = Status::Error(std::string("the sensor's PP reply has no ") + label);
      return false;
    }
    const std::string& v = it->second;
    const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
    if (ec != std::errc() || p == v.data()) {
      r.status =
          Status::Error(std::string("the sensor's PP item ") + label + " is not a number: " + v);
      return false;
    }
    return true;
  };
  if (!number("AMIN", g.first_step) || !number("AFRT", g.front_step) ||
      !number("ARES", g.steps_per_revolution) || !number("DMIN", g.min_range_mm) ||
      !number("DMAX", g.max_range_mm)) {
    return r;
  }
  int amax = 0;
  if (!number("AMAX", amax) || !number("SCAN", r.scan_rpm)) return r;
  // The reply is the sensor's word, not to be trusted: every item within what a SCIP 2.0
  // sensor can report, before it sizes a buffer or goes into an MD command (issue 15). MD's
  // step fields are four digits; ranges are at most 60 m on any URG, UTM or UST.
  const auto in = [](int v, int lo, int hi) { return v >= lo && v <= hi; };
  if (!in(g.steps_per_revolution, 1, 65536) || !in(g.first_step, 0, 9999) ||
      !in(amax, g.first_step, 9999) || !in(g.front_step, g.first_step, amax) ||
      amax >= g.steps_per_revolution) {
    r.status = Status::Error("the sensor's PP reply gives an impossible step range: AMIN " +
                             std::to_string(g.first_step) + ", AMAX " + std::to_string(amax) +
                             ", AFRT " + std::to_string(g.front_step) + ", ARES " +
                             std::to_string(g.steps_per_revolution));
    return r;
  }
  if (!in(g.min_range_mm, 0, 60000) || !in(g.max_range_mm, g.min_range_mm + 1, 60000) ||
      !in(r.scan_rpm, 1, 10000)) {
    r.status =
        Status::Error("the sensor's PP reply gives an impossible range or speed: DMIN " +
                      std::to_string(g.min_range_mm) + ", DMAX " + std::to_string(g.max_range_mm) +
                      ", SCAN " + std::to_string(r.scan_rpm));
    return r;
  }
  r.last_step = amax;
  r.geometry = g;
  return r;
}

ScanDecode DecodeScan(const Reply& reply, int expected, int chars_per_value) {
  ScanDecode d;
  if (expected < 0 || expected > 10000 || (chars_per_value != 2 && chars_per_value != 3)) {
    d.error = "impossible scan size: " + std::to_string(expected) + " readings of " +
              std::to_string(chars_per_value) + " characters";
    return d;
  }
  if (reply.lines.empty()) {
    d.error = "no time stamp line";
    return d;
  }
  const std::string& ts = reply.lines[0];
  if (ts.size() != 5 || !LineSumOk(ts)) {
    d.error = "bad time stamp line";
    return d;
  }
  std::string data;
  data.reserve(static_cast<std::size_t>(expected * chars_per_value));
  for (std::size_t i = 1; i < reply.lines.size(); ++i) {
    const std::string& line = reply.lines[i];
    if (line.size() < 2 || line.size() > 65 ||
        Checksum(std::string_view(line).substr(0, line.size() - 1)) != line.back()) {
      d.error = "checksum error in data line " + std::to_string(i);
      return d;
    }
    data.append(line, 0, line.size() - 1);
  }
  if (data.size() != static_cast<std::size_t>(expected * chars_per_value)) {
    d.error = "expected " + std::to_string(expected) + " readings, got " +
              std::to_string(data.size() / static_cast<std::size_t>(chars_per_value));
    return d;
  }
  ScanBlock b;
  const auto t = DecodeValue(std::string_view(ts).substr(0, 4));
  if (!t) {
    d.error = "bad character in the time stamp";
    return d;
  }
  b.timestamp_ms = *t;
  b.ranges_mm.reserve(static_cast<std::size_t>(expected));
  for (int i = 0; i < expected; ++i) {
    const auto v = DecodeValue(std::string_view(data).substr(
        static_cast<std::size_t>(i * chars_per_value), static_cast<std::size_t>(chars_per_value)));
    if (!v) {
      d.error = "bad character in reading " + std::to_string(i);
      return d;
    }
    b.ranges_mm.push_back(static_cast<std::uint16_t>(std::min<std::uint32_t>(*v, 65535)));
  }
  d.block = std::move(b);
  return d;
}

std::string EncodeReply(std::string_view echo, std::string_view status,
                        const std::vector<std::string>& payload_lines) {
  std::string out(echo);
  out += '\n';
  out += status;
  if (status.size() == 2) out += Checksum(status);
  out += '\n';
  for (const std::string& l : payload_lines) {
    out += l;
    out += '\n';
  }
  out += '\n';
  return out;
}

std::vector<std::string> EncodeScanLines(std::uint32_t timestamp_ms,
                                         const std::vector<std::uint16_t>& ranges_mm,
                                         int chars_per_value) {
  std::vector<std::string> lines;
  std::string ts = EncodeValue(timestamp_ms & 0xFFFFFF, 4);
  ts += Checksum(ts);
  lines.push_back(ts);
  std::string data;
  for (std::uint16_t r : ranges_mm) data += EncodeValue(r, chars_per_value);
  for (std::size_t i = 0; i < data.size(); i += 64) {
    std::string l = data.substr(i, 64);
    l += Checksum(l);
    lines.push_back(l);
  }
  return lines;
}

std::string EncodeInfoLine(std::string_view label, std::string_view value) {
  std::string body(label);
  body += ':';
  body += value;
  std::string line = body + ';';
  line += Checksum(body);
  return line;
}

int ReadingCount(int start, int end, int cluster) {
  const int c = std::max(cluster, 1);
  return (end - start + 1 + c - 1) / c;
}

}  // namespace idog::devices::hokuyo
