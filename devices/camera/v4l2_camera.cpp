#include "devices/camera/v4l2_camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <opencv2/imgproc.hpp>

namespace idog::devices::camera {
namespace {

class SystemIo final : public V4l2Io {
 public:
  int Open(const char* path, int flags) override { return ::open(path, flags); }
  int Close(int fd) override { return ::close(fd); }
  int Ioctl(int fd, unsigned long request, void* arg) override { return ::ioctl(fd, request, arg); }
  void* Mmap(std::size_t length, int fd, std::int64_t offset) override {
    return ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, fd,
                  static_cast<off_t>(offset));
  }
  int Munmap(void* address, std::size_t length) override { return ::munmap(address, length); }
  int Poll(int fd, int timeout_ms) override {
    pollfd p{fd, POLLIN, 0};
    const int n = ::poll(&p, 1, timeout_ms);
    if (n > 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL)) && !(p.revents & POLLIN)) {
      errno = 0;  // Not a failed call: the device's own error (unplugged, not streaming).
      return -1;
    }
    return n;
  }
};

std::string FourccText(std::uint32_t f) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((f >> (8 * i)) & 0xFF);
    s += (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

std::string Errno(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

// A bounded C string from a fixed array the driver filled (it may lack its terminator).
std::string Text(const std::uint8_t* p, std::size_t n) {
  std::size_t len = 0;
  while (len < n && p[len] != 0) ++len;
  return std::string(reinterpret_cast<const char*>(p), len);
}

}  // namespace

std::shared_ptr<V4l2Io> SystemV4l2Io() {
  static const auto io = std::make_shared<SystemIo>();
  return io;
}

std::unique_ptr<V4l2Camera> V4l2Camera::Open(const std::string& path, const V4l2Options& options,
                                             std::shared_ptr<V4l2Io> io, std::string* error,
                                             bool* unsupported) {
  if (unsupported) *unsupported = false;
  std::unique_ptr<V4l2Camera> c(new V4l2Camera(io ? std::move(io) : SystemV4l2Io()));
  std::string why;
  if (!c->Start(path, options, &why, unsupported)) {
    if (error) *error = "the camera at " + path + ": " + why;
    return nullptr;
  }
  return c;
}

V4l2Camera::~V4l2Camera() { Release(); }

int V4l2Camera::Xioctl(unsigned long request, void* arg) {
  int r;
  do {
    r = io_->Ioctl(fd_, request, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

bool V4l2Camera::Start(const std::string& path, const V4l2Options& options, std::string* error,
                       bool* unsupported) {
  // On failure Open drops the camera, whose destructor releases what was set up so far.
  timeout_ = options.timeout;
  fd_ = io_->Open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    *error = Errno("cannot open it");
    return false;
  }
  v4l2_capability cap{};
  if (Xioctl(VIDIOC_QUERYCAP, &cap) != 0) {
    *error = Errno("it is not a V4L2 device (VIDIOC_QUERYCAP)");
    return false;
  }
  card_ = Text(cap.card, sizeof cap.card);
  const std::uint32_t caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
    *error = "it does not capture video by streaming (" + card_ + ")";
    return false;
  }
  // The formats it offers: YUYV needs no decoding; Motion-JPEG is what most webcams give at
  // larger sizes.
  bool yuyv = false, mjpeg = false;
  std::string offered;
  for (std::uint32_t i = 0; i < 64; ++i) {
    v4l2_fmtdesc d{};
    d.index = i;
    d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (Xioctl(VIDIOC_ENUM_FMT, &d) != 0) break;
    offered += (offered.empty() ? "" : ", ") + FourccText(d.pixelformat);
    if (d.pixelformat == V4L2_PIX_FMT_YUYV) yuyv = true;
    if (d.pixelformat == V4L2_PIX_FMT_MJPEG || d.pixelformat == V4L2_PIX_FMT_JPEG) {
      mjpeg = true;
      if (!yuyv) format_ = d.pixelformat;
    }
  }
  if (yuyv) format_ = V4L2_PIX_FMT_YUYV;
  if (!yuyv && !mjpeg) {
    *error = "it offers " + (offered.empty() ? std::string("no format") : offered) +
             ", neither YUYV nor Motion-JPEG";
    if (unsupported) *unsupported = true;
    return false;
  }
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<std::uint32_t>(options.width);
  fmt.fmt.pix.height = static_cast<std::uint32_t>(options.height);
  fmt.fmt.pix.pixelformat = format_;
  fmt.fmt.pix.field = V4L2_FIELD_ANY;
  if (Xioctl(VIDIOC_S_FMT, &fmt) != 0) {
    *error = Errno("it refused the format (VIDIOC_S_FMT)");
    return false;
  }
  const v4l2_pix_format& pix = fmt.fmt.pix;
  if (pix.width == 0 || pix.height == 0 || pix.width > media::kMaxJpegSide ||
      pix.height > media::kMaxJpegSide) {
    *error = "it gave a size of " + std::to_string(pix.width) + " x " + std::to_string(pix.height);
    return false;
  }
  if (pix.pixelformat != V4L2_PIX_FMT_YUYV && pix.pixelformat != V4L2_PIX_FMT_MJPEG &&
      pix.pixelformat != V4L2_PIX_FMT_JPEG) {
    *error = "it gave the format " + FourccText(pix.pixelformat) + ", not the one asked for";
    if (unsupported) *unsupported = true;
    return false;
  }
  format_ = pix.pixelformat;
  width_ = static_cast<int>(pix.width);
  height_ = static_cast<int>(pix.height);
  bytes_per_line_ = pix.bytesperline;
  if (format_ == V4L2_PIX_FMT_YUYV) {
    if (bytes_per_line_ < pix.width * 2) bytes_per_line_ = pix.width * 2;
    if (bytes_per_line_ > pix.width * 2 + 4096) {
      *error = "it gave " + std::to_string(pix.bytesperline) + " bytes a line";
      return false;
    }
  }
  // The frame rate, where the driver lets it be set; what it gives is what counts.
  fps_ = options.fps;
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (Xioctl(VIDIOC_G_PARM, &parm) == 0 && (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME) &&
      options.fps > 0) {
    parm.parm.capture.timeperframe.numerator = 1000;
    parm.parm.capture.timeperframe.denominator =
        static_cast<std::uint32_t>(options.fps * 1000 + 0.5);
    if (Xioctl(VIDIOC_S_PARM, &parm) == 0 && parm.parm.capture.timeperframe.numerator > 0 &&
        parm.parm.capture.timeperframe.denominator > 0) {
      const double f = static_cast<double>(parm.parm.capture.timeperframe.denominator) /
                       parm.parm.capture.timeperframe.numerator;
      if (f > 0 && f <= 1000) fps_ = f;
    }
  }
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(std::max(2, std::min(options.buffers, 32)));
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (Xioctl(VIDIOC_REQBUFS, &req) != 0) {
    *error = Errno("it has no memory-mapped buffers (VIDIOC_REQBUFS)");
    return false;
  }
  if (req.count < 2 || req.count > 32) {
    *error = "it gave " + std::to_string(req.count) + " buffers";
    return false;
  }
  const std::size_t least =
      format_ == V4L2_PIX_FMT_YUYV ? static_cast<std::size_t>(bytes_per_line_) * pix.height : 1;
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (Xioctl(VIDIOC_QUERYBUF, &b) != 0) {
      *error = Errno("VIDIOC_QUERYBUF");
      return false;
    }
    if (b.length < least || b.length > (64u << 20)) {
      *error = "it gave a buffer of " + std::to_string(b.length) + " bytes";
      return false;
    }
    void* p = io_->Mmap(b.length, fd_, b.m.offset);
    if (p == MAP_FAILED) {
      *error = Errno("cannot map its buffer");
      return false;
    }
    buffers_.push_back({p, b.length});
    if (Xioctl(VIDIOC_QBUF, &b) != 0) {
      *error = Errno("VIDIOC_QBUF");
      return false;
    }
  }
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (Xioctl(VIDIOC_STREAMON, &type) != 0) {
    *error = Errno("it would not start (VIDIOC_STREAMON)");
    return false;
  }
  streaming_ = true;
  return true;
}

bool V4l2Camera::Convert(const std::uint8_t* data, std::size_t used, cv::Mat& image) {
  if (format_ == V4L2_PIX_FMT_YUYV) {
    if (used < static_cast<std::size_t>(bytes_per_line_) * static_cast<std::size_t>(height_))
      return false;  // A short frame.
    const cv::Mat yuyv(height_, width_, CV_8UC2, const_cast<std::uint8_t*>(data), bytes_per_line_);
    cv::cvtColor(yuyv, image, cv::COLOR_YUV2BGR_YUYV);
    return true;
  }
  return decoder_.Decode(data, used, image, nullptr);
}

bool V4l2Camera::Read(cv::Mat& image) {
  if (fd_ < 0 || !streaming_) return false;
  const auto deadline = std::chrono::steady_clock::now() + timeout_;
  for (;;) {
    const auto now = std::chrono::steady_clock::now();
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - now);
    if (now >= deadline) {
      last_error_ = "no frame for " + std::to_string(timeout_.count()) + " ms";
      return false;
    }
    errno = 0;
    const int ready = io_->Poll(fd_, static_cast<int>(left.count()));
    if (ready < 0) {
      if (errno == EINTR) continue;
      last_error_ = errno != 0 ? Errno("poll") : "the device reports an error (unplugged?)";
      return false;
    }
    if (ready == 0) continue;  // The deadline says when to give up.
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (Xioctl(VIDIOC_DQBUF, &b) != 0) {
      if (errno == EAGAIN) continue;
      last_error_ = Errno("VIDIOC_DQBUF");  // ENODEV: unplugged.
      return false;
    }
    if (b.index >= buffers_.size()) {  // Not one of ours: nothing to give back.
      ++skipped_;
      continue;
    }
    const Buffer& buf = buffers_[b.index];
    const bool ok = !(b.flags & V4L2_BUF_FLAG_ERROR) && b.bytesused > 0 &&
                    b.bytesused <= buf.length &&
                    Convert(static_cast<const std::uint8_t*>(buf.data), b.bytesused, image);
    if (Xioctl(VIDIOC_QBUF, &b) != 0) {
      last_error_ = Errno("VIDIOC_QBUF");
      return false;
    }
    if (!ok) {
      ++skipped_;
      continue;
    }
    ++read_;
    return true;
  }
}

double V4l2Camera::Get(int property) const {
  return media::CaptureProperty(property, width_, height_, fps_, 0, read_);
}

std::string V4l2Camera::Backend() const {
  return "IDOG_V4L2 " + (format_ == V4L2_PIX_FMT_YUYV ? std::string("YUYV") : FourccText(format_));
}

void V4l2Camera::Release() {
  if (fd_ < 0) return;
  if (streaming_) {
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    Xioctl(VIDIOC_STREAMOFF, &type);
    streaming_ = false;
  }
  for (const Buffer& b : buffers_) io_->Munmap(b.data, b.length);
  buffers_.clear();
  io_->Close(fd_);
  fd_ = -1;
}

}  // namespace idog::devices::camera
