#include "tests/emulators/urg_emulator.hpp"

#include <cmath>
#include <cstdio>

#include "devices/hokuyo/scip_codec.hpp"

namespace idog::testing {
namespace {

namespace asio = boost::asio;
namespace scip = idog::devices::hokuyo;

// The real unit's replies (../shared/data/lidar/urg04lx-info-replies/vv_pp_ii.scip).
std::string Info(const std::string& echo,
                 const std::vector<std::pair<std::string, std::string>>& items) {
  std::vector<std::string> lines;
  for (const auto& [k, v] : items) lines.push_back(scip::EncodeInfoLine(k, v));
  return scip::EncodeReply(echo, "00", lines);
}

}  // namespace

UrgEmulator::UrgEmulator(asio::any_io_executor executor, UrgEmulatorOptions options)
    : executor_(executor),
      options_(std::move(options)),
      pty_(executor),
      retry_(executor),
      stream_timer_(executor) {
  scip2_ = !options_.boots_in_scip11;
}

bool UrgEmulator::Start() {
  if (!pty_.Open(options_.link)) return false;
  Read();
  return true;
}

std::string UrgEmulator::path() const {
  return options_.link.empty() ? pty_.slave_path() : options_.link;
}

void UrgEmulator::Read() {
  const int gen = generation_;
  pty_.master().async_read_some(
      asio::buffer(buffer_), [this, gen](const boost::system::error_code& e, std::size_t n) {
        if (gen != generation_) return;
        if (e) {
          // EIO while no one holds the slave open: look again shortly.
          if (e == asio::error::operation_aborted || !pty_.is_open()) return;
          retry_.expires_after(std::chrono::milliseconds(10));
          retry_.async_wait([this, gen](const boost::system::error_code& te) {
            if (!te && gen == generation_) Read();
          });
          return;
        }
        for (std::size_t i = 0; i < n; ++i) {
          const char c = buffer_[i];
          if (c == '\n' || c == '\r') {
            if (!line_.empty()) OnLine(line_);
            line_.clear();
          } else if (line_.size() < 256) {
            line_.push_back(c);
          }
        }
        Read();
      });
}

void UrgEmulator::Write(std::string bytes) { writes_.Push(std::move(bytes)); }

void UrgEmulator::OnLine(const std::string& line) {
  commands_.push_back(line);
  // The echo is the command line itself (a tag after ';' included).
  const std::string cmd = line.substr(0, line.find(';'));
  if (!scip2_) {
    // SCIP 1.1 answers with a one-character status; only the switch is understood here.
    if (cmd == "SCIP2.0") {
      scip2_ = true;
      Write("SCIP2.0\n0\n\n");
    } else {
      Write(line + "\nE\n\n");
    }
    return;
  }
  const std::string op = cmd.substr(0, 2);
  if (cmd == "SCIP2.0") {
    Write(scip::EncodeReply(line, "0E", {}));  // Already in SCIP 2.0: unknown to it.
  } else if (op == "QT") {
    streaming_ = false;
    laser_on_ = false;
    stream_timer_.cancel();
    Write(scip::EncodeReply(line, "00", {}));
  } else if (op == "RS") {
    streaming_ = laser_on_ = false;
    stream_timer_.cancel();
    Write(scip::EncodeReply(line, "00", {}));
  } else if (op == "BM") {
    Write(scip::EncodeReply(line, laser_on_ ? "02" : "00", {}));
    laser_on_ = true;
  } else if (op == "VV") {
    Write(Info(line, {{"VEND", "Hokuyo Automatic Co.,Ltd."},
                      {"PROD", "SOKUIKI Sensor URG-04LX"},
                      {"FIRM", "3.1.00(18/Jan./2007)"},
                      {"PROT", "SCIP 2.0"},
                      {"SERI", "H0614967"}}));
  } else if (op == "PP") {
    Write(Info(line, {{"MODL", "URG-04LX(Hokuyo Automatic Co.,Ltd.)"},
                      {"DMIN", "20"},
                      {"DMAX", "5600"},
                      {"ARES", "1024"},
                      {"AMIN", "44"},
                      {"AMAX", "725"},
                      {"AFRT", "384"},
                      {"SCAN", "600"}}));
  } else if (op == "II") {
    Write(Info(line, {{"MODL", "URG-04LX(Hokuyo Automatic Co.,Ltd.)"},
                      {"LASR", laser_on_ ? "ON" : "OFF"},
                      {"SCSP", "Initial(600[rpm])<-Default setting by user"},
                      {"MESM", streaming_ ? "MEASURING" : "IDLE"},
                      {"SBPS", "19200[bps]<-Default setting by user"},
                      {"TIME", "081615"},
                      {"STAT", "Sensor works well."}}));
  } else if (op == "MD" || op == "GD") {
    const bool md = op == "MD";
    const std::size_t len = md ? 15 : 12;
    auto num = [&](std::size_t at, std::size_t n) -> int {
      if (cmd.size() < at + n) return -1;
      int v = 0;
      for (std::size_t i = at; i < at + n; ++i) {
        if (cmd[i] < '0' || cmd[i] > '9') return -1;
        v = v * 10 + (cmd[i] - '0');
      }
      return v;
    };
    const int start = num(2, 4), end = num(6, 4), cluster = num(10, 2);
    std::string status = "00";
    if (cmd.size() != len)
      status = "0C";
    else if (start < 0)
      status = "01";
    else if (end < 0)
      status = "02";
    else if (cluster < 0)
      status = "03";
    else if (end > 768)
      status = "04";
    else if (end < start)
      status = "05";
    else if (md && num(12, 1) < 0)
      status = "06";
    else if (md && num(13, 2) < 0)
      status = "07";
    else if (start != 44 || end != 725 || cluster > 1)
      status = "0C";  // Only the full range is emulated.
    if (status != "00") {
      Write(scip::EncodeReply(line, status, {}));
      return;
    }
    if (!md) {
      if (!laser_on_) {
        Write(scip::EncodeReply(line, "10", {}));
        return;
      }
      Write(scip::EncodeReply(line, "00", NextScanLines()));
      return;
    }
    Write(scip::EncodeReply(line, "00", {}));
    md_echo_ = line.substr(0, 13);
    md_remaining_ = num(13, 2);
    laser_on_ = streaming_ = true;
    stream_timer_.expires_after(options_.scan_period);
    Tick();
  } else {
    Write(scip::EncodeReply(line, "0E", {}));
  }
}

std::vector<std::string> UrgEmulator::NextScanLines() {
  std::vector<std::uint16_t> ranges = options_.scans.empty()
                                          ? std::vector<std::uint16_t>(682, 1000)
                                          : options_.scans[next_scan_ % options_.scans.size()];
  std::uint32_t ts;
  if (!options_.timestamps_ms.empty()) {
    ts = options_.timestamps_ms[next_scan_ % options_.timestamps_ms.size()];
  } else {
    ts = static_cast<std::uint32_t>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                        std::chrono::steady_clock::now() - epoch_)
                                        .count());
  }
  ++next_scan_;
  if (obstacle_mm_ > 0) {
    for (int i = 0; i < static_cast<int>(ranges.size()); ++i) {
      const double a = (44 + i - 384) * 360.0 / 1024.0;
      if (std::abs(a) <= obstacle_half_deg_) ranges[static_cast<std::size_t>(i)] = obstacle_mm_;
    }
  }
  return scip::EncodeScanLines(ts, ranges, 3);
}

std::string UrgEmulator::Block() {
  // The echo carries the remaining-scan count in place of NN (00 when continuous).
  char count[16];
  std::snprintf(count, sizeof count, "%02d", md_remaining_ > 0 ? md_remaining_ - 1 : 0);
  return scip::EncodeReply(md_echo_ + count, "99", NextScanLines());
}

void UrgEmulator::Tick() {
  const int gen = generation_;
  stream_timer_.async_wait([this, gen](const boost::system::error_code& e) {
    if (e || gen != generation_ || !streaming_) return;
    stream_timer_.expires_at(stream_timer_.expiry() + options_.scan_period);
    if (!stalled_) {
      Write(Block());
      ++blocks_sent_;
      if (md_remaining_ > 0 && --md_remaining_ == 0) {
        streaming_ = false;
        laser_on_ = false;
        return;
      }
    }
    Tick();
  });
}

void UrgEmulator::InjectObstacle(std::uint16_t range_mm, double half_width_deg) {
  obstacle_mm_ = range_mm;
  obstacle_half_deg_ = half_width_deg;
}

void UrgEmulator::InjectStall(bool stalled) { stalled_ = stalled; }

void UrgEmulator::InjectGarbage(const std::string& bytes) { Write(bytes); }

void UrgEmulator::HangUp() {
  ++generation_;
  streaming_ = false;
  laser_on_ = false;
  stream_timer_.cancel();
  retry_.cancel();
  writes_.Clear();
  line_.clear();
  pty_.Close();
}

bool UrgEmulator::Reappear() {
  scip2_ = !options_.boots_in_scip11;
  return Start();
}

}  // namespace idog::testing
