// Decoding speed of the device codecs: one full URG-04LX MD scan block (682 readings, 2137
// bytes, real ranges) and one Create sensor stream frame (the driver's 10 packets, 27 bytes).
//   build/bench/device_bench
#include <benchmark/benchmark.h>

#include "devices/create/oi_codec.hpp"
#include "devices/hokuyo/scip_codec.hpp"
#include "tests/support/lidar_data.hpp"

namespace {

namespace scip = idog::devices::hokuyo;
namespace oi = idog::devices::create;

std::string RealBlock() {
  auto real =
      idog::testing::LoadMinesScans(IDOG_SHARED_DIR "/data/lidar/mines-urg04lx/exp1.dat", 1);
  std::vector<std::uint16_t> ranges =
      real.ranges.empty() ? std::vector<std::uint16_t>(682, 2345) : real.ranges[0];
  return scip::EncodeReply("MD0044072501000", "99", scip::EncodeScanLines(212387, ranges, 3));
}

void BM_UrgParseAndDecodeScan(benchmark::State& state) {
  const std::string block = RealBlock();
  scip::ReplyParser parser;
  for (auto _ : state) {
    parser.Feed(block);
    auto reply = parser.Next();
    const scip::ScanDecode d = scip::DecodeScan(*reply, 682, 3);
    benchmark::DoNotOptimize(d.block->ranges_mm.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * block.size()));
}
BENCHMARK(BM_UrgParseAndDecodeScan);

void BM_CreateStreamFrame(benchmark::State& state) {
  const std::vector<std::uint8_t> ids = {7, 9, 10, 11, 12, 22, 23, 25, 26, 35};
  oi::SensorState s;
  s.voltage_mv = 15850;
  s.charge_mah = 2650;
  s.capacity_mah = 2702;
  s.oi_mode = oi::OiMode::kSafe;
  const oi::Bytes frame = oi::EncodeStreamFrame(ids, s);
  oi::StreamParser parser(ids);
  oi::SensorState out;
  for (auto _ : state) {
    benchmark::DoNotOptimize(parser.Feed(frame, out));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * frame.size()));
}
BENCHMARK(BM_CreateStreamFrame);

}  // namespace

BENCHMARK_MAIN();
