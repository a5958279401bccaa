// The webcam, or what stands in for it: a V4L2 device (/dev/videoN, with the width, height and
// frame rate asked for), a video file, or an image sequence ("frames/img_%04d.png" or a glob
// such as "frames/*.png"). A webcam giving YUYV or Motion-JPEG (v4l2_camera.hpp) and iDog's own
// Motion-JPEG AVI recordings (mjpeg_avi.hpp) are read here; anything else by OpenCV videoio, in
// the media plugin (media.hpp), loaded only then.
//
// Threading: Read() blocks until a frame arrives, so the app calls it on its vision worker,
// never on the io_context thread. A device that fails is reopened (at most once per
// `reopen_interval`), so Read() never spins. Stalls are detected by StallMonitor, which the
// io_context side runs with the frames' arrival times.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "devices/camera/v4l2_camera.hpp"
#include "devices/media/media.hpp"
#include "nav_core/common/status.hpp"

namespace idog::devices::camera {

struct CameraOptions {
  std::string source = "/dev/video0";
  int width = 640;
  int height = 480;
  double fps = 15;
  bool loop = false;  // Files and sequences start again at their end.
  bool pace =
      true;  // Files and sequences play at `fps`, as a camera would; false = as fast as read.
  std::chrono::milliseconds reopen_interval{500};
  std::chrono::milliseconds device_timeout{2000};  // A webcam silent this long has failed.
  std::shared_ptr<V4l2Io> v4l2_io;                 // The kernel's V4L2 calls; null: the real ones.
};

// The camera as a config file sets it (idog run, the self-test): files and sequences loop.
CameraOptions ConfiguredCamera(std::string source, int width, int height, double fps);

enum class SourceKind { kDevice, kVideoFile, kImageSequence };
const char* ToString(SourceKind kind);
SourceKind ClassifySource(const std::string& source);

struct CameraFrame {
  cv::Mat image;                      // 8-bit BGR.
  std::chrono::nanoseconds stamp{0};  // Steady-clock time of capture.
  long index = 0;                     // Frames since Open().
};

struct ReadResult {
  std::optional<CameraFrame> frame;
  std::string error;  // Why not, for a person: "end of the video", "cannot read /dev/video0".
  bool end_of_stream = false;  // A file or sequence ran out (and does not loop).
};

class CameraSource {
 public:
  explicit CameraSource(CameraOptions options) : options_(std::move(options)) {}

  Status Open();
  ReadResult Read();
  void Close();
  bool is_open() const { return open_; }
  SourceKind kind() const { return kind_; }
  // What was actually negotiated (a device may give another size or rate).
  cv::Size size() const { return size_; }
  double fps() const { return fps_; }
  // The backend in use: "IDOG_V4L2 YUYV" or "IDOG_V4L2 MJPG" (a webcam), "IDOG_MJPEG_AVI" (a
  // recording), or OpenCV's ("V4L2", "FFMPEG", "CV_IMAGES", ...); "" when not open.
  std::string backend() const;

 private:
  Status OpenCapture();

  CameraOptions options_;
  SourceKind kind_ = SourceKind::kDevice;
  std::unique_ptr<media::Capture> capture_;  // Null until opened.
  std::vector<std::string> files_;           // Glob sequences.
  std::size_t next_file_ = 0;
  bool open_ = false;
  long index_ = 0;
  cv::Size size_;
  double fps_ = 0;
  std::chrono::steady_clock::time_point last_reopen_{};
  std::chrono::steady_clock::time_point next_frame_{};
};

// Watches frame arrival times: a stall is no frame for `timeout` (DESIGN.md: 0.5 s); it is
// reported once, and its end (a frame again) once. Pure: times come in as arguments.
class StallMonitor {
 public:
  explicit StallMonitor(std::chrono::milliseconds timeout = std::chrono::milliseconds(500))
      : timeout_(timeout) {}
  enum class Change { kNone, kStalled, kRecovered };
  Change Frame(std::chrono::nanoseconds now);
  Change Check(std::chrono::nanoseconds now);
  bool stalled() const { return stalled_; }

 private:
  std::chrono::milliseconds timeout_;
  std::optional<std::chrono::nanoseconds> last_;
  bool stalled_ = false;
};

// True when a frame is all but black (mean below `threshold` grey levels): a covered lens or a
// dead sensor, for the self-test.
bool IsBlack(const cv::Mat& image, double threshold = 8.0);

}  // namespace idog::devices::camera
