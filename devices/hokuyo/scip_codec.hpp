// The Hokuyo SCIP 2.0 protocol (../shared/specs/scip2.md), as pure functions: bytes in, structs
// out, and back. No I/O: the driver and the emulator share this code, and the tests check it
// byte for byte against the spec's worked examples and the real URG-04LX captures.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "nav_core/laser/laser_scan.hpp"
#include "nav_core/common/status.hpp"

namespace idog::devices::hokuyo {

// The line checksum: ((sum of the bytes) & 0x3F) + 0x30 (spec 2.1).
char Checksum(std::string_view bytes);

// Character encodings of numbers (spec 3): 6-bit groups + 0x30, most significant first.
std::string EncodeValue(std::uint32_t value, int chars);
std::optional<std::uint32_t> DecodeValue(std::string_view chars);  // nullopt off 0x30..0x6F.

// Commands, with their LF terminator (spec 5).
std::string QtCommand();
std::string Scip20Command();
std::string VvCommand();
std::string PpCommand();
std::string IiCommand();
std::string BmCommand();
// MD (3-char values): steps start..end, cluster, scan interval, number of scans (0 = until QT).
std::string MdCommand(int start, int end, int cluster, int interval, int scans);
std::string GdCommand(int start, int end, int cluster);

// One reply as framed on the wire: the echo line, the status line, payload lines, up to the
// empty line that ends it. Payload lines keep their checksum character.
struct Reply {
  std::string echo;
  std::string status;  // "00", "99", ... ("0" for the SCIP2.0 switch).
  bool status_sum_ok = true;
  std::vector<std::string> lines;
};

// Splits a byte stream into replies. Feed bytes as they arrive; take complete replies with
// Next(). Accepts LF, CR or CR LF line ends. Never throws; oversized lines are dropped and
// counted (garbage on the line cannot grow memory without bound).
class ReplyParser {
 public:
  void Feed(std::string_view bytes);
  std::optional<Reply> Next();
  void Clear();
  int dropped_lines() const { return dropped_lines_; }

 private:
  std::string line_;
  bool last_cr_ = false;
  std::vector<std::string> pending_;  // Lines of the reply being read.
  std::vector<Reply> ready_;
  std::size_t ready_head_ = 0;
  int dropped_lines_ = 0;
  void EndLine();
};

// A data or info line's checksum is right: over all bytes before it (data lines), or over all
// but a trailing ';' (VV/PP/II "LABEL:value;S" lines; spec 2.1).
bool LineSumOk(std::string_view line_with_sum);

// The LABEL:value items of a VV, PP or II reply; lines with a bad sum are left out and
// counted in *bad_lines.
std::map<std::string, std::string> ParseInfo(const Reply& reply, int* bad_lines = nullptr);

// The scan geometry from a PP reply's items; an error naming the item when one is missing or
// not a number.
struct GeometryResult {
  std::optional<nav::ScanGeometry> geometry;
  int last_step = 725;  // AMAX.
  int scan_rpm = 600;
  Status status = Status::Ok();
};
GeometryResult GeometryFromPp(const std::map<std::string, std::string>& items);

// One scan block of an MD/GD reply: time stamp and readings (spec 5.8-5.10).
struct ScanBlock {
  std::uint32_t timestamp_ms = 0;
  std::vector<std::uint16_t> ranges_mm;
};
struct ScanDecode {
  std::optional<ScanBlock> block;
  std::string error;  // Why the block was dropped: a bad sum, a wrong count, a bad character.
};
// `chars_per_value` is 3 for MD/GD, 2 for MS/GS; `expected` the number of readings.
ScanDecode DecodeScan(const Reply& reply, int expected, int chars_per_value);

// Encoders for the emulator: whole replies as the sensor sends them.
std::string EncodeReply(std::string_view echo, std::string_view status,
                        const std::vector<std::string>& payload_lines);
// Data payload lines (64 characters each plus sum) for readings, after the time stamp line.
std::vector<std::string> EncodeScanLines(std::uint32_t timestamp_ms,
                                         const std::vector<std::uint16_t>& ranges_mm,
                                         int chars_per_value);
// An info line "LABEL:value;S".
std::string EncodeInfoLine(std::string_view label, std::string_view value);

// Readings for steps start..end with clusters of c (spec 5.10).
int ReadingCount(int start, int end, int cluster);

}  // namespace idog::devices::hokuyo
