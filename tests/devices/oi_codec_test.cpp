#include "devices/create/oi_codec.hpp"

#include <random>

#include <gtest/gtest.h>

namespace idog::devices::create {
namespace {

TEST(OiCodec, WorkedCommandsByteForByte) {
  Bytes start = Start();
  const Bytes safe = Safe();
  start.push_back(safe[0]);
  EXPECT_EQ(start, (Bytes{0x80, 0x83}));
  EXPECT_EQ(Drive(200, nav::kRadiusStraight), (Bytes{0x89, 0x00, 0xC8, 0x80, 0x00}));
  EXPECT_EQ(Drive(100, 1), (Bytes{0x89, 0x00, 0x64, 0x00, 0x01}));
  EXPECT_EQ(Drive(100, -1), (Bytes{0x89, 0x00, 0x64, 0xFF, 0xFF}));
  EXPECT_EQ(Drive(-200, 500), (Bytes{0x89, 0xFF, 0x38, 0x01, 0xF4}));
  EXPECT_EQ(Drive(-500, -2000), (Bytes{0x89, 0xFE, 0x0C, 0xF8, 0x30}));
  EXPECT_EQ(Drive(0, 0), (Bytes{0x89, 0, 0, 0, 0}));
  EXPECT_EQ(DriveDirect(100, -100), (Bytes{145, 0, 100, 255, 156}));
  EXPECT_EQ(Leds(2, 0, 255), (Bytes{139, 2, 0, 255}));
  EXPECT_EQ(Song(0, {{72, 32}, {76, 32}}), (Bytes{140, 0, 2, 72, 32, 76, 32}));
  EXPECT_EQ(Play(0), (Bytes{141, 0}));
  EXPECT_EQ(Sensors(7), (Bytes{142, 7}));
  EXPECT_EQ(QueryList({7, 9, 35}), (Bytes{149, 3, 7, 9, 35}));
  EXPECT_EQ(Stream({7, 19, 35}), (Bytes{148, 3, 7, 19, 35}));
  EXPECT_EQ(PauseResume(false), (Bytes{150, 0}));
  EXPECT_EQ(Full(), (Bytes{132}));
}

TEST(OiCodec, DriveClampsButKeepsTheSpecialRadii) {
  EXPECT_EQ(Drive(900, 5000), Drive(500, 2000));
  EXPECT_EQ(Drive(-900, -5000), Drive(-500, -2000));
  EXPECT_EQ(Drive(100, 32767), (Bytes{0x89, 0x00, 0x64, 0x7F, 0xFF}));
  EXPECT_EQ(Encode(nav::DriveCommand::Stop()), Drive(0, nav::kRadiusStraight));
  EXPECT_EQ(Encode(nav::DriveCommand::Direct(120, 80)), DriveDirect(120, 80));
}

TEST(OiCodec, OneShotReadsDecode) {
  SensorState s;
  const std::uint8_t bumps[] = {0x05};
  ASSERT_TRUE(ApplyPacket(7, bumps, 1, s));
  EXPECT_TRUE(s.bump_right);
  EXPECT_TRUE(s.wheel_drop_right);
  EXPECT_FALSE(s.bump_left);
  const std::uint8_t mode[] = {0x02}, volts[] = {0x3D, 0xEA}, amps[] = {0xFA, 0xF6};
  ApplyPacket(35, mode, 1, s);
  ApplyPacket(22, volts, 2, s);
  ApplyPacket(23, amps, 2, s);
  EXPECT_EQ(s.oi_mode, OiMode::kSafe);
  EXPECT_EQ(s.voltage_mv, 15850);
  EXPECT_EQ(s.current_ma, -1290);
  EXPECT_FALSE(ApplyPacket(22, volts, 1, s));  // Wrong size.
  EXPECT_FALSE(ApplyPacket(99, volts, 2, s));  // Unknown id.
}

TEST(OiCodec, GroupSixReplyOfTheSpec) {
  const Bytes g6 = {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xFF, 0x00, 0x00,
                    0x19, 0xFF, 0xFD, 0x00, 0x3D, 0xEA, 0xFA, 0xF6, 0x1B, 0x0A, 0x5A, 0x0A, 0x8E,
                    0x00, 0x0C, 0x05, 0xF0, 0x05, 0xD0, 0x06, 0x4C, 0x06, 0x22, 0x00, 0x00, 0x00,
                    0x00, 0x02, 0x00, 0x00, 0x00, 0x00, 0xC8, 0x80, 0x00, 0x00, 0x00, 0x00, 0x00};
  ASSERT_EQ(g6.size(), 52u);
  SensorState s;
  ASSERT_TRUE(ApplyPacket(6, g6.data(), g6.size(), s));
  EXPECT_FALSE(s.AnyBump() || s.AnyCliff() || s.AnyWheelDrop());
  EXPECT_EQ(s.ir, 255);
  EXPECT_EQ(s.distance_mm, 25);
  EXPECT_EQ(s.angle_deg, -3);
  EXPECT_EQ(s.voltage_mv, 15850);
  EXPECT_EQ(s.current_ma, -1290);
  EXPECT_EQ(s.temperature_c, 27);
  EXPECT_EQ(s.charge_mah, 2650);
  EXPECT_EQ(s.capacity_mah, 2702);
  EXPECT_EQ(s.oi_mode, OiMode::kSafe);
  EXPECT_EQ(s.requested_velocity_mm_s, 200);
  EXPECT_EQ(s.requested_radius_mm, -32768);
  EXPECT_EQ(*s.BatteryPercent(), 98);
  // And back: the emulator's encoding of the same state gives the same bytes where the
  // guide tracks them (the cliff signals are not tracked and come back as 0).
  Bytes again = EncodePacket(6, s);
  ASSERT_EQ(again.size(), 52u);
  for (std::size_t i : {0u,  10u, 12u, 13u, 14u, 15u, 17u, 18u, 19u, 20u,
                        21u, 22u, 23u, 24u, 25u, 40u, 44u, 45u, 46u, 47u}) {
    EXPECT_EQ(again[i], g6[i]) << "byte " << i;
  }
}

TEST(OiCodec, StreamFramesOfTheSpecWithTheHeaderIncludedChecksum) {
  SensorState s;
  s.bump_right = s.wheel_drop_right = true;
  s.distance_mm = -12;
  s.oi_mode = OiMode::kSafe;
  EXPECT_EQ(EncodeStreamFrame({7, 19, 35}, s),
            (Bytes{0x13, 0x07, 0x07, 0x05, 0x13, 0xFF, 0xF4, 0x23, 0x02, 0xAF}));
  SensorState t;
  t.cliff_front_left = true;
  t.voltage_mv = 15123;
  t.current_ma = -1250;
  t.oi_mode = OiMode::kSafe;
  const Bytes frame = {0x13, 0x12, 0x07, 0x00, 0x09, 0x00, 0x0A, 0x01, 0x0B, 0x00, 0x0C,
                       0x00, 0x16, 0x3B, 0x13, 0x17, 0xFB, 0x1E, 0x23, 0x02, 0xF0};
  EXPECT_EQ(EncodeStreamFrame({7, 9, 10, 11, 12, 22, 23, 35}, t), frame);
  StreamParser p({7, 9, 10, 11, 12, 22, 23, 35});
  SensorState got;
  EXPECT_EQ(p.Feed(frame, got), 1);
  EXPECT_EQ(got, t);
}

TEST(OiCodec, StreamParserResynchronisesAfterGarbageAndCountsBadFrames) {
  const std::vector<std::uint8_t> ids = {7, 9, 10, 11, 12, 22, 23, 35};
  SensorState t;
  t.voltage_mv = 15000;
  t.oi_mode = OiMode::kSafe;
  const Bytes good = EncodeStreamFrame(ids, t);
  Bytes bytes = {0x13, 0x00, 0x13, 0x12, 0x55};  // Garbage that starts like a frame.
  for (std::uint8_t b : good) bytes.push_back(b);
  Bytes bad = good;
  bad[14] ^= 0x40;  // Corrupt a data byte: wrong checksum.
  for (std::uint8_t b : bad) bytes.push_back(b);
  for (std::uint8_t b : good) bytes.push_back(b);
  StreamParser p(ids);
  SensorState got;
  // Fed one byte at a time, as a serial port might deliver it.
  int frames = 0;
  for (std::uint8_t b : bytes) frames += p.Feed(&b, 1, got);
  EXPECT_EQ(frames, 2);
  EXPECT_EQ(got, t);
  EXPECT_GE(p.bad_checksums(), 1);
  EXPECT_GT(p.skipped_bytes(), 0u);
  // A truncated frame waits for the rest instead of being taken.
  StreamParser q(ids);
  SensorState none;
  EXPECT_EQ(q.Feed(Bytes(good.begin(), good.end() - 3), none), 0);
  EXPECT_EQ(q.Feed(Bytes(good.end() - 3, good.end()), none), 1);
}

TEST(OiCodec, RandomBytesNeverCrashTheParser) {
  std::mt19937 rng(3);
  StreamParser p({6});
  SensorState s;
  Bytes noise(100000);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
  p.Feed(noise, s);
  EXPECT_GT(p.skipped_bytes(), 90000u);
}

}  // namespace
}  // namespace idog::devices::create
