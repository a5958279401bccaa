// A video file played as the camera (devices/camera/mjpeg_avi) and the JPEG frames in it
// (devices/media/jpeg): a recording copied from anywhere. The bytes are written to a memory
// file and opened as a path, as the camera opens one; every frame is read, then read again
// from the start, as a looping camera does. The same bytes are also decoded as one JPEG.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include <opencv2/videoio.hpp>

#include "devices/camera/mjpeg_avi.hpp"
#include "devices/media/jpeg.hpp"

using idog::devices::camera::MjpegAviReader;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static idog::media::JpegDecoder jpeg;
  cv::Mat picture;
  (void)jpeg.Decode(data, size, picture, nullptr);

  const int fd = memfd_create("fuzz_avi", MFD_CLOEXEC);
  if (fd < 0) return 0;
  for (std::size_t done = 0; done < size;) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  std::string why;
  if (auto r = MjpegAviReader::Open("/proc/self/fd/" + std::to_string(fd), &why)) {
    for (int pass = 0; pass < 2; ++pass) {
      cv::Mat frame;
      for (int i = 0; i < 1000 && r->Read(frame); ++i) {
        if (frame.empty() || frame.type() != CV_8UC3) __builtin_trap();
      }
      (void)r->Get(cv::CAP_PROP_FPS);
      (void)r->Set(cv::CAP_PROP_POS_FRAMES, 0);
    }
  }
  ::close(fd);
  return 0;
}
