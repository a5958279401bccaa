// A webcam's side of the V4L2 capture API, for the driver's tests (devices/camera/v4l2_camera):
// it answers the ioctls the kernel's uvcvideo answers (QUERYCAP, ENUM_FMT, S_FMT, G_PARM and
// S_PARM, REQBUFS, QUERYBUF, QBUF, DQBUF, STREAMON, STREAMOFF) with the kernel's semantics (a
// buffer is filled only while queued and streaming; DQBUF on a non-blocking descriptor with
// none ready is EAGAIN; poll is an error with nothing queued), maps its buffers, and fills each
// frame as YUYV or Motion-JPEG from a picture the test gives. There is no /dev/video here and no
// v4l2loopback; this sits where the kernel would (V4l2Io).
//
// Faults a test can inject: unplugging (every call then ENODEV, poll an error), a stall (poll
// times out), and hostile buffers: one marked as an error, one whose bytes used exceed its
// length, one with an index the driver never mapped, a short frame. And a driver that answers
// S_FMT or REQBUFS or QUERYBUF with nonsense.
#pragma once

#include <linux/videodev2.h>

#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "devices/camera/v4l2_camera.hpp"

namespace idog::testing {

struct V4l2EmulatorOptions {
  std::string card = "Emulated UVC Camera";
  std::vector<std::uint32_t> formats = {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG};
  std::vector<cv::Size> sizes = {{640, 480}, {320, 240}};  // S_FMT picks the nearest.
  bool time_per_frame = true;                              // The frame rate can be set.
  std::vector<double> rates = {30, 15, 5};                 // S_PARM picks the nearest.
  std::uint32_t max_buffers = 4;
  std::uint32_t line_padding = 0;  // Bytes after each YUYV line.
  // The picture of frame n, 8-bit BGR (resized to the negotiated size).
  std::function<cv::Mat(long n)> picture;
  // Nonsense answers: a width from S_FMT, a count from REQBUFS, a length from QUERYBUF (0: none).
  std::uint32_t bad_width = 0;
  std::uint32_t bad_count = 0;
  std::uint32_t bad_length = 0;
};

enum class BadBuffer { kErrorFlag, kOverlong, kForeignIndex, kShort };

class V4l2Emulator final : public devices::camera::V4l2Io {
 public:
  explicit V4l2Emulator(V4l2EmulatorOptions options) : o_(std::move(options)) {}

  int Open(const char* path, int flags) override;
  int Close(int fd) override;
  int Ioctl(int fd, unsigned long request, void* arg) override;
  void* Mmap(std::size_t length, int fd, std::int64_t offset) override;
  int Munmap(void* address, std::size_t length) override;
  int Poll(int fd, int timeout_ms) override;

  void Unplug();
  void Replug();
  void Stall(bool on);
  void Next(BadBuffer bad);  // The next frame dequeued is bad in this way.

  // What the driver left: open descriptors, mapped buffers, whether it streams.
  int open_fds() const;
  int mapped() const;
  bool streaming() const;
  long frames_sent() const;
  std::uint32_t format() const;
  cv::Size size() const;

 private:
  struct Buffer {
    std::vector<std::uint8_t> memory;
    bool queued = false;
    bool mapped = false;
  };
  int Handle(unsigned long request, void* arg);
  void Fill(Buffer& b, v4l2_buffer& out);

  V4l2EmulatorOptions o_;
  mutable std::mutex mu_;
  int open_fds_ = 0;
  bool unplugged_ = false, stalled_ = false, streaming_ = false;
  std::uint32_t format_ = 0;
  cv::Size size_;
  std::uint32_t bytes_per_line_ = 0;
  double rate_ = 30;
  std::vector<Buffer> buffers_;
  std::deque<std::uint32_t> queue_;
  std::deque<BadBuffer> bad_;
  long sent_ = 0;
};

}  // namespace idog::testing
