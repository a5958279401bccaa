#include "app/commands/vp_command.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "devices/sim/synthetic_corridor.hpp"
#include "tests/support/test_dir.hpp"

namespace idog::app {
namespace {

namespace fs = std::filesystem;

class VpCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::FreshTestDir("vp_test");
    idog::devices::sim::SyntheticCorridorOptions o;
    o.vp = {300, 230};
    corridor_ = idog::devices::sim::DrawSyntheticCorridor(o);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const cv::Mat& img) {
    const std::string p = (dir_ / name).string();
    EXPECT_TRUE(cv::imwrite(p, img));
    return p;
  }
  std::string WriteBytes(const std::string& name, const std::string& bytes) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  std::vector<nlohmann::json> Lines(const std::string& text) {
    std::vector<nlohmann::json> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
    return out;
  }

  fs::path dir_;
  cv::Mat corridor_;
};

TEST_F(VpCommand, JsonHasTheContractKeys) {
  VpCommandArgs args;
  args.json = true;
  args.images = {Write("c.png", corridor_)};
  std::ostringstream out, err;
  EXPECT_EQ(RunVpCommand(args, out, err), kExitOk);
  const auto lines = Lines(out.str());
  ASSERT_EQ(lines.size(), 1u);
  const auto& j = lines[0];
  for (const char* key :
       {"image", "found", "vp", "deviation", "lines", "inliers", "confidence", "time_ms"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["image"], args.images[0]);
  EXPECT_TRUE(j["found"].get<bool>());
  EXPECT_NEAR(j["vp"][0].get<double>(), 300, 2);
  EXPECT_NEAR(j["vp"][1].get<double>(), 230, 2);
  EXPECT_GE(j["deviation"].get<int>(), 0);
  EXPECT_LE(j["deviation"].get<int>(), 255);
  EXPECT_GT(j["lines"].get<int>(), 0);
  EXPECT_GE(j["confidence"].get<double>(), 0);
  EXPECT_LE(j["confidence"].get<double>(), 1);
}

TEST_F(VpCommand, UnreadableImagesAreReportedAndTheOthersStillRun) {
  VpCommandArgs args;
  args.json = true;
  args.images = {(dir_ / "missing.png").string(), WriteBytes("empty.png", ""),
                 WriteBytes("corrupt.png", "\x89PNG\r\n\x1a\n this is not a picture"),
                 dir_.string(), Write("good.png", corridor_)};
  std::ostringstream out, err;
  EXPECT_EQ(RunVpCommand(args, out, err), kExitUnreadable);
  const auto lines = Lines(out.str());
  ASSERT_EQ(lines.size(), 5u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_FALSE(lines[i]["found"].get<bool>());
    EXPECT_TRUE(lines[i]["vp"].is_null());
    EXPECT_FALSE(lines[i]["error"].get<std::string>().empty());
  }
  EXPECT_NE(lines[0]["error"].get<std::string>().find("no such file"), std::string::npos);
  EXPECT_NE(lines[1]["error"].get<std::string>().find("empty"), std::string::npos);
  EXPECT_TRUE(lines[4]["found"].get<bool>());
}

TEST_F(VpCommand, ImageWithoutAVanishingPointIsFoundFalseWithAReason) {
  VpCommandArgs args;
  args.json = true;
  args.images = {Write("flat.png", cv::Mat(240, 320, CV_8UC3, cv::Scalar(90, 90, 90))),
                 Write("tiny.png", cv::Mat(16, 16, CV_8UC3, cv::Scalar(0, 0, 0)))};
  std::ostringstream out, err;
  EXPECT_EQ(RunVpCommand(args, out, err), kExitOk);
  const auto lines = Lines(out.str());
  ASSERT_EQ(lines.size(), 2u);
  for (const auto& j : lines) {
    EXPECT_FALSE(j["found"].get<bool>());
    EXPECT_TRUE(j["vp"].is_null());
    EXPECT_FALSE(j["reason"].get<std::string>().empty());
  }
  EXPECT_NE(lines[1]["reason"].get<std::string>().find("16x16"), std::string::npos);
}

TEST_F(VpCommand, HandlesGrayRgbaAndSixteenBitFiles) {
  cv::Mat gray, rgba, deep;
  cv::cvtColor(corridor_, gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(corridor_, rgba, cv::COLOR_BGR2BGRA);
  corridor_.convertTo(deep, CV_16UC3, 257.0);
  VpCommandArgs args;
  args.json = true;
  args.images = {Write("g.png", gray), Write("a.png", rgba), Write("d.png", deep)};
  std::ostringstream out, err;
  EXPECT_EQ(RunVpCommand(args, out, err), kExitOk);
  for (const auto& j : Lines(out.str())) {
    ASSERT_TRUE(j["found"].get<bool>()) << j.dump();
    EXPECT_NEAR(j["vp"][0].get<double>(), 300, 2);
  }
}

TEST_F(VpCommand, OverlayIsWrittenPerImage) {
  VpCommandArgs args;
  args.json = true;
  args.overlay_dir = (dir_ / "overlays").string();
  args.images = {Write("c.png", corridor_), Write("c.jpg", corridor_)};
  std::ostringstream out, err;
  EXPECT_EQ(RunVpCommand(args, out, err), kExitOk);
  const auto lines = Lines(out.str());
  ASSERT_EQ(lines.size(), 2u);
  const std::string a = lines[0]["overlay"], b = lines[1]["overlay"];
  EXPECT_NE(a, b);  // Same stem, two files.
  const cv::Mat overlay = cv::imread(a);
  ASSERT_FALSE(overlay.empty());
  EXPECT_EQ(overlay.cols, 640);
  EXPECT_EQ(overlay.rows, 520);
}

TEST_F(VpCommand, SequenceKeepsTheBufferAcrossImages) {
  idog::devices::sim::SyntheticCorridorOptions o;
  o.vp = {470, 240};
  const std::string good = Write("good.png", corridor_),
                    odd = Write("odd.png", idog::devices::sim::DrawSyntheticCorridor(o));
  VpCommandArgs args;
  args.json = true;
  args.images = {good, good, good, odd};
  std::ostringstream seq, sep, err;
  args.sequence = true;
  RunVpCommand(args, seq, err);
  args.sequence = false;
  RunVpCommand(args, sep, err);
  EXPECT_NEAR(Lines(seq.str())[3]["vp_buffered"][0].get<double>(), 300, 2);
  EXPECT_NEAR(Lines(sep.str())[3]["vp_buffered"][0].get<double>(), 470, 2);
}

TEST_F(VpCommand, TextOutputSpeaksPlainly) {
  VpCommandArgs args;
  args.images = {Write("c.png", corridor_), (dir_ / "nope.png").string()};
  std::ostringstream out, err;
  EXPECT_EQ(RunVpCommand(args, out, err), kExitUnreadable);
  EXPECT_NE(out.str().find("vanishing point at"), std::string::npos);
  EXPECT_NE(err.str().find("nope.png: no such file"), std::string::npos);
}

int RunProgram(const std::string& args) {
  const int rc = std::system((std::string(IDOG_BINARY) + " " + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST_F(VpCommand, ProgramExitStatuses) {
  const std::string good = Write("c.png", corridor_);
  EXPECT_EQ(RunProgram("vp " + good), 0);
  EXPECT_EQ(RunProgram("vp --json --outdoor --method paper " + good), 0);
  EXPECT_EQ(RunProgram("vp " + good + " " + (dir_ / "missing.png").string()), 3);
  EXPECT_EQ(RunProgram("vp"), 2);
  EXPECT_EQ(RunProgram("vp --method nonsense " + good), 2);
  EXPECT_EQ(RunProgram("frobnicate"), 2);
  EXPECT_EQ(RunProgram("--help"), 0);
}

}  // namespace
}  // namespace idog::app
