#include "devices/media/jpeg.hpp"

#include <turbojpeg.h>

#include <algorithm>
#include <climits>

namespace idog::media {
namespace {

std::string TjError(tjhandle h) { return tjGetErrorStr2(h); }

}  // namespace

JpegDecoder::JpegDecoder() : handle_(tjInitDecompress()) {}

JpegDecoder::~JpegDecoder() {
  if (handle_) tjDestroy(static_cast<tjhandle>(handle_));
}

bool JpegDecoder::Decode(const std::uint8_t* data, std::size_t size, cv::Mat& out,
                         std::string* error) {
  auto fail = [&](std::string why) {
    out.release();
    if (error) *error = std::move(why);
    return false;
  };
  auto* h = static_cast<tjhandle>(handle_);
  if (!h) return fail("cannot start the JPEG decoder");
  if (size < 4 || data[0] != 0xFF || data[1] != 0xD8) return fail("not a JPEG picture");
  if (size > static_cast<std::size_t>(ULONG_MAX)) return fail("JPEG picture too large");
  int width = 0, height = 0, subsamp = 0, colorspace = 0;
  if (tjDecompressHeader3(h, data, static_cast<unsigned long>(size), &width, &height, &subsamp,
                          &colorspace) != 0) {
    return fail("bad JPEG header: " + TjError(h));
  }
  if (width <= 0 || height <= 0 || width > kMaxJpegSide || height > kMaxJpegSide) {
    return fail("JPEG picture of " + std::to_string(width) + " x " + std::to_string(height) +
                " pixels (at most " + std::to_string(kMaxJpegSide) + " a side)");
  }
  out.create(height, width, CV_8UC3);
  if (tjDecompress2(h, data, static_cast<unsigned long>(size), out.data, width,
                    static_cast<int>(out.step), height, TJPF_BGR, TJFLAG_LIMITSCANS) != 0 &&
      tjGetErrorCode(h) != TJERR_WARNING) {
    return fail("bad JPEG data: " + TjError(h));
  }
  return true;
}

bool EncodeJpegNative(const cv::Mat& image, int quality, std::vector<std::uint8_t>& out) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 3 && image.channels() != 1))
    return false;
  struct Handle {
    tjhandle h = tjInitCompress();
    ~Handle() {
      if (h) tjDestroy(h);
    }
  };
  thread_local Handle codec;
  if (!codec.h) return false;
  const bool grey = image.channels() == 1;
  const int samp = grey ? TJSAMP_GRAY : TJSAMP_420;
  out.resize(tjBufSize(image.cols, image.rows, samp));
  unsigned char* dst = out.data();
  unsigned long n = out.size();
  if (tjCompress2(codec.h, image.data, image.cols, static_cast<int>(image.step), image.rows,
                  grey ? TJPF_GRAY : TJPF_BGR, &dst, &n, samp, std::clamp(quality, 1, 100),
                  TJFLAG_NOREALLOC) != 0) {
    out.clear();
    return false;
  }
  out.resize(n);
  return true;
}

}  // namespace idog::media
