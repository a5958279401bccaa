// A V4L2 webcam, driven through the kernel's video capture API without OpenCV's videoio
// (issue 14): videoio's V4L2 backend lives in the same library as its FFmpeg and GStreamer ones,
// and loading it costs `idog run` some 55 MB and 240 libraries. This is the part iDog uses:
// VIDIOC_QUERYCAP, ENUM_FMT, S_FMT, S_PARM, memory-mapped streaming (REQBUFS, QUERYBUF, QBUF,
// DQBUF, STREAMON/OFF), poll. The frame comes as YUYV (converted with imgproc) or Motion-JPEG
// (decoded with TurboJPEG, jpeg.hpp); a camera offering neither is left to the media plugin.
//
// Everything the driver gives back is checked before use: the negotiated size against the
// largest picture, a buffer's index against the buffers mapped, its bytes used against its
// length and the frame's size. A buffer marked as an error is given back and skipped. A camera
// unplugged (ENODEV) or silent for `timeout` ends Read() with false; CameraSource reopens it.
//
// The system calls go through V4l2Io, so that tests can put an emulator of a camera (the
// kernel's side of the API, tests/emulators/v4l2_emulator) where the kernel would be.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "devices/media/jpeg.hpp"
#include "devices/media/media.hpp"

namespace idog::devices::camera {

// The system calls the driver makes; SystemV4l2Io() is the kernel's.
class V4l2Io {
 public:
  virtual ~V4l2Io() = default;
  virtual int Open(const char* path, int flags) = 0;
  virtual int Close(int fd) = 0;
  virtual int Ioctl(int fd, unsigned long request, void* arg) = 0;          // errno set on -1.
  virtual void* Mmap(std::size_t length, int fd, std::int64_t offset) = 0;  // MAP_FAILED on error.
  virtual int Munmap(void* address, std::size_t length) = 0;
  virtual int Poll(int fd, int timeout_ms) = 0;  // >0 readable, 0 timed out, <0 error.
};
std::shared_ptr<V4l2Io> SystemV4l2Io();

struct V4l2Options {
  int width = 640;
  int height = 480;
  double fps = 15;
  int buffers = 4;
  std::chrono::milliseconds timeout{2000};  // No frame for this long: Read() fails.
};

class V4l2Camera final : public media::Capture {
 public:
  // Opens and starts streaming; null, with `error` saying why. `unsupported` (if given) is set
  // when the device works but offers neither YUYV nor Motion-JPEG (the caller may try videoio).
  static std::unique_ptr<V4l2Camera> Open(const std::string& path, const V4l2Options& options,
                                          std::shared_ptr<V4l2Io> io, std::string* error,
                                          bool* unsupported = nullptr);
  ~V4l2Camera() override;

  bool IsOpened() const override { return fd_ >= 0; }
  bool Read(cv::Mat& image) override;               // The next frame, 8-bit BGR.
  bool Set(int, double) override { return false; }  // Size and rate are set at Open.
  double Get(int property) const override;          // FRAME_WIDTH, _HEIGHT, FPS, POS_FRAMES.
  std::string Backend() const override;             // "IDOG_V4L2 YUYV" or "IDOG_V4L2 MJPG".
  void Release() override;

  int width() const { return width_; }
  int height() const { return height_; }
  double fps() const { return fps_; }
  std::uint32_t pixel_format() const { return format_; }
  long frames_skipped() const { return skipped_; }
  const std::string& card() const { return card_; }              // The device's name, for the log.
  const std::string& last_error() const { return last_error_; }  // Why Read() last failed.

 private:
  struct Buffer {
    void* data = nullptr;
    std::size_t length = 0;
  };
  explicit V4l2Camera(std::shared_ptr<V4l2Io> io) : io_(std::move(io)) {}
  bool Start(const std::string& path, const V4l2Options& options, std::string* error,
             bool* unsupported);
  int Xioctl(unsigned long request, void* arg);
  bool Convert(const std::uint8_t* data, std::size_t used, cv::Mat& image);

  std::shared_ptr<V4l2Io> io_;
  int fd_ = -1;
  std::vector<Buffer> buffers_;
  bool streaming_ = false;
  int width_ = 0, height_ = 0;
  std::uint32_t bytes_per_line_ = 0;
  std::uint32_t format_ = 0;
  double fps_ = 0;
  std::chrono::milliseconds timeout_{2000};
  long read_ = 0, skipped_ = 0;
  std::string card_, last_error_;
  media::JpegDecoder decoder_;
};

}  // namespace idog::devices::camera
