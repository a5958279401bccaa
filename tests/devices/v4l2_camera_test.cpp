// The V4L2 webcam driver (issue 14) against the emulated camera (tests/emulators/v4l2_emulator):
// negotiation, both formats, a camera that gives another size or no rate control, hostile
// answers and buffers, unplugging and stalls, and that nothing is left mapped or open.
#include "devices/camera/v4l2_camera.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "devices/camera/camera_source.hpp"
#include "devices/sim/synthetic_corridor.hpp"
#include "tests/emulators/v4l2_emulator.hpp"

namespace idog::devices::camera {
namespace {

using namespace std::chrono_literals;
using testing::BadBuffer;
using testing::V4l2Emulator;
using testing::V4l2EmulatorOptions;

// Frame n: the synthetic corridor with its vanishing point moved along, so frames differ.
cv::Mat Picture(long n) {
  sim::SyntheticCorridorOptions o;
  o.vp = {200.0 + 25.0 * static_cast<double>(n % 10), 240};
  return sim::DrawSyntheticCorridor(o);
}

double MeanDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d, bb;
  cv::resize(b, bb, a.size());
  cv::absdiff(a, bb, d);
  const cv::Scalar s = cv::mean(d);
  return (s[0] + s[1] + s[2]) / 3;
}

std::shared_ptr<V4l2Emulator> Emulator(V4l2EmulatorOptions o = {}) {
  if (!o.picture) o.picture = Picture;
  return std::make_shared<V4l2Emulator>(std::move(o));
}

// Reads `n` frames and checks each is the emulator's picture of that frame, not another's.
void ExpectFrames(V4l2Camera& cam, long first, int n, double tolerance) {
  for (int i = 0; i < n; ++i) {
    cv::Mat m;
    ASSERT_TRUE(cam.Read(m)) << cam.last_error();
    ASSERT_EQ(m.type(), CV_8UC3);
    ASSERT_EQ(m.size(), cv::Size(cam.width(), cam.height()));
    const double mine = MeanDiff(m, Picture(first + i));
    EXPECT_LT(mine, tolerance) << "frame " << first + i;
    EXPECT_LT(mine, MeanDiff(m, Picture(first + i + 1))) << "frame " << first + i << " is the next";
  }
}

TEST(V4l2Camera, NegotiatesYuyvAtTheAskedSizeAndRateAndReadsEachFrame) {
  auto emu = Emulator();
  std::string why;
  auto cam = V4l2Camera::Open("/dev/video0", {}, emu, &why);
  ASSERT_TRUE(cam) << why;
  EXPECT_EQ(cam->Backend(), "IDOG_V4L2 YUYV");  // YUYV first: no decoding.
  EXPECT_EQ(cam->card(), "Emulated UVC Camera");
  EXPECT_EQ(cam->Get(cv::CAP_PROP_FRAME_WIDTH), 640);
  EXPECT_EQ(cam->Get(cv::CAP_PROP_FRAME_HEIGHT), 480);
  EXPECT_EQ(cam->Get(cv::CAP_PROP_FPS), 15);
  EXPECT_TRUE(emu->streaming());
  EXPECT_EQ(emu->mapped(), 4);
  ExpectFrames(*cam, 0, 12, 3.0);  // Three times round the four buffers.
  EXPECT_EQ(cam->Get(cv::CAP_PROP_POS_FRAMES), 12);
  cam.reset();
  EXPECT_FALSE(emu->streaming());
  EXPECT_EQ(emu->mapped(), 0);
  EXPECT_EQ(emu->open_fds(), 0);
}

TEST(V4l2Camera, ReadsMotionJpegAndPaddedLines) {
  V4l2EmulatorOptions o;
  o.formats = {V4L2_PIX_FMT_MJPEG};
  auto emu = Emulator(o);
  std::string why;
  auto cam = V4l2Camera::Open("/dev/video0", {}, emu, &why);
  ASSERT_TRUE(cam) << why;
  EXPECT_EQ(cam->Backend(), "IDOG_V4L2 MJPG");
  ExpectFrames(*cam, 0, 6, 4.0);

  V4l2EmulatorOptions p;
  p.line_padding = 96;  // Lines longer than the picture, as some drivers align them.
  auto padded = Emulator(p);
  auto cam2 = V4l2Camera::Open("/dev/video0", {}, padded, &why);
  ASSERT_TRUE(cam2) << why;
  ExpectFrames(*cam2, 0, 3, 3.0);
}

TEST(V4l2Camera, TakesTheSizeAndRateTheCameraGives) {
  V4l2EmulatorOptions o;
  o.sizes = {{320, 240}};
  o.time_per_frame = false;
  auto emu = Emulator(o);
  V4l2Options asked;
  asked.fps = 20;
  std::string why;
  auto cam = V4l2Camera::Open("/dev/video0", asked, emu, &why);
  ASSERT_TRUE(cam) << why;
  EXPECT_EQ(cam->width(), 320);
  EXPECT_EQ(cam->height(), 240);
  EXPECT_EQ(cam->fps(), 20);  // No rate control: the asked rate stands.
  ExpectFrames(*cam, 0, 2, 3.0);

  V4l2EmulatorOptions r;
  r.rates = {30, 10};
  auto rated = Emulator(r);
  auto cam2 = V4l2Camera::Open("/dev/video0", asked, rated, &why);
  ASSERT_TRUE(cam2) << why;
  EXPECT_EQ(cam2->fps(), 30);  // The nearest it has.
}

TEST(V4l2Camera, ACameraWithNeitherFormatIsLeftToThePlugin) {
  V4l2EmulatorOptions o;
  o.formats = {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_H264};
  auto emu = Emulator(o);
  std::string why;
  bool unsupported = false;
  EXPECT_FALSE(V4l2Camera::Open("/dev/video3", {}, emu, &why, &unsupported));
  EXPECT_TRUE(unsupported);
  EXPECT_NE(why.find("/dev/video3: it offers GREY, H264, neither YUYV nor Motion-JPEG"),
            std::string::npos)
      << why;
  EXPECT_EQ(emu->open_fds(), 0);
}

// A driver's answers are checked: a size, a count or a length that cannot be right refuses the
// camera, with nothing left mapped or open.
TEST(V4l2Camera, NonsenseFromTheDriverIsRefusedAndCleanedUp) {
  struct Case {
    const char* name;
    V4l2EmulatorOptions o;
    const char* says;
  };
  std::vector<Case> cases(3);
  cases[0] = {"width", {}, "a size of 100000 x 480"};
  cases[0].o.bad_width = 100000;
  cases[1] = {"count", {}, "it gave 1 buffers"};
  cases[1].o.bad_count = 1;
  cases[2] = {"length", {}, "a buffer of 12 bytes"};
  cases[2].o.bad_length = 12;
  for (Case& c : cases) {
    auto emu = Emulator(c.o);
    std::string why;
    bool unsupported = true;
    EXPECT_FALSE(V4l2Camera::Open("/dev/video0", {}, emu, &why, &unsupported)) << c.name;
    EXPECT_FALSE(unsupported) << c.name;
    EXPECT_NE(why.find(c.says), std::string::npos) << c.name << ": " << why;
    EXPECT_EQ(emu->open_fds(), 0) << c.name;
    EXPECT_EQ(emu->mapped(), 0) << c.name;
  }
}

// Buffers marked bad, longer than their memory, with an index never mapped, or short: skipped,
// and the frames after them read as usual.
TEST(V4l2Camera, HostileBuffersAreSkipped) {
  for (std::uint32_t format : {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG}) {
    V4l2EmulatorOptions o;
    o.formats = {format};
    o.max_buffers = 6;
    auto emu = Emulator(o);
    std::string why;
    auto cam = V4l2Camera::Open("/dev/video0", {}, emu, &why);
    ASSERT_TRUE(cam) << why;
    for (BadBuffer b :
         {BadBuffer::kErrorFlag, BadBuffer::kOverlong, BadBuffer::kForeignIndex, BadBuffer::kShort})
      emu->Next(b);
    ExpectFrames(*cam, 4, 4, 4.0);  // Frames 0 to 3 were the bad ones.
    EXPECT_EQ(cam->frames_skipped(), 4);
  }
}

TEST(V4l2Camera, AStallOrAnUnplugEndsReadWithTheReason) {
  auto emu = Emulator();
  V4l2Options o;
  o.timeout = 150ms;
  std::string why;
  auto cam = V4l2Camera::Open("/dev/video0", o, emu, &why);
  ASSERT_TRUE(cam) << why;
  cv::Mat m;
  ASSERT_TRUE(cam->Read(m));
  emu->Stall(true);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(cam->Read(m));
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, 150ms);
  EXPECT_LT(waited, 1s);
  EXPECT_EQ(cam->last_error(), "no frame for 150 ms");
  emu->Stall(false);
  ASSERT_TRUE(cam->Read(m));  // A stall that ends: frames again.
  emu->Unplug();
  EXPECT_FALSE(cam->Read(m));
  EXPECT_NE(cam->last_error().find("unplugged"), std::string::npos) << cam->last_error();
  cam.reset();
  EXPECT_EQ(emu->open_fds(), 0);
}

// Through the camera source: the webcam is read natively, an unplug is reported with its
// reason, and the camera is opened again when it is back.
TEST(V4l2Camera, TheCameraSourceReopensAWebcamThatCameBack) {
  auto emu = Emulator();
  CameraOptions o;
  o.source = "/dev/video0";
  o.v4l2_io = emu;
  o.reopen_interval = 50ms;
  CameraSource cam(o);
  ASSERT_TRUE(cam.Open().ok());
  EXPECT_EQ(cam.backend(), "IDOG_V4L2 YUYV");
  EXPECT_EQ(cam.size(), cv::Size(640, 480));
  EXPECT_EQ(cam.fps(), 15);
  ASSERT_TRUE(cam.Read().frame);
  emu->Unplug();
  const ReadResult lost = cam.Read();
  EXPECT_FALSE(lost.frame);
  EXPECT_NE(lost.error.find("stopped delivering frames"), std::string::npos) << lost.error;
  EXPECT_FALSE(cam.is_open());
  emu->Replug();
  std::optional<CameraFrame> again;
  for (int i = 0; i < 40 && !again; ++i) {
    std::this_thread::sleep_for(20ms);
    again = cam.Read().frame;
  }
  ASSERT_TRUE(again);
  EXPECT_TRUE(cam.is_open());
  EXPECT_EQ(emu->open_fds(), 1);
  cam.Close();
  EXPECT_EQ(emu->open_fds(), 0);
}

}  // namespace
}  // namespace idog::devices::camera
