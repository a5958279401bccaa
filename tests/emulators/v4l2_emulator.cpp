#include "tests/emulators/v4l2_emulator.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "devices/media/jpeg.hpp"

namespace idog::testing {
namespace {

constexpr int kFd = 4242;
constexpr std::uint32_t kOffsetStep = 1u << 24;  // A buffer's mmap offset: index * step.

void CopyText(std::uint8_t* dst, std::size_t n, const std::string& s) {
  std::memset(dst, 0, n);
  std::memcpy(dst, s.data(), std::min(n - 1, s.size()));
}

// BGR to packed YUYV (Y0 U Y1 V) in BT.601's video range (Y 16 to 235), U and V of the pair's
// mean colour, as a UVC webcam sends it.
void ToYuyv(const cv::Mat& bgr, std::uint8_t* out, std::uint32_t bytes_per_line) {
  auto clamp = [](double v) {
    return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
  };
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* p = bgr.ptr<cv::Vec3b>(y);
    std::uint8_t* row = out + static_cast<std::size_t>(y) * bytes_per_line;
    for (int x = 0; x + 1 < bgr.cols; x += 2) {
      auto luma = [&](const cv::Vec3b& c) {
        return 16 + 0.257 * c[2] + 0.504 * c[1] + 0.098 * c[0];
      };
      const double r = (p[x][2] + p[x + 1][2]) / 2.0, g = (p[x][1] + p[x + 1][1]) / 2.0,
                   b = (p[x][0] + p[x + 1][0]) / 2.0;
      row[2 * x] = clamp(luma(p[x]));
      row[2 * x + 1] = clamp(128 - 0.148 * r - 0.291 * g + 0.439 * b);
      row[2 * x + 2] = clamp(luma(p[x + 1]));
      row[2 * x + 3] = clamp(128 + 0.439 * r - 0.368 * g - 0.071 * b);
    }
  }
}

}  // namespace

int V4l2Emulator::Open(const char*, int) {
  std::lock_guard<std::mutex> l(mu_);
  if (unplugged_) {
    errno = ENOENT;
    return -1;
  }
  ++open_fds_;
  return kFd;
}

int V4l2Emulator::Close(int fd) {
  std::lock_guard<std::mutex> l(mu_);
  if (fd != kFd || open_fds_ == 0) {
    errno = EBADF;
    return -1;
  }
  --open_fds_;
  if (open_fds_ == 0) {  // The kernel frees the buffers with the last descriptor.
    streaming_ = false;
    queue_.clear();
    buffers_.clear();
  }
  return 0;
}

void* V4l2Emulator::Mmap(std::size_t length, int fd, std::int64_t offset) {
  std::lock_guard<std::mutex> l(mu_);
  const auto i = static_cast<std::size_t>(offset / kOffsetStep);
  if (fd != kFd || unplugged_ || offset % kOffsetStep != 0 || i >= buffers_.size() ||
      length > buffers_[i].memory.size()) {
    errno = EINVAL;
    return MAP_FAILED;
  }
  buffers_[i].mapped = true;
  return buffers_[i].memory.data();
}

int V4l2Emulator::Munmap(void* address, std::size_t) {
  std::lock_guard<std::mutex> l(mu_);
  for (Buffer& b : buffers_) {
    if (b.memory.data() == address) {
      b.mapped = false;
      return 0;
    }
  }
  errno = EINVAL;
  return -1;
}

int V4l2Emulator::Poll(int, int timeout_ms) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (unplugged_ || !streaming_ || queue_.empty()) {
      errno = 0;
      return -1;  // POLLERR.
    }
    if (!stalled_) return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(std::min(timeout_ms, 20)));
  return 0;
}

int V4l2Emulator::Ioctl(int fd, unsigned long request, void* arg) {
  std::lock_guard<std::mutex> l(mu_);
  if (fd != kFd || open_fds_ == 0) {
    errno = EBADF;
    return -1;
  }
  if (unplugged_) {
    errno = ENODEV;
    return -1;
  }
  const int r = Handle(request, arg);
  if (r != 0) errno = r;
  return r == 0 ? 0 : -1;
}

int V4l2Emulator::Handle(unsigned long request, void* arg) {
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* c = static_cast<v4l2_capability*>(arg);
      *c = {};
      CopyText(c->driver, sizeof c->driver, "uvcvideo");
      CopyText(c->card, sizeof c->card, o_.card);
      CopyText(c->bus_info, sizeof c->bus_info, "usb-0000:00:14.0-1");
      c->device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
      c->capabilities = c->device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto* d = static_cast<v4l2_fmtdesc*>(arg);
      if (d->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || d->index >= o_.formats.size()) return EINVAL;
      d->pixelformat = o_.formats[d->index];
      d->flags = d->pixelformat == V4L2_PIX_FMT_MJPEG ? V4L2_FMT_FLAG_COMPRESSED : 0;
      return 0;
    }
    case VIDIOC_S_FMT: {
      auto* f = static_cast<v4l2_format*>(arg);
      if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return EINVAL;
      if (streaming_ || !buffers_.empty()) return EBUSY;
      auto& p = f->fmt.pix;
      if (std::find(o_.formats.begin(), o_.formats.end(), p.pixelformat) == o_.formats.end())
        p.pixelformat = o_.formats.empty() ? V4L2_PIX_FMT_YUYV : o_.formats[0];
      cv::Size best = o_.sizes.at(0);
      for (const cv::Size& s : o_.sizes) {
        if (std::abs(s.width - static_cast<int>(p.width)) +
                std::abs(s.height - static_cast<int>(p.height)) <
            std::abs(best.width - static_cast<int>(p.width)) +
                std::abs(best.height - static_cast<int>(p.height)))
          best = s;
      }
      size_ = best;
      format_ = p.pixelformat;
      p.width = o_.bad_width ? o_.bad_width : static_cast<std::uint32_t>(best.width);
      p.height = static_cast<std::uint32_t>(best.height);
      p.field = V4L2_FIELD_NONE;
      bytes_per_line_ = format_ == V4L2_PIX_FMT_YUYV
                            ? static_cast<std::uint32_t>(best.width) * 2 + o_.line_padding
                            : 0;
      p.bytesperline = bytes_per_line_;
      p.sizeimage = format_ == V4L2_PIX_FMT_YUYV ? bytes_per_line_ * p.height
                                                 : static_cast<std::uint32_t>(best.area()) * 2;
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto* s = static_cast<v4l2_streamparm*>(arg);
      if (s->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return EINVAL;
      if (!o_.time_per_frame && request == VIDIOC_S_PARM) return EINVAL;
      auto& t = s->parm.capture.timeperframe;
      if (request == VIDIOC_S_PARM && t.numerator > 0 && t.denominator > 0) {
        const double want = static_cast<double>(t.denominator) / t.numerator;
        rate_ = o_.rates.at(0);
        for (double r : o_.rates)
          if (std::abs(r - want) < std::abs(rate_ - want)) rate_ = r;
      }
      s->parm.capture = {};
      s->parm.capture.capability = o_.time_per_frame ? V4L2_CAP_TIMEPERFRAME : 0;
      s->parm.capture.timeperframe = {1, static_cast<std::uint32_t>(rate_)};
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto* r = static_cast<v4l2_requestbuffers*>(arg);
      if (r->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || r->memory != V4L2_MEMORY_MMAP) return EINVAL;
      if (streaming_) return EBUSY;
      for (const Buffer& b : buffers_)
        if (b.mapped) return EBUSY;
      const std::uint32_t n = std::min(r->count, o_.max_buffers);
      buffers_.assign(n, Buffer{});
      const std::size_t length =
          format_ == V4L2_PIX_FMT_YUYV
              ? static_cast<std::size_t>(bytes_per_line_) * static_cast<std::size_t>(size_.height)
              : static_cast<std::size_t>(size_.area()) * 2;
      for (Buffer& b : buffers_) b.memory.assign(length, 0);
      queue_.clear();
      r->count = o_.bad_count ? o_.bad_count : n;
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= buffers_.size()) return EINVAL;
      b->length = o_.bad_length ? o_.bad_length
                                : static_cast<std::uint32_t>(buffers_[b->index].memory.size());
      b->m.offset = b->index * kOffsetStep;
      b->flags = buffers_[b->index].queued ? V4L2_BUF_FLAG_QUEUED : 0;
      return 0;
    }
    case VIDIOC_QBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= buffers_.size() || buffers_[b->index].queued) return EINVAL;
      buffers_[b->index].queued = true;
      queue_.push_back(b->index);
      return 0;
    }
    case VIDIOC_DQBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (!streaming_) return EINVAL;
      if (queue_.empty() || stalled_) return EAGAIN;
      const std::uint32_t i = queue_.front();
      queue_.pop_front();
      buffers_[i].queued = false;
      *b = {};
      b->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      b->memory = V4L2_MEMORY_MMAP;
      b->index = i;
      b->length = static_cast<std::uint32_t>(buffers_[i].memory.size());
      Fill(buffers_[i], *b);
      return 0;
    }
    case VIDIOC_STREAMON:
      if (buffers_.empty()) return EINVAL;
      streaming_ = true;
      return 0;
    case VIDIOC_STREAMOFF:
      streaming_ = false;
      queue_.clear();
      for (Buffer& b : buffers_) b.queued = false;
      return 0;
    default:
      return ENOTTY;
  }
}

void V4l2Emulator::Fill(Buffer& buf, v4l2_buffer& out) {
  cv::Mat picture =
      o_.picture ? o_.picture(sent_) : cv::Mat(size_, CV_8UC3, cv::Scalar(90, 90, 90));
  if (picture.size() != size_) cv::resize(picture, picture, size_);
  if (format_ == V4L2_PIX_FMT_YUYV) {
    ToYuyv(picture, buf.memory.data(), bytes_per_line_);
    out.bytesused = bytes_per_line_ * static_cast<std::uint32_t>(size_.height);
  } else {
    std::vector<std::uint8_t> jpeg;
    media::EncodeJpegNative(picture, 80, jpeg);
    const std::size_t n = std::min(jpeg.size(), buf.memory.size());
    std::memcpy(buf.memory.data(), jpeg.data(), n);
    out.bytesused = static_cast<std::uint32_t>(n);
  }
  out.sequence = static_cast<std::uint32_t>(sent_++);
  out.flags = V4L2_BUF_FLAG_DONE;
  if (bad_.empty()) return;
  const BadBuffer bad = bad_.front();
  bad_.pop_front();
  switch (bad) {
    case BadBuffer::kErrorFlag:
      out.flags |= V4L2_BUF_FLAG_ERROR;
      break;
    case BadBuffer::kOverlong:
      out.bytesused = out.length + 4096;
      break;
    case BadBuffer::kForeignIndex:
      // The driver's index is wrong: the buffer it took is lost to the queue, as a broken
      // driver would lose it.
      out.index = 77;
      break;
    case BadBuffer::kShort:
      out.bytesused = format_ == V4L2_PIX_FMT_YUYV ? out.bytesused / 2 : 3;
      break;
  }
}

void V4l2Emulator::Unplug() {
  std::lock_guard<std::mutex> l(mu_);
  unplugged_ = true;
  streaming_ = false;
}
void V4l2Emulator::Replug() {
  std::lock_guard<std::mutex> l(mu_);
  unplugged_ = false;
}
void V4l2Emulator::Stall(bool on) {
  std::lock_guard<std::mutex> l(mu_);
  stalled_ = on;
}
void V4l2Emulator::Next(BadBuffer bad) {
  std::lock_guard<std::mutex> l(mu_);
  bad_.push_back(bad);
}
int V4l2Emulator::open_fds() const {
  std::lock_guard<std::mutex> l(mu_);
  return open_fds_;
}
int V4l2Emulator::mapped() const {
  std::lock_guard<std::mutex> l(mu_);
  return static_cast<int>(
      std::count_if(buffers_.begin(), buffers_.end(), [](const Buffer& b) { return b.mapped; }));
}
bool V4l2Emulator::streaming() const {
  std::lock_guard<std::mutex> l(mu_);
  return streaming_;
}
long V4l2Emulator::frames_sent() const {
  std::lock_guard<std::mutex> l(mu_);
  return sent_;
}
std::uint32_t V4l2Emulator::format() const {
  std::lock_guard<std::mutex> l(mu_);
  return format_;
}
cv::Size V4l2Emulator::size() const {
  std::lock_guard<std::mutex> l(mu_);
  return size_;
}

}  // namespace idog::testing
