#include "devices/camera/camera_source.hpp"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "devices/media/media.hpp"
#include "devices/sim/synthetic_corridor.hpp"
#include "tests/support/test_dir.hpp"

namespace idog::devices::camera {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

class Camera : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::FreshTestDir("camera"); }
  void TearDown() override { fs::remove_all(dir_); }
  cv::Mat Frame(int i) {
    idog::devices::sim::SyntheticCorridorOptions o;
    o.vp = {250.0 + 20 * i, 240};
    return idog::devices::sim::DrawSyntheticCorridor(o);
  }
  fs::path dir_;
};

TEST_F(Camera, ClassifiesSources) {
  EXPECT_EQ(ClassifySource("/dev/video0"), SourceKind::kDevice);
  EXPECT_EQ(ClassifySource("walk.avi"), SourceKind::kVideoFile);
  EXPECT_EQ(ClassifySource("frames/img_%04d.png"), SourceKind::kImageSequence);
  EXPECT_EQ(ClassifySource("frames/*.png"), SourceKind::kImageSequence);
}

TEST_F(Camera, AMissingDeviceSaysSoQuickly) {
  CameraOptions o;
  o.source = "/dev/video97";
  CameraSource cam(o);
  const auto t0 = std::chrono::steady_clock::now();
  const Status s = cam.Open();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/dev/video97"), std::string::npos);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 500ms);
  const ReadResult r = cam.Read();
  EXPECT_FALSE(r.frame);
  EXPECT_FALSE(r.error.empty());
}

TEST_F(Camera, ReadsAGlobSequenceInOrderThenEnds) {
  for (int i = 0; i < 3; ++i)
    cv::imwrite((dir_ / ("f" + std::to_string(i) + ".png")).string(), Frame(i));
  CameraOptions o;
  o.source = (dir_ / "*.png").string();
  CameraSource cam(o);
  ASSERT_TRUE(cam.Open().ok());
  EXPECT_EQ(cam.kind(), SourceKind::kImageSequence);
  std::chrono::nanoseconds last{0};
  for (int i = 0; i < 3; ++i) {
    const ReadResult r = cam.Read();
    ASSERT_TRUE(r.frame) << r.error;
    EXPECT_EQ(r.frame->index, i);
    EXPECT_EQ(r.frame->image.size(), cv::Size(640, 480));
    EXPECT_EQ(cv::norm(r.frame->image, Frame(i), cv::NORM_INF), 0.0);
    EXPECT_GT(r.frame->stamp, last);
    last = r.frame->stamp;
  }
  const ReadResult end = cam.Read();
  EXPECT_FALSE(end.frame);
  EXPECT_TRUE(end.end_of_stream);
}

TEST_F(Camera, APrintfPatternSequenceLoops) {
  for (int i = 0; i < 2; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "img_%04d.png", i);
    cv::imwrite((dir_ / name).string(), Frame(i));
  }
  CameraOptions o;
  o.source = (dir_ / "img_%04d.png").string();
  o.loop = true;
  CameraSource cam(o);
  ASSERT_TRUE(cam.Open().ok()) << cam.Open().message();
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(cam.Read().frame) << i;
}

TEST_F(Camera, ReadsAVideoFile) {
  const std::string path = (dir_ / "walk.avi").string();
  {
    cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 15, {640, 480});
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 4; ++i) w.write(Frame(i));
  }
  CameraOptions o;
  o.source = path;
  CameraSource cam(o);
  ASSERT_TRUE(cam.Open().ok());
  EXPECT_EQ(cam.kind(), SourceKind::kVideoFile);
  EXPECT_EQ(cam.backend(), "IDOG_MJPEG_AVI");  // iDog's recordings: no plugin (mjpeg_avi.hpp).
  EXPECT_NEAR(cam.fps(), 15, 0.01);
  int n = 0;
  while (cam.Read().frame) ++n;
  EXPECT_EQ(n, 4);
  o.source = (dir_ / "nope.avi").string();
  CameraSource missing(o);
  EXPECT_NE(missing.Open().message().find("nope.avi"), std::string::npos);
}

TEST_F(Camera, ACorruptVideoIsAnErrorNotACrash) {
  const std::string path = (dir_ / "bad.avi").string();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  std::fputs("RIFF this is not a video", f);
  std::fclose(f);
  CameraOptions o;
  o.source = path;
  CameraSource cam(o);
  const Status s = cam.Open();
  if (s.ok()) {
    EXPECT_FALSE(cam.Read().frame);
  } else {
    EXPECT_NE(s.message().find("bad.avi"), std::string::npos);
  }
}

// The media plugin (issue 14): loaded on first use, then images written and read back, and a
// video read, through it.
TEST_F(Camera, TheMediaPluginLoadsOnFirstUseAndDoesTheWork) {
  std::string error;
  ASSERT_NE(media::Load(&error), nullptr) << error;
  EXPECT_TRUE(media::Loaded());
  std::ifstream maps("/proc/self/maps");
  std::stringstream ss;
  ss << maps.rdbuf();
  EXPECT_NE(ss.str().find("libidog_media.so"), std::string::npos);

  cv::Mat image(48, 64, CV_8UC3, cv::Scalar(10, 120, 240));
  cv::rectangle(image, {8, 8}, {40, 30}, cv::Scalar(255, 255, 255), cv::FILLED);
  const std::string png = (dir_ / "a.png").string();
  ASSERT_TRUE(media::WriteImage(png, image, &error)) << error;
  const cv::Mat back = media::ReadImage(png, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(back.size(), image.size());
  EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0.0);
  EXPECT_TRUE(media::ReadImage((dir_ / "none.png").string(), cv::IMREAD_UNCHANGED).empty());
  EXPECT_FALSE(media::WriteImage((dir_ / "no_dir" / "a.png").string(), image));

  std::vector<std::uint8_t> jpeg;
  ASSERT_TRUE(media::EncodeJpeg(image, 70, jpeg));
  ASSERT_GT(jpeg.size(), 4u);
  EXPECT_EQ(jpeg[0], 0xFF);
  EXPECT_EQ(jpeg[1], 0xD8);

  const std::string avi = (dir_ / "v.avi").string();
  {
    cv::VideoWriter w(avi, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 15,
                      image.size());  // The test's own videoio: the plugin only reads.
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 5; ++i) w.write(image);
  }
  auto c = media::OpenCapture(avi, cv::CAP_FFMPEG);
  ASSERT_TRUE(c && c->IsOpened());
  EXPECT_EQ(c->Get(cv::CAP_PROP_FRAME_WIDTH), 64);
  EXPECT_FALSE(c->Backend().empty());
  int frames = 0;
  for (cv::Mat f; c->Read(f); ++frames) EXPECT_EQ(f.size(), image.size());
  EXPECT_EQ(frames, 5);
  EXPECT_FALSE(media::OpenCapture((dir_ / "none.avi").string(), cv::CAP_FFMPEG)->IsOpened());
}

TEST(StallMonitor, ReportsAStallAtHalfASecondOnceAndTheRecovery) {
  StallMonitor m(500ms);
  const auto ms = [](int v) { return std::chrono::nanoseconds(std::chrono::milliseconds(v)); };
  EXPECT_EQ(m.Frame(ms(0)), StallMonitor::Change::kNone);
  EXPECT_EQ(m.Check(ms(499)), StallMonitor::Change::kNone);
  EXPECT_EQ(m.Check(ms(500)), StallMonitor::Change::kStalled);
  EXPECT_EQ(m.Check(ms(900)), StallMonitor::Change::kNone);  // Once.
  EXPECT_TRUE(m.stalled());
  EXPECT_EQ(m.Frame(ms(950)), StallMonitor::Change::kRecovered);
  EXPECT_FALSE(m.stalled());
}

TEST(IsBlack, TellsACoveredLens) {
  EXPECT_TRUE(IsBlack(cv::Mat(48, 64, CV_8UC3, cv::Scalar(2, 3, 1))));
  EXPECT_FALSE(IsBlack(cv::Mat(48, 64, CV_8UC3, cv::Scalar(90, 90, 90))));
}

}  // namespace
}  // namespace idog::devices::camera
