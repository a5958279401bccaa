// The Motion-JPEG AVI reader and the JPEG codec (issue 14): what iDog records is read without
// the media plugin, as FFmpeg reads it; hostile files end in an error or fewer frames, never a
// crash or a huge allocation.
#include "devices/camera/mjpeg_avi.hpp"
#include "devices/camera/mjpeg_avi_writer.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "devices/camera/camera_source.hpp"
#include "devices/media/jpeg.hpp"
#include "devices/sim/synthetic_corridor.hpp"
#include "tests/support/avi_builder.hpp"
#include "tests/support/test_dir.hpp"

namespace idog::devices::camera {
namespace {

namespace fs = std::filesystem;
using test::Bytes;

class MjpegAvi : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::FreshTestDir("avi"); }
  void TearDown() override { fs::remove_all(dir_); }

  static cv::Mat Picture(int i, cv::Size size = {64, 48}) {
    sim::SyntheticCorridorOptions o;
    o.vp = {250.0 + 20 * i, 240};
    cv::Mat m = sim::DrawSyntheticCorridor(o), out;
    cv::resize(m, out, size, 0, 0, cv::INTER_AREA);
    cv::putText(out, std::to_string(i), {2, size.height - 4}, cv::FONT_HERSHEY_PLAIN, 1.0,
                cv::Scalar(0, 0, 255));
    return out;
  }
  static Bytes Jpeg(const cv::Mat& m) {
    Bytes b;
    EXPECT_TRUE(media::EncodeJpegNative(m, 90, b));
    return b;
  }
  std::string Write(const std::string& name, const Bytes& bytes) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
    return path;
  }
  // Every frame the reader gives, and whether it ever opened.
  static std::vector<cv::Mat> ReadAll(const std::string& path, std::string* why = nullptr) {
    std::vector<cv::Mat> out;
    std::string error;
    auto r = MjpegAviReader::Open(path, &error);
    if (why) *why = error;
    if (!r) return out;
    for (cv::Mat m; r->Read(m);) out.push_back(m.clone());
    return out;
  }
  static double MeanDiff(const cv::Mat& a, const cv::Mat& b) {
    cv::Mat d;
    cv::absdiff(a, b, d);
    const cv::Scalar s = cv::mean(d);
    return (s[0] + s[1] + s[2]) / 3;
  }
  fs::path dir_;
};

// What the recorder writes (OpenCV's VideoWriter, FFmpeg's AVI muxer, as through the media
// plugin), read back natively: every frame, in order, as FFmpeg decodes it.
TEST_F(MjpegAvi, ReadsWhatTheRecorderWritesAsFFmpegReadsIt) {
  const std::string path = (dir_ / "frames.avi").string();
  std::vector<cv::Mat> written;
  {
    cv::VideoWriter w(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 15,
                      {640, 480});
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 12; ++i) {
      written.push_back(Picture(i, {640, 480}));
      w.write(written.back());
    }
  }
  std::string why;
  auto r = MjpegAviReader::Open(path, &why);
  ASSERT_TRUE(r) << why;
  EXPECT_EQ(r->width(), 640);
  EXPECT_EQ(r->height(), 480);
  EXPECT_NEAR(r->Get(cv::CAP_PROP_FPS), 15, 1e-9);
  EXPECT_EQ(r->Get(cv::CAP_PROP_FRAME_COUNT), 12);
  cv::VideoCapture ffmpeg(path, cv::CAP_FFMPEG);
  ASSERT_TRUE(ffmpeg.isOpened());
  int n = 0;
  for (cv::Mat mine, theirs; r->Read(mine); ++n) {
    ASSERT_LT(n, 12);
    ASSERT_TRUE(ffmpeg.read(theirs));
    ASSERT_EQ(mine.type(), CV_8UC3);
    ASSERT_EQ(mine.size(), theirs.size());
    EXPECT_LT(MeanDiff(mine, theirs), 1.0) << "frame " << n;  // The same decoding.
    EXPECT_LT(MeanDiff(mine, written[static_cast<std::size_t>(n)]), 4.0) << "frame " << n;
    for (std::size_t k = 0; k < written.size(); ++k) {
      if (static_cast<int>(k) != n) {
        EXPECT_GT(MeanDiff(mine, written[k]), MeanDiff(mine, written[static_cast<std::size_t>(n)]))
            << "frame " << n << " is frame " << k;  // In order.
      }
    }
  }
  EXPECT_EQ(n, 12);
  EXPECT_EQ(r->frames_skipped(), 0);
  EXPECT_EQ(r->Get(cv::CAP_PROP_POS_FRAMES), 12);
  cv::Mat m;
  EXPECT_FALSE(r->Read(m));
  ASSERT_TRUE(r->Set(cv::CAP_PROP_POS_FRAMES, 0));  // Back to the start, for a loop.
  ASSERT_TRUE(r->Read(m));
  EXPECT_LT(MeanDiff(m, written[0]), 4.0);
  EXPECT_FALSE(r->Set(cv::CAP_PROP_POS_FRAMES, 5));  // Only the start.
}

TEST_F(MjpegAvi, ReadsOpenCVsOwnWriter) {
  const std::string path = (dir_ / "cv.avi").string();
  {
    cv::VideoWriter w(path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                      {64, 48});
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 6; ++i) w.write(Picture(i));
  }
  std::string why;
  const auto frames = ReadAll(path, &why);
  ASSERT_EQ(frames.size(), 6u) << why;
  EXPECT_LT(MeanDiff(frames[3], Picture(3)), 6.0);
}

// The camera reads iDog's recordings itself: the media plugin's FFmpeg backend is not used.
TEST_F(MjpegAvi, TheCameraPlaysARecordingWithoutThePluginAndLoops) {
  std::vector<Bytes> frames;
  for (int i = 0; i < 3; ++i) frames.push_back(Jpeg(Picture(i)));
  CameraOptions o;
  o.source = Write("walk.avi", test::MjpegAvi(64, 48, 15, frames));
  o.loop = true;
  o.pace = false;
  CameraSource cam(o);
  ASSERT_TRUE(cam.Open().ok());
  EXPECT_EQ(cam.backend(), "IDOG_MJPEG_AVI");
  EXPECT_EQ(cam.size(), cv::Size(64, 48));
  EXPECT_NEAR(cam.fps(), 15, 1e-9);
  for (int i = 0; i < 7; ++i) {
    const ReadResult r = cam.Read();
    ASSERT_TRUE(r.frame) << i << ": " << r.error;
    EXPECT_LT(MeanDiff(r.frame->image, Picture(i % 3)), 4.0) << i;
  }
  o.loop = false;
  CameraSource once(o);
  ASSERT_TRUE(once.Open().ok());
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(once.Read().frame);
  const ReadResult end = once.Read();
  EXPECT_FALSE(end.frame);
  EXPECT_TRUE(end.end_of_stream);
}

// Another codec in an AVI is not ours: Open says so, and the camera hands it to FFmpeg.
TEST_F(MjpegAvi, AnotherCodecGoesToThePlugin) {
  std::string why;
  const std::string path = Write("x.avi", test::MjpegAvi(64, 48, 15, {Jpeg(Picture(0))}, "XVID"));
  EXPECT_FALSE(MjpegAviReader::Open(path, &why));
  EXPECT_NE(why.find("XVID, not Motion-JPEG"), std::string::npos) << why;
  EXPECT_TRUE(ReadAll(Write("none.avi", Bytes{'R', 'I', 'F', 'F'}), &why).empty());
  EXPECT_NE(why.find("not an AVI"), std::string::npos) << why;
  EXPECT_TRUE(ReadAll((dir_ / "missing.avi").string(), &why).empty());
  EXPECT_NE(why.find("missing.avi"), std::string::npos) << why;
}

// Files over 1 GB go on in RIFF 'AVIX' lists (OpenDML); frames may sit in 'rec ' lists, and a
// writer may leave a chunk without data for a dropped frame, or pad between frames.
TEST_F(MjpegAvi, ReadsOpenDmlRecListsAndDroppedFrames) {
  using test::Chunk;
  using test::List;
  const Bytes a = Jpeg(Picture(0)), b = Jpeg(Picture(1)), c = Jpeg(Picture(2));
  const Bytes file_a =
      List("RIFF", "AVI ",
           {test::VideoHeader(64, 48, 15, 3),
            List("LIST", "movi",
                 {Chunk("00dc", a), Chunk("00dc", {}), Chunk("JUNK", Bytes(7, 0)),
                  List("LIST", "rec ", {Chunk("00dc", b), Chunk("01wb", Bytes(9, 1))})}),
            Chunk("idx1", Bytes(16, 0))});
  const Bytes file_b =
      List("RIFF", "AVIX", {List("LIST", "movi", {Chunk("ix00", Bytes(24, 0)), Chunk("00dc", c)})});
  Bytes file = file_a;
  file.insert(file.end(), file_b.begin(), file_b.end());
  const auto frames = ReadAll(Write("big.avi", file));
  ASSERT_EQ(frames.size(), 3u);
  for (int i = 0; i < 3; ++i)
    EXPECT_LT(MeanDiff(frames[static_cast<std::size_t>(i)], Picture(i)), 4.0) << i;
}

// A recording cut off (the robot's power went): the writer had not filled in the sizes, and the
// last frame is cut short. Every whole frame is read; the cut one is not.
TEST_F(MjpegAvi, ReadsARecordingThatWasNeverClosed) {
  std::vector<Bytes> jpegs;
  for (int i = 0; i < 4; ++i) jpegs.push_back(Jpeg(Picture(i)));
  Bytes file = test::MjpegAvi(64, 48, 15, jpegs);
  std::fill(file.begin() + 4, file.begin() + 8, 0);  // The RIFF's size.
  // The movi list's size: find it and zero it.
  for (std::size_t i = 0; i + 12 < file.size(); ++i) {
    if (std::equal(file.begin() + static_cast<long>(i), file.begin() + static_cast<long>(i) + 4,
                   "LIST") &&
        std::equal(file.begin() + static_cast<long>(i) + 8,
                   file.begin() + static_cast<long>(i) + 12, "movi")) {
      std::fill(file.begin() + static_cast<long>(i) + 4, file.begin() + static_cast<long>(i) + 8,
                0);
      break;
    }
  }
  // Cut inside the last frame, which ends where the idx1 begins.
  std::size_t cut = 0;
  for (std::size_t i = file.size() - 4; i > 0; --i) {
    if (std::equal(file.begin() + static_cast<long>(i), file.begin() + static_cast<long>(i) + 4,
                   "idx1")) {
      cut = i - jpegs[3].size() / 2;
      break;
    }
  }
  ASSERT_GT(cut, 0u);
  file.resize(cut);
  const auto frames = ReadAll(Write("cut.avi", file));
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_LT(MeanDiff(frames[2], Picture(2)), 4.0);
}

// Hostile files: a frame that is not a JPEG is skipped; a size past the file, a picture or a
// frame too large to be real, sizes that point nowhere: no crash, no huge allocation.
TEST_F(MjpegAvi, HostileFilesGiveFewerFramesNeverACrash) {
  using test::Chunk;
  using test::List;
  const Bytes good = Jpeg(Picture(1));
  Bytes garbage(300, 0x5A);
  garbage[0] = 0xFF;
  garbage[1] = 0xD8;
  {
    const auto frames = ReadAll(Write(
        "g.avi", List("RIFF", "AVI ",
                      {test::VideoHeader(64, 48, 15, 2),
                       List("LIST", "movi", {Chunk("00dc", garbage), Chunk("00dc", good)})})));
    ASSERT_EQ(frames.size(), 1u);
    EXPECT_LT(MeanDiff(frames[0], Picture(1)), 4.0);
  }
  {
    std::string why;
    EXPECT_TRUE(ReadAll(Write("huge.avi", test::MjpegAvi(100000, 48, 15, {good})), &why).empty());
    EXPECT_NE(why.find("size"), std::string::npos) << why;
  }
  {
    // A picture whose header says 60000 x 60000: refused before its buffer is made.
    Bytes big = good;
    for (std::size_t i = 0; i + 9 < big.size(); ++i) {
      if (big[i] == 0xFF && (big[i + 1] == 0xC0 || big[i + 1] == 0xC2)) {
        big[i + 5] = 0xEA, big[i + 6] = 0x60, big[i + 7] = 0xEA, big[i + 8] = 0x60;
        break;
      }
    }
    cv::Mat out;
    std::string why;
    media::JpegDecoder d;
    EXPECT_FALSE(d.Decode(big.data(), big.size(), out, &why));
    EXPECT_TRUE(out.empty());
    EXPECT_NE(why.find("60000 x 60000"), std::string::npos) << why;
    EXPECT_TRUE(d.Decode(good.data(), good.size(), out, &why)) << why;  // And it goes on.
    EXPECT_TRUE(ReadAll(Write("bigpic.avi", test::MjpegAvi(64, 48, 15, {big}))).empty());
  }
  {
    // A frame chunk claiming 2 GB, in a file of a few hundred bytes.
    Bytes file = test::MjpegAvi(64, 48, 15, {good, good});
    for (std::size_t i = 0; i + 8 < file.size(); ++i) {
      if (std::equal(file.begin() + static_cast<long>(i), file.begin() + static_cast<long>(i) + 4,
                     "00dc")) {
        file[i + 4] = 0, file[i + 5] = 0, file[i + 6] = 0, file[i + 7] = 0x80;
        break;
      }
    }
    EXPECT_TRUE(ReadAll(Write("claim.avi", file)).empty());
  }
  {
    // Every cut of a real file, and every byte of its header changed: fewer frames at most.
    Bytes file = test::MjpegAvi(64, 48, 15, {good, Jpeg(Picture(2)), good});
    for (std::size_t cut = 0; cut < file.size(); cut += 7) {
      EXPECT_LE(ReadAll(Write("c.avi", Bytes(file.begin(), file.begin() + static_cast<long>(cut))))
                    .size(),
                3u);
    }
    for (std::size_t i = 0; i < 300 && i < file.size(); ++i) {
      Bytes bad = file;
      bad[i] = static_cast<std::uint8_t>(bad[i] ^ 0xA5);
      EXPECT_LE(ReadAll(Write("b.avi", bad)).size(), 3u);
    }
  }
}

TEST(Jpeg, EncodesAndDecodesBgrAndGrey) {
  sim::SyntheticCorridorOptions o;
  const cv::Mat bgr = sim::DrawSyntheticCorridor(o);
  std::vector<std::uint8_t> b;
  ASSERT_TRUE(media::EncodeJpegNative(bgr, 90, b));
  media::JpegDecoder d;
  cv::Mat back;
  std::string why;
  ASSERT_TRUE(d.Decode(b.data(), b.size(), back, &why)) << why;
  ASSERT_EQ(back.size(), bgr.size());
  EXPECT_GT(cv::PSNR(back, bgr), 30);
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  std::vector<std::uint8_t> g;
  ASSERT_TRUE(media::EncodeJpegNative(grey, 90, g));
  ASSERT_TRUE(d.Decode(g.data(), g.size(), back, &why)) << why;
  EXPECT_EQ(back.type(), CV_8UC3);  // Always BGR out.
  std::vector<std::uint8_t> none;
  EXPECT_FALSE(media::EncodeJpegNative(cv::Mat(), 90, none));
  EXPECT_FALSE(media::EncodeJpegNative(cv::Mat(4, 4, CV_32F), 90, none));
  const std::uint8_t text[] = "not a picture";
  EXPECT_FALSE(d.Decode(text, sizeof text, back, &why));
  EXPECT_NE(why.find("not a JPEG"), std::string::npos);
}

}  // namespace
}  // namespace idog::devices::camera

namespace idog::devices::camera {
namespace {

class MjpegAviWriting : public MjpegAvi {
 protected:
  // Quality 80, as recorded: a 64 x 48 picture comes back within 6 grey levels on average.
  // Writes `n` of the test's pictures and closes the file.
  std::string Record(const std::string& name, int n, const MjpegAviWriterOptions& o = {}) {
    const std::string path = (dir_ / name).string();
    std::string why;
    auto w = MjpegAviWriter::Open(path, {64, 48}, o, &why);
    EXPECT_TRUE(w) << why;
    if (!w) return path;
    for (int i = 0; i < n; ++i) w->Write(Picture(i));
    EXPECT_EQ(w->frames(), n);
    EXPECT_TRUE(w->Close()) << w->error();
    return path;
  }
  // Every frame FFmpeg reads, each checked to be the picture of its place.
  static int CheckWithFFmpeg(const std::string& path, int n) {
    cv::VideoCapture c(path, cv::CAP_FFMPEG);
    EXPECT_TRUE(c.isOpened());
    int got = 0;
    for (cv::Mat m; c.read(m); ++got) {
      if (got >= n) break;
      EXPECT_LT(MeanDiff(m, Picture(got)), 6.0) << "frame " << got;
      EXPECT_GT(MeanDiff(m, Picture(got + 1)), MeanDiff(m, Picture(got))) << "frame " << got;
    }
    return got;
  }
};

// What the recorder now writes is read by FFmpeg (as by any player) and by the reader, every
// frame in order, with the right count and rate.
TEST_F(MjpegAviWriting, FFmpegAndTheReaderReadEveryFrame) {
  const std::string path = Record("rec.avi", 20);
  EXPECT_EQ(CheckWithFFmpeg(path, 20), 20);
  cv::VideoCapture c(path, cv::CAP_FFMPEG);
  EXPECT_EQ(c.get(cv::CAP_PROP_FRAME_COUNT), 20);
  EXPECT_NEAR(c.get(cv::CAP_PROP_FPS), 15, 1e-6);
  std::string why;
  auto r = MjpegAviReader::Open(path, &why);
  ASSERT_TRUE(r) << why;
  EXPECT_EQ(r->Get(cv::CAP_PROP_FRAME_COUNT), 20);
  const auto frames = ReadAll(path);
  ASSERT_EQ(frames.size(), 20u);
  for (int i = 0; i < 20; ++i)
    EXPECT_LT(MeanDiff(frames[static_cast<std::size_t>(i)], Picture(i)), 6.0);

  MjpegAviWriterOptions ntsc;
  ntsc.fps = 29.97;
  cv::VideoCapture n(Record("ntsc.avi", 3, ntsc), cv::CAP_FFMPEG);
  EXPECT_NEAR(n.get(cv::CAP_PROP_FPS), 29.97, 1e-3);
}

// Past the RIFF limit (1 GB on a robot; a few kilobytes here) the frames go on in OpenDML's
// AVIX lists: FFmpeg follows the indexes, the reader the lists, and both find every frame.
TEST_F(MjpegAviWriting, LongRecordingsGoOnInOpenDmlRiffs) {
  MjpegAviWriterOptions o;
  o.riff_limit_bytes = 12000;
  const std::string path = Record("long.avi", 40, o);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  int avix = 0;
  for (std::size_t at = bytes.find("AVIX"); at != std::string::npos;
       at = bytes.find("AVIX", at + 1))
    ++avix;
  EXPECT_GE(avix, 3);
  EXPECT_EQ(CheckWithFFmpeg(path, 40), 40);
  const auto frames = ReadAll(path);
  ASSERT_EQ(frames.size(), 40u);
  for (int i = 0; i < 40; ++i)
    EXPECT_LT(MeanDiff(frames[static_cast<std::size_t>(i)], Picture(i)), 6.0);
}

// A recording cut off (the power went) after the recorder's last flush, in its fourth RIFF:
// every frame flushed reads, though no size or index was filled in.
TEST_F(MjpegAviWriting, ARecordingCutOffReadsToItsLastFlushedFrame) {
  MjpegAviWriterOptions o;
  o.riff_limit_bytes = 12000;
  const std::string path = (dir_ / "cut.avi").string();
  std::string why;
  auto w = MjpegAviWriter::Open(path, {64, 48}, o, &why);
  ASSERT_TRUE(w) << why;
  for (int i = 0; i < 30; ++i) w->Write(Picture(i));
  w->Flush();
  const std::string copy = (dir_ / "copy.avi").string();
  fs::copy_file(path, copy);
  std::ifstream in(copy, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  ASSERT_NE(bytes.find("AVIX"), std::string::npos);
  const auto frames = ReadAll(copy);
  ASSERT_EQ(frames.size(), 30u);
  EXPECT_LT(MeanDiff(frames[29], Picture(29)), 6.0);
  EXPECT_TRUE(w->Close());
}

TEST_F(MjpegAviWriting, OtherSizesGreyFramesAndAFullDisk) {
  std::string why;
  EXPECT_FALSE(MjpegAviWriter::Open((dir_ / "x.avi").string(), {0, 48}, {}, &why));
  EXPECT_NE(why.find("0 x 48"), std::string::npos) << why;
  EXPECT_FALSE(MjpegAviWriter::Open((dir_ / "no" / "x.avi").string(), {64, 48}, {}, &why));
  EXPECT_NE(why.find("cannot write"), std::string::npos) << why;
  {
    auto w = MjpegAviWriter::Open((dir_ / "mixed.avi").string(), {64, 48}, {}, &why);
    ASSERT_TRUE(w) << why;
    cv::Mat grey;
    cv::cvtColor(Picture(0), grey, cv::COLOR_BGR2GRAY);
    w->Write(grey);
    cv::Mat big;
    cv::resize(Picture(1), big, {128, 96});
    w->Write(big);  // Resized to the file's size.
    ASSERT_TRUE(w->Close()) << w->error();
  }
  const auto frames = ReadAll((dir_ / "mixed.avi").string());
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].size(), cv::Size(64, 48));
  EXPECT_LT(MeanDiff(frames[1], Picture(1)), 6.0);
  // A full disk: the writer stops and says so; nothing crashes.
  auto full = MjpegAviWriter::Open("/dev/full", {64, 48}, {}, &why);
  if (full) {
    for (int i = 0; i < 200 && full->IsOpened(); ++i) full->Write(Picture(i));
    EXPECT_FALSE(full->IsOpened());
    EXPECT_FALSE(full->Close());
    EXPECT_NE(full->error().find("No space left on device"), std::string::npos) << full->error();
  } else {
    EXPECT_NE(why.find("No space left on device"), std::string::npos) << why;
  }
}

}  // namespace
}  // namespace idog::devices::camera
