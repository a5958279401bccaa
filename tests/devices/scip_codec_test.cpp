#include "devices/hokuyo/scip_codec.hpp"

#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "tests/support/lidar_data.hpp"

namespace idog::devices::hokuyo {
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<Reply> ParseAll(const std::string& bytes) {
  ReplyParser p;
  p.Feed(bytes);
  std::vector<Reply> out;
  while (auto r = p.Next()) out.push_back(*r);
  return out;
}

TEST(ScipCodec, ChecksumsOfTheSpecsStatusLines) {
  EXPECT_EQ(Checksum("00"), 'P');
  EXPECT_EQ(Checksum("99"), 'b');
  EXPECT_EQ(Checksum("01"), 'Q');
  EXPECT_EQ(Checksum("02"), 'R');
  EXPECT_EQ(Checksum("04"), 'T');
  EXPECT_EQ(Checksum("05"), 'U');
  EXPECT_EQ(Checksum("0E"), 'e');
  EXPECT_EQ(Checksum("0cfS"), '<');
}

TEST(ScipCodec, CharacterEncodingsOfTheSpec) {
  EXPECT_EQ(EncodeValue(1234, 2), "CB");
  EXPECT_EQ(EncodeValue(5432, 3), "1Dh");
  EXPECT_EQ(EncodeValue(16000000, 4), "m2@0");
  EXPECT_EQ(EncodeValue(2229, 3), "0Re");
  EXPECT_EQ(*DecodeValue("1Dh"), 5432u);
  EXPECT_EQ(*DecodeValue("m2@0"), 16000000u);
  EXPECT_FALSE(DecodeValue("1D~"));
  EXPECT_FALSE(DecodeValue(std::string("1\x10h")));
}

TEST(ScipCodec, CommandsByteForByte) {
  EXPECT_EQ(GdCommand(218, 223, 1), "GD0218022301\n");
  EXPECT_EQ(MdCommand(44, 725, 1, 0, 0), "MD0044072501000\n");
  EXPECT_EQ(QtCommand(), "QT\n");
  EXPECT_EQ(Scip20Command(), "SCIP2.0\n");
  EXPECT_EQ(ReadingCount(44, 725, 1), 682);
  EXPECT_EQ(ReadingCount(44, 725, 0), 682);
  EXPECT_EQ(ReadingCount(44, 725, 3), 228);
}

TEST(ScipCodec, WorkedGdExchange) {
  // Spec 6.2: 44 bytes.
  const std::string expected = "GD0218022301\n00P\n0cfS<\n0Re0RY0RW0RO0RO0RO>\n\n";
  const std::string encoded = EncodeReply(
      "GD0218022301", "00", EncodeScanLines(212387, {2229, 2217, 2215, 2207, 2207, 2207}, 3));
  EXPECT_EQ(encoded, expected);
  EXPECT_EQ(encoded.size(), 44u);
  const auto replies = ParseAll(expected);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].echo, "GD0218022301");
  EXPECT_EQ(replies[0].status, "00");
  const ScanDecode d = DecodeScan(replies[0], 6, 3);
  ASSERT_TRUE(d.block) << d.error;
  EXPECT_EQ(d.block->timestamp_ms, 212387u);
  EXPECT_EQ(d.block->ranges_mm, (std::vector<std::uint16_t>{2229, 2217, 2215, 2207, 2207, 2207}));
}

TEST(ScipCodec, WorkedMsBlockUsesTwoCharacterValues) {
  const std::string block = "MS0218022301000\n99b\n0cfS<\nReRYRWRORORO^\n\n";
  EXPECT_EQ(EncodeReply("MS0218022301000", "99",
                        EncodeScanLines(212387, {2229, 2217, 2215, 2207, 2207, 2207}, 2)),
            block);
  const auto r = ParseAll(block);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].status, "99");
  EXPECT_EQ(DecodeScan(r[0], 6, 2).block->ranges_mm[0], 2229);
}

TEST(ScipCodec, StatusRepliesAndTheScip20Switch) {
  const auto r = ParseAll("BM\n02R\n\nSCIP2.0\n0\n\nXX\n0Ee\n\nMD0725004401000\n05U\n\n");
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].status, "02");
  EXPECT_TRUE(r[0].status_sum_ok);
  EXPECT_EQ(r[1].status, "0");
  EXPECT_EQ(r[2].status, "0E");
  EXPECT_EQ(r[3].status, "05");
  EXPECT_FALSE(ParseAll("QT\n00Q\n\n")[0].status_sum_ok);
}

TEST(ScipCodec, AcceptsCrAndCrLfLineEnds) {
  const auto r = ParseAll("QT\r\n00P\r\n\r\nBM\r00P\r\r");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].echo, "QT");
  EXPECT_EQ(r[1].echo, "BM");
}

TEST(ScipCodec, RealVvPpIiRepliesParseAndReencodeExactly) {
  const std::string bytes = ReadFile(IDOG_LIDAR_DIR "/urg04lx-info-replies/vv_pp_ii.scip");
  ASSERT_EQ(bytes.size(), 467u);
  const auto r = ParseAll(bytes);
  ASSERT_EQ(r.size(), 3u);
  std::string again;
  for (const Reply& reply : r) {
    EXPECT_TRUE(reply.status_sum_ok);
    int bad = 0;
    const auto items = ParseInfo(reply, &bad);
    EXPECT_EQ(bad, 0) << reply.echo;
    std::vector<std::string> lines;
    for (const std::string& l : reply.lines) {
      const auto colon = l.find(':');
      lines.push_back(EncodeInfoLine(l.substr(0, colon), items.at(l.substr(0, colon))));
    }
    again += EncodeReply(reply.echo, reply.status, lines);
  }
  EXPECT_EQ(again, bytes);
  const auto pp = ParseInfo(r[1]);
  const GeometryResult g = GeometryFromPp(pp);
  ASSERT_TRUE(g.geometry) << g.status.message();
  EXPECT_EQ(g.geometry->first_step, 44);
  EXPECT_EQ(g.geometry->front_step, 384);
  EXPECT_EQ(g.geometry->steps_per_revolution, 1024);
  EXPECT_EQ(g.geometry->min_range_mm, 20);
  EXPECT_EQ(g.geometry->max_range_mm, 5600);
  EXPECT_EQ(g.scan_rpm, 600);
  EXPECT_EQ(ParseInfo(r[2]).at("STAT"), "Sensor works well.");
  EXPECT_EQ(ParseInfo(r[0]).at("PROT"), "SCIP 2.0");
}

TEST(ScipCodec, PpWithoutAnItemSaysWhich) {
  std::map<std::string, std::string> pp = {{"AMIN", "44"}, {"AMAX", "725"}, {"AFRT", "384"},
                                           {"ARES", "x"},  {"DMIN", "20"},  {"DMAX", "5600"}};
  const GeometryResult g = GeometryFromPp(pp);
  EXPECT_FALSE(g.geometry);
  EXPECT_NE(g.status.message().find("ARES"), std::string::npos);
}

// A PP reply is the sensor's word: AMAX = 10^9 or AMIN = -2^31 overflowed the driver's
// arithmetic (UBSan) and made it reserve what it could not; a negative AMIN or an AMAX past the
// resolution gave a malformed MD command (issue 15). Each is refused with the values named.
TEST(ScipCodec, PpValuesNoSensorCanHaveAreRefused) {
  const std::map<std::string, std::string> real = {
      {"AMIN", "44"}, {"AMAX", "725"},  {"AFRT", "384"}, {"ARES", "1024"},
      {"DMIN", "20"}, {"DMAX", "5600"}, {"SCAN", "600"}};
  ASSERT_TRUE(GeometryFromPp(real).geometry);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"AMAX", "1000000000"}, {"AMIN", "-2147483648"}, {"AMIN", "-1"},  {"AMAX", "1024"},
      {"AMAX", "43"},         {"AFRT", "800"},         {"AFRT", "10"},  {"ARES", "0"},
      {"ARES", "-1024"},      {"ARES", "2147483647"},  {"DMIN", "-5"},  {"DMAX", "20"},
      {"DMAX", "2000000000"}, {"SCAN", "0"},           {"SCAN", "-600"}};
  for (const auto& [label, value] : bad) {
    auto pp = real;
    pp[label] = value;
    const GeometryResult g = GeometryFromPp(pp);
    EXPECT_FALSE(g.geometry) << label << " = " << value;
    EXPECT_NE(g.status.message().find(label), std::string::npos) << g.status.message();
  }
}

TEST(ScipCodec, AScanOfImpossibleSizeIsRefusedNotAllocated) {
  Reply r;
  r.lines = {"00000"};  // The sizes are refused before the lines are looked at.
  EXPECT_TRUE(DecodeScan(r, 2'000'000'000, 3).error.find("impossible") != std::string::npos);
  EXPECT_TRUE(DecodeScan(r, -1, 3).error.find("impossible") != std::string::npos);
  EXPECT_TRUE(DecodeScan(r, 682, 7).error.find("impossible") != std::string::npos);
}

// The first n real scans with their time stamps.
std::vector<ScanBlock> Exp1Scans(int n) {
  const auto real = testing::LoadMinesScans(IDOG_LIDAR_DIR "/mines-urg04lx/exp1.dat", n);
  std::vector<ScanBlock> scans;
  for (std::size_t i = 0; i < real.ranges.size(); ++i)
    scans.push_back({real.timestamps_ms[i], real.ranges[i]});
  return scans;
}

TEST(ScipCodec, RealMdStreamDecodesToTheRealScansAndReencodesByteForByte) {
  const std::string bytes =
      ReadFile(IDOG_LIDAR_DIR "/mines-urg04lx/exp1_first10_MD0044072501000.scip");
  ASSERT_EQ(bytes.size(), 21391u);
  const auto r = ParseAll(bytes);
  ASSERT_EQ(r.size(), 11u);
  EXPECT_EQ(r[0].echo, "MD0044072501000");
  EXPECT_EQ(r[0].status, "00");
  const auto scans = Exp1Scans(10);
  ASSERT_EQ(scans.size(), 10u);
  std::string again = EncodeReply("MD0044072501000", "00", {});
  for (int i = 0; i < 10; ++i) {
    const Reply& block = r[static_cast<std::size_t>(i + 1)];
    EXPECT_EQ(block.status, "99");
    const ScanDecode d = DecodeScan(block, 682, 3);
    ASSERT_TRUE(d.block) << d.error;
    EXPECT_EQ(d.block->ranges_mm, scans[static_cast<std::size_t>(i)].ranges_mm) << "scan " << i;
    EXPECT_EQ(d.block->timestamp_ms, scans[static_cast<std::size_t>(i)].timestamp_ms);
    again += EncodeReply(block.echo, "99",
                         EncodeScanLines(d.block->timestamp_ms, d.block->ranges_mm, 3));
  }
  EXPECT_EQ(again, bytes);
  // A value split across two data lines (spec 6.5): step 641 = 4855 mm.
  EXPECT_EQ(DecodeScan(r[1], 682, 3).block->ranges_mm[641 - 44], 4855);
  EXPECT_EQ(r[1].lines[28].substr(63, 1), "1");
  EXPECT_EQ(r[1].lines[29].substr(0, 2), ";g");
}

TEST(ScipCodec, ABadSumOrAShortBlockDropsTheScanWithAReason) {
  const std::string good = EncodeReply(
      "GD0218022301", "00", EncodeScanLines(212387, {2229, 2217, 2215, 2207, 2207, 2207}, 3));
  std::string corrupt = good;
  corrupt[26] = '1';  // Inside the data line.
  ScanDecode d = DecodeScan(ParseAll(corrupt)[0], 6, 3);
  EXPECT_FALSE(d.block);
  EXPECT_NE(d.error.find("checksum"), std::string::npos);
  d = DecodeScan(ParseAll(good)[0], 7, 3);
  EXPECT_FALSE(d.block);
  EXPECT_NE(d.error.find("expected 7"), std::string::npos);
}

TEST(ScipCodec, GarbageNeverCrashesAndGoodRepliesSurviveIt) {
  std::mt19937 rng(1);
  std::string noise;
  for (int i = 0; i < 20000; ++i) noise.push_back(static_cast<char>(rng() & 0xFF));
  ReplyParser p;
  p.Feed(noise);
  p.Feed(std::string(10000, 'x'));  // An endless line.
  p.Feed("\n\n");
  while (p.Next()) {
  }
  p.Feed("QT\n00P\n\n");
  std::optional<Reply> last;
  while (auto r = p.Next()) last = r;
  ASSERT_TRUE(last);
  EXPECT_EQ(last->echo, "QT");
  EXPECT_GE(p.dropped_lines(), 1);
  // Random replies decode to errors, not crashes.
  for (int k = 0; k < 200; ++k) {
    Reply r;
    r.echo = "MD";
    for (int l = 0; l < 3; ++l) {
      std::string line;
      for (int i = 0; i < static_cast<int>(rng() % 70); ++i)
        line.push_back(static_cast<char>(rng() & 0xFF));
      r.lines.push_back(line);
    }
    (void)DecodeScan(r, 682, 3);
    (void)ParseInfo(r);
  }
}

}  // namespace
}  // namespace idog::devices::hokuyo
