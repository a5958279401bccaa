// Writes seed inputs for the fuzz targets into DIR/<target>/ (scripts/fuzz-regress and
// scripts/fuzz run it): each decoder's valid input, made by the project's own encoders, so
// that fuzzing starts from what the devices and the bus really send. The real captures in
// ../shared/data are added as corpora by the scripts, never copied into the repository.
#include <linux/input.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "app/lcm/convert.hpp"
#include "devices/create/oi_codec.hpp"
#include "devices/hokuyo/scip_codec.hpp"
#include "devices/media/jpeg.hpp"
#include "idog_lcm/signed_t.hpp"
#include "tests/support/avi_builder.hpp"

namespace fs = std::filesystem;
using namespace idog;

namespace {

void Write(const fs::path& dir, const std::string& name, const std::vector<std::uint8_t>& bytes) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

std::vector<std::uint8_t> Raw(const std::string& s) { return {s.begin(), s.end()}; }

template <class L>
std::vector<std::uint8_t> Encode(const L& l) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(l.getEncodedSize()));
  l.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

// fuzz_udpm's records: a sender byte, a 16-bit length, the bytes (fuzz_udpm.cpp).
void Record(std::vector<std::uint8_t>& out, std::uint8_t who, const std::vector<std::uint8_t>& b) {
  out.push_back(who);
  out.push_back(static_cast<std::uint8_t>(b.size() >> 8));
  out.push_back(static_cast<std::uint8_t>(b.size()));
  out.insert(out.end(), b.begin(), b.end());
}

std::vector<std::uint8_t> Be32(std::initializer_list<std::uint32_t> xs) {
  std::vector<std::uint8_t> v;
  for (std::uint32_t x : xs) {
    for (int s = 24; s >= 0; s -= 8) v.push_back(static_cast<std::uint8_t>(x >> s));
  }
  return v;
}

template <class M>
void Lcm(const fs::path& dir, int channel, const M& m) {
  auto payload = Encode(app::lcmbus::ToLcm(m));
  // The raw UDP path: the message signed by a key holder, whole (fragment code 0) and cut into
  // fragments of 97 and 291 bytes, in order and in reverse with a duplicate.
  for (const auto& [code, order] : std::vector<std::pair<int, int>>{{0, 0}, {1, 0}, {3, 3}}) {
    std::vector<std::uint8_t> record, body = payload;
    body.insert(body.begin(), static_cast<std::uint8_t>(channel | code << 4));
    Record(record, static_cast<std::uint8_t>(0x80 | order << 3), body);
    Write(dir.parent_path() / "fuzz_udpm",
          std::string(M::kChannel) + "_" + std::to_string(code) + "_" + std::to_string(order),
          record);
  }
  auto signed_seed = payload;
  signed_seed.insert(signed_seed.begin(), static_cast<std::uint8_t>(channel << 1 | 1));
  Write(dir, std::string("signed_") + M::kChannel, signed_seed);
  idog_lcm::signed_t s;
  s.sender = "laser/host/1/abcd";
  s.seq = 1;
  s.t_us = 1'700'000'000'000'000;
  s.payload = payload;
  s.payload_size = static_cast<std::int32_t>(payload.size());
  auto datagram = Encode(s);
  datagram.insert(datagram.begin(), static_cast<std::uint8_t>(channel << 1));
  Write(dir, std::string("unsigned_") + M::kChannel, datagram);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds DIR\n");
    return 2;
  }
  const fs::path root = argv[1];
  using namespace devices::hokuyo;
  std::vector<std::string> lines = EncodeScanLines(1234, std::vector<std::uint16_t>(682, 1500), 3);
  lines.insert(lines.begin(), "0000" + std::string(1, static_cast<char>(0x30)));
  Write(root / "fuzz_scip", "md", Raw(EncodeReply("MD0044072501000", "99", lines)));
  Write(root / "fuzz_scip", "pp",
        Raw(EncodeReply("PP", "00",
                        {EncodeInfoLine("MODL", "URG-04LX(Hokuyo Automatic Co.,Ltd.)"),
                         EncodeInfoLine("DMIN", "20"), EncodeInfoLine("DMAX", "5600"),
                         EncodeInfoLine("ARES", "1024"), EncodeInfoLine("AMIN", "44"),
                         EncodeInfoLine("AMAX", "725"), EncodeInfoLine("AFRT", "384"),
                         EncodeInfoLine("SCAN", "600")})));

  using namespace devices::create;
  const std::vector<std::uint8_t> ids = {7,  9,  10, 11, 12, 13, 14, 19, 20,
                                         21, 22, 23, 24, 25, 26, 34, 35};
  SensorState st;
  st.distance_mm = 12;
  auto frames = EncodeStreamFrame(ids, st);
  const auto again = EncodeStreamFrame(ids, st);
  frames.insert(frames.end(), again.begin(), again.end());
  frames.insert(frames.begin(), 0);
  Write(root / "fuzz_oi", "stream", frames);

  using namespace app;
  const fs::path lcm = root / "fuzz_lcm";
  Lcm(lcm, 0, msg::Vision{1, 2, true, 200, 330.5, 210.25, 0.75, 3.5, "lines"});
  msg::Scan scan;
  scan.ranges_mm.assign(682, 1500);
  Lcm(lcm, 1, scan);
  Lcm(lcm, 2, msg::Obstacles{5, 6, {{0.5, -0.25}, {1.0, 0.125}}});
  Lcm(lcm, 3, msg::Drive{7, nav::DriveFromCurvature(0.3, 0.5), false});
  msg::Base base;
  base.battery_percent = 80;
  Lcm(lcm, 4, base);
  Lcm(lcm, 5, msg::User{9, msg::User::Kind::kAction, access::UserAction::kStart, {}, "handle"});
  msg::Status status;
  status.transition =
      nav::GuideTransition{std::chrono::seconds(3), nav::GuideState::kGuiding,
                           nav::GuideState::kAvoiding, nav::GuideReason::kObstacleAhead};
  Lcm(lcm, 6, status);
  msg::Speech sp;
  sp.announcement = {"Obstacle ahead.", access::Priority::kUrgent, "obstacle", "obstacle", {}};
  Lcm(lcm, 7, sp);
  Lcm(lcm, 8, msg::Haptic{1, access::HapticCue::kObstacleLeft});
  Lcm(lcm, 9, msg::Handle{1, true, "/dev/input/idog-handle"});
  Lcm(lcm, 10, msg::Tune{1, "control.kp", 2.5, "web page"});
  Lcm(lcm, 11, msg::Event{1, "robot", "ready"});
  // The two datagrams that ended any daemon through liblcm 1.3.1: a first fragment, then a
  // fragment shorter than the long header.
  {
    std::vector<std::uint8_t> first = Be32({0x4c433033, 1, 1000, 12});
    const std::uint8_t fragment_0_of_2[] = {0, 0, 0, 2};
  first.insert(first.end(), std::begin(fragment_0_of_2), std::end(fragment_0_of_2));
    for (char c : std::string("IDOG_DRIVE")) first.push_back(static_cast<std::uint8_t>(c));
    first.push_back(0);
    first.insert(first.end(), 100, 'x');
    std::vector<std::uint8_t> record;
    Record(record, 1, first);
    Record(record, 1, Be32({0x4c433033, 1, 1000, 4}));
    Write(root / "fuzz_udpm", "liblcm_short_fragment", record);
  }

  std::vector<std::uint8_t> events = {0x80};
  for (const auto& [code, value] :
       std::vector<std::pair<int, int>>{{KEY_ENTER, 1}, {KEY_ENTER, 0}, {KEY_VOLUMEUP, 2}}) {
    input_event e{};
    e.type = EV_KEY;
    e.code = static_cast<std::uint16_t>(code);
    e.value = value;
    const auto* p = reinterpret_cast<const std::uint8_t*>(&e);
    events.insert(events.end(), p, p + sizeof e);
    input_event syn{};
    const auto* q = reinterpret_cast<const std::uint8_t*>(&syn);
    events.insert(events.end(), q, q + sizeof syn);
  }
  Write(root / "fuzz_input", "events", events);
  const char keys[] = "\x01\x1b[A\x1b[D \x1b[15~+-wsmx\x1b";
  Write(root / "fuzz_input", "keys", Raw(std::string(keys, sizeof keys - 1)));

  // A recording: small frames in the layout FFmpeg writes, and OpenDML's with a 'rec ' list.
  std::vector<std::vector<std::uint8_t>> jpegs;
  for (int i = 0; i < 3; ++i) {
    cv::Mat m(24, 32, CV_8UC3, cv::Scalar(40 * i, 90, 200 - 30 * i));
    m(cv::Rect(4 + 6 * i, 4, 8, 12)).setTo(cv::Scalar(255, 255, 255));
    std::vector<std::uint8_t> j;
    media::EncodeJpegNative(m, 75, j);
    jpegs.push_back(j);
  }
  Write(root / "fuzz_avi", "jpeg", jpegs[0]);
  Write(root / "fuzz_avi", "avi", test::MjpegAvi(32, 24, 15, jpegs));
  auto odml =
      test::List("RIFF", "AVI ",
                 {test::VideoHeader(32, 24, 15, 2),
                  test::List("LIST", "movi",
                             {test::Chunk("00dc", jpegs[0]), test::Chunk("00dc", {}),
                              test::List("LIST", "rec ", {test::Chunk("00dc", jpegs[1])})})});
  const auto avix =
      test::List("RIFF", "AVIX", {test::List("LIST", "movi", {test::Chunk("00dc", jpegs[2])})});
  odml.insert(odml.end(), avix.begin(), avix.end());
  Write(root / "fuzz_avi", "odml", odml);
  return 0;
}
