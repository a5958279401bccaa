// JPEG frames without OpenCV's imgcodecs (issue 14): libjpeg-turbo's TurboJPEG API decodes a
// camera's or a video file's Motion-JPEG frames and encodes the live view's pictures, so that
// neither loads the media plugin and the ~240 libraries behind it (media.hpp).
//
// The bytes come from a device or a file: hostile until checked. The header is read first and
// the picture's size bounded before anything is allocated; a progressive picture's scans are
// limited (TJFLAG_LIMITSCANS), so a small file cannot cost minutes. One codec per thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace idog::media {

// The largest picture decoded, each side, in pixels (a 4K camera's frame is 3840 x 2160).
inline constexpr int kMaxJpegSide = 4096;

class JpegDecoder {
 public:
  JpegDecoder();
  ~JpegDecoder();
  JpegDecoder(const JpegDecoder&) = delete;
  JpegDecoder& operator=(const JpegDecoder&) = delete;

  // Decodes into `out` as 8-bit BGR (reusing its buffer when the size is the same). False, with
  // `error` saying why, for bytes that are not a JPEG picture, a picture larger than
  // kMaxJpegSide, or one too damaged to decode; `out` is then left empty. A picture that decodes
  // with a warning (a few bytes missing at the end) is kept, as cv::imdecode keeps it.
  bool Decode(const std::uint8_t* data, std::size_t size, cv::Mat& out, std::string* error);

 private:
  void* handle_;  // tjhandle.
};

// Encodes an 8-bit BGR or grey image at `quality` (1 to 100); false on an empty or other image.
bool EncodeJpegNative(const cv::Mat& image, int quality, std::vector<std::uint8_t>& out);

}  // namespace idog::media
