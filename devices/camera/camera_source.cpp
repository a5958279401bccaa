#include "devices/camera/camera_source.hpp"

#include <algorithm>
#include <filesystem>
#include <regex>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>  // The IMREAD_ flags only: the plugin reads.
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>  // The CAP_ constants only: the plugin captures.

#include "devices/camera/mjpeg_avi.hpp"

namespace idog::devices::camera {
namespace {

namespace fs = std::filesystem;

std::chrono::nanoseconds Now() { return std::chrono::steady_clock::now().time_since_epoch(); }

bool HasGlob(const std::string& s) {
  return s.find('*') != std::string::npos || s.find('?') != std::string::npos;
}

// Files matching a simple glob (wildcards in the file name only), sorted by name.
std::vector<std::string> Glob(const std::string& pattern) {
  const fs::path p(pattern);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::string re;
  for (char c : p.filename().string()) {
    if (c == '*')
      re += ".*";
    else if (c == '?')
      re += '.';
    else if (std::string("\\^$.|+()[]{}").find(c) != std::string::npos)
      re += std::string("\\") + c;
    else
      re += c;
  }
  const std::regex rx(re);
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_regular_file() && std::regex_match(e.path().filename().string(), rx))
      out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

cv::Mat ToBgr(const cv::Mat& m) {
  if (m.empty() || (m.type() == CV_8UC3)) return m;
  cv::Mat d8 = m, out;
  if (m.depth() == CV_16U) m.convertTo(d8, CV_8U, 1.0 / 257.0);
  if (d8.channels() == 1)
    cv::cvtColor(d8, out, cv::COLOR_GRAY2BGR);
  else if (d8.channels() == 4)
    cv::cvtColor(d8, out, cv::COLOR_BGRA2BGR);
  else
    out = d8;
  return out;
}

}  // namespace

CameraOptions ConfiguredCamera(std::string source, int width, int height, double fps) {
  CameraOptions o;
  o.source = std::move(source);
  o.width = width;
  o.height = height;
  o.fps = fps;
  o.loop = true;
  return o;
}

const char* ToString(SourceKind kind) {
  switch (kind) {
    case SourceKind::kDevice:
      return "camera device";
    case SourceKind::kVideoFile:
      return "video file";
    case SourceKind::kImageSequence:
      return "image sequence";
  }
  return "?";
}

SourceKind ClassifySource(const std::string& s) {
  if (s.rfind("/dev/", 0) == 0) return SourceKind::kDevice;
  if (HasGlob(s) || s.find('%') != std::string::npos) return SourceKind::kImageSequence;
  return SourceKind::kVideoFile;
}

Status CameraSource::Open() {
  Close();
  kind_ = ClassifySource(options_.source);
  index_ = 0;
  next_file_ = 0;
  if (kind_ == SourceKind::kImageSequence && HasGlob(options_.source)) {
    files_ = Glob(options_.source);
    if (files_.empty()) return Status::Error("no images match " + options_.source);
    std::string why;
    const cv::Mat first = media::ReadImage(files_[0], cv::IMREAD_UNCHANGED, &why);
    if (!why.empty()) return Status::Error(why);
    if (first.empty()) return Status::Error("cannot read the image " + files_[0]);
    size_ = first.size();
    fps_ = options_.fps;
    open_ = true;
    return Status::Ok();
  }
  return OpenCapture();
}

std::string CameraSource::backend() const { return capture_ ? capture_->Backend() : ""; }

Status CameraSource::OpenCapture() {
  last_reopen_ = std::chrono::steady_clock::now();
  std::string why;
  if (kind_ == SourceKind::kDevice) {
    if (!options_.v4l2_io && !fs::exists(options_.source)) {
      return Status::Error("no camera at " + options_.source + " (is it plugged in?)");
    }
    V4l2Options v;
    v.width = options_.width;
    v.height = options_.height;
    v.fps = options_.fps;
    v.timeout = options_.device_timeout;
    bool unsupported = false;
    if (auto cam = V4l2Camera::Open(options_.source, v, options_.v4l2_io, &why, &unsupported)) {
      capture_ = std::move(cam);
    } else if (!unsupported) {
      return Status::Error(why);
    } else {
      // Neither YUYV nor Motion-JPEG: OpenCV's V4L2 backend converts more.
      const std::string native_why = why;
      capture_ = media::OpenCapture(options_.source, cv::CAP_V4L2, &why);
      if (!capture_) why = native_why + "; " + why;
      if (capture_ && capture_->IsOpened()) {
        capture_->Set(cv::CAP_PROP_FRAME_WIDTH, options_.width);
        capture_->Set(cv::CAP_PROP_FRAME_HEIGHT, options_.height);
        capture_->Set(cv::CAP_PROP_FPS, options_.fps);
      }
    }
  } else if (kind_ == SourceKind::kImageSequence) {
    capture_ = media::OpenCapture(options_.source, cv::CAP_IMAGES, &why);
  } else {
    if (!fs::exists(options_.source))
      return Status::Error("no such video file: " + options_.source);
    // iDog's own recordings, Motion-JPEG AVI, are read here, without the media plugin
    // (mjpeg_avi.hpp). Anything else goes to a named backend of the plugin: OpenCV's "any"
    // tries them all, libgphoto2's USB camera probe among them, on every open and every retry
    // (issue 15). FFmpeg reads every common file; OpenCV's own MJPEG reader is there for an AVI
    // where FFmpeg is missing.
    std::string native_why;
    if (auto avi = MjpegAviReader::Open(options_.source, &native_why)) {
      capture_ = std::move(avi);
    } else {
      capture_ = media::OpenCapture(options_.source, cv::CAP_FFMPEG, &why);
      if (!capture_ && !why.empty()) why = native_why + "; " + why;
    }
    if (capture_ && !capture_->IsOpened()) {
      capture_ = media::OpenCapture(options_.source, cv::CAP_OPENCV_MJPEG, &why);
    }
  }
  if (!capture_) return Status::Error(why);
  if (!capture_->IsOpened()) {
    capture_.reset();
    return Status::Error(std::string("cannot open the ") + ToString(kind_) + " " + options_.source);
  }
  size_ = cv::Size(static_cast<int>(capture_->Get(cv::CAP_PROP_FRAME_WIDTH)),
                   static_cast<int>(capture_->Get(cv::CAP_PROP_FRAME_HEIGHT)));
  fps_ = capture_->Get(cv::CAP_PROP_FPS);
  if (!(fps_ > 0)) fps_ = options_.fps;
  open_ = true;
  return Status::Ok();
}

ReadResult CameraSource::Read() {
  ReadResult r;
  if (!open_) {
    // A device that failed: try again, but not more often than reopen_interval.
    if (kind_ == SourceKind::kDevice &&
        std::chrono::steady_clock::now() - last_reopen_ >= options_.reopen_interval) {
      const Status s = OpenCapture();
      if (!s.ok()) {
        r.error = s.message();
        return r;
      }
    } else {
      r.error = std::string("the ") + ToString(kind_) + " is not open";
      return r;
    }
  }
  cv::Mat image;
  if (!files_.empty()) {
    if (next_file_ >= files_.size()) {
      if (!options_.loop) {
        r.error = "end of the image sequence";
        r.end_of_stream = true;
        return r;
      }
      next_file_ = 0;
    }
    const std::string& f = files_[next_file_++];
    image = media::ReadImage(f, cv::IMREAD_UNCHANGED);
    if (image.empty()) {
      r.error = "cannot read the image " + f;
      return r;
    }
  } else if (!capture_ || !capture_->Read(image) || image.empty()) {
    if (capture_ && kind_ != SourceKind::kDevice && options_.loop && index_ > 0) {
      capture_->Set(cv::CAP_PROP_POS_FRAMES, 0);
      if (!capture_->Read(image) || image.empty()) {
        // Image sequences opened by pattern do not seek: reopen them.
        capture_.reset();
        if (OpenCapture().ok()) capture_->Read(image);
      }
    }
    if (image.empty()) {
      if (kind_ == SourceKind::kDevice) {
        const auto* v4l2 = dynamic_cast<const V4l2Camera*>(capture_.get());
        const std::string why = v4l2 ? v4l2->last_error() : "";
        capture_.reset();
        open_ = false;
        r.error = "the camera at " + options_.source + " stopped delivering frames" +
                  (why.empty() ? "" : " (" + why + ")");
      } else {
        r.error = std::string("end of the ") + ToString(kind_);
        r.end_of_stream = true;
      }
      return r;
    }
  }
  if (options_.pace && kind_ != SourceKind::kDevice && options_.fps > 0) {
    // A file holds no time of its own: deliver it at the camera's rate.
    const auto now = std::chrono::steady_clock::now();
    if (next_frame_ > now) std::this_thread::sleep_until(next_frame_);
    next_frame_ = std::max(now, next_frame_) +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(1.0 / options_.fps));
  }
  CameraFrame f;
  f.image = ToBgr(image);
  f.stamp = Now();
  f.index = index_++;
  r.frame = std::move(f);
  return r;
}

void CameraSource::Close() {
  capture_.reset();
  files_.clear();
  open_ = false;
}

StallMonitor::Change StallMonitor::Frame(std::chrono::nanoseconds now) {
  last_ = now;
  if (stalled_) {
    stalled_ = false;
    return Change::kRecovered;
  }
  return Change::kNone;
}

StallMonitor::Change StallMonitor::Check(std::chrono::nanoseconds now) {
  if (!last_) last_ = now;  // The clock starts at the first check.
  if (!stalled_ && now - *last_ >= timeout_) {
    stalled_ = true;
    return Change::kStalled;
  }
  return Change::kNone;
}

bool IsBlack(const cv::Mat& image, double threshold) {
  if (image.empty()) return true;
  const cv::Scalar m = cv::mean(image);
  double sum = 0;
  for (int c = 0; c < image.channels(); ++c) sum += m[c];
  return sum / image.channels() < threshold;
}

}  // namespace idog::devices::camera
