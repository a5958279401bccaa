// libidog_media.so: OpenCV's imgcodecs and videoio behind media.hpp's table, loaded with dlopen
// by media.cpp on first use. Exports one symbol, idog_media_api.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "devices/media/media.hpp"

namespace idog::media {
namespace {

class CvCapture final : public Capture {
 public:
  CvCapture(const std::string& source, int backend) {
    try {
      capture_.open(source, backend);
    } catch (const cv::Exception&) {
      capture_.release();
    }
  }
  bool IsOpened() const override { return capture_.isOpened(); }
  bool Read(cv::Mat& image) override {
    try {
      return capture_.read(image);
    } catch (const cv::Exception&) {
      image.release();
      return false;
    }
  }
  bool Set(int property, double value) override {
    try {
      return capture_.set(property, value);
    } catch (const cv::Exception&) {
      return false;
    }
  }
  double Get(int property) const override {
    try {
      return capture_.get(property);
    } catch (const cv::Exception&) {
      return 0;
    }
  }
  std::string Backend() const override {
    if (!capture_.isOpened()) return "";
    try {
      return capture_.getBackendName();
    } catch (const cv::Exception&) {
      return "";
    }
  }
  void Release() override { capture_.release(); }

 private:
  cv::VideoCapture capture_;
};

cv::Mat ReadImageImpl(const std::string& path, int flags) {
  try {
    return cv::imread(path, flags);
  } catch (const cv::Exception&) {
    return {};
  }
}

bool WriteImageImpl(const std::string& path, const cv::Mat& image) {
  try {
    return cv::imwrite(path, image);
  } catch (const cv::Exception&) {
    return false;
  }
}

std::unique_ptr<Capture> OpenCaptureImpl(const std::string& source, int backend) {
  return std::make_unique<CvCapture>(source, backend);
}

}  // namespace
}  // namespace idog::media

extern "C" __attribute__((visibility("default"))) const idog::media::Api* idog_media_api() {
  static const idog::media::Api api{idog::media::kAbi, idog::media::ReadImageImpl,
                                    idog::media::WriteImageImpl, idog::media::OpenCaptureImpl};
  return &api;
}
