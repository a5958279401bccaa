// Image files, other video files and other cameras (OpenCV imgcodecs and videoio), loaded only
// when first used (issue 14). Those two OpenCV modules pull in some 240 shared libraries
// (FFmpeg, GStreamer, GDAL, DICOM, ...): loaded at start-up they cost `idog` 55 to 64 MB of its
// resident memory and their relocations, whether or not it ever reads a file. They live in a
// plugin, libidog_media.so, that this loads with dlopen the first time an image file, a video
// file other than Motion-JPEG AVI, or a camera other than a YUYV or Motion-JPEG webcam is asked
// for. What iDog needs on the robot is done without it: JPEG pictures (jpeg.hpp), Motion-JPEG
// AVI recordings read and written (devices/camera/mjpeg_avi*.hpp) and V4L2 webcams
// (devices/camera/v4l2_camera.hpp); `idog run` on the simulated world never loads it.
//
// The plugin is looked for at $IDOG_MEDIA_PLUGIN, then beside the executable, then in the
// install's library directory, then where the build put it. It is never unloaded.
// Thread-safe: the first use loads it once, whichever thread asks.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace idog::media {

// A camera device, a video file or a pattern of images, read frame by frame (cv::VideoCapture).
class Capture {
 public:
  virtual ~Capture() = default;
  virtual bool IsOpened() const = 0;
  virtual bool Read(cv::Mat& image) = 0;
  virtual bool Set(int property, double value) = 0;  // cv::CAP_PROP_*.
  virtual double Get(int property) const = 0;
  virtual std::string Backend() const = 0;  // "V4L2", "FFMPEG", ...; "" if none.
  virtual void Release() = 0;
};

// A capture's answers to Get for the captures that are not OpenCV's: cv::CAP_PROP_FRAME_WIDTH,
// _HEIGHT, _FPS, _FRAME_COUNT and _POS_FRAMES; 0 for any other property.
double CaptureProperty(int property, int width, int height, double fps, long frame_count,
                       long position);

// What the plugin gives; its version must be kAbi.
inline constexpr int kAbi = 3;
struct Api {
  int abi = 0;
  cv::Mat (*read_image)(const std::string& path, int flags);  // cv::imread.
  bool (*write_image)(const std::string& path, const cv::Mat& image);
  // Source and cv::CAP_* backend; never null (IsOpened() says whether it opened).
  std::unique_ptr<Capture> (*open_capture)(const std::string& source, int backend);
};

// The plugin, loaded on first call; null when it cannot be (`error`, if given, says why).
const Api* Load(std::string* error = nullptr);
// Whether it is loaded (for tests: `idog run` on the simulated world should not load it).
bool Loaded();

// The common calls. An image that cannot be read is empty, as with cv::imread; when the plugin
// is missing, `error` (if given) says so, and the calls fail as a file that cannot be read or
// written would.
cv::Mat ReadImage(const std::string& path, int flags, std::string* error = nullptr);
bool WriteImage(const std::string& path, const cv::Mat& image, std::string* error = nullptr);
// JPEG for the live view: TurboJPEG in this library (jpeg.hpp), never the plugin.
bool EncodeJpeg(const cv::Mat& image, int quality, std::vector<std::uint8_t>& out);
std::unique_ptr<Capture> OpenCapture(const std::string& source, int backend,
                                     std::string* error = nullptr);

}  // namespace idog::media
