#include "devices/media/media.hpp"

#include <dlfcn.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <system_error>

#include <opencv2/videoio.hpp>  // The CAP_PROP_ constants only: the plugin captures.

#include "devices/media/jpeg.hpp"

namespace idog::media {
namespace {

namespace fs = std::filesystem;

struct LoadResult {
  const Api* api = nullptr;
  std::string error;
};

std::atomic<bool> g_loaded{false};

// Where to look, in order (media.hpp).
std::vector<std::string> Candidates() {
  std::vector<std::string> out;
  if (const char* env = std::getenv("IDOG_MEDIA_PLUGIN"); env && *env) out.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    out.push_back((exe.parent_path() / "libidog_media.so").string());
#ifdef IDOG_MEDIA_INSTALL_RELPATH
    out.push_back((exe.parent_path() / IDOG_MEDIA_INSTALL_RELPATH).lexically_normal().string());
#endif
  }
#ifdef IDOG_MEDIA_BUILD_PATH
  out.emplace_back(IDOG_MEDIA_BUILD_PATH);
#endif
  return out;
}

LoadResult LoadOnce() {
  LoadResult l;
  std::string tried;
  for (const std::string& path : Candidates()) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      tried += (tried.empty() ? "" : ", ") + path;
      continue;
    }
    // Never closed: OpenCV's modules keep thread-local state and handlers.
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* e = dlerror();
      l.error = "cannot load the media plugin " + path + ": " + (e ? e : "unknown error");
      return l;
    }
    using Entry = const Api* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, "idog_media_api"));
    const Api* api = entry ? entry() : nullptr;
    if (!api || api->abi != kAbi) {
      l.error = "the media plugin " + path + " is from another build of idog";
      return l;
    }
    l.api = api;
    g_loaded.store(true);
    return l;
  }
  l.error =
      "the media plugin libidog_media.so (images, video, the camera) is not installed; "
      "looked at " +
      tried;
  return l;
}

}  // namespace

const Api* Load(std::string* error) {
  static const LoadResult loaded = LoadOnce();
  if (!loaded.api && error) *error = loaded.error;
  return loaded.api;
}

bool Loaded() { return g_loaded.load(); }

double CaptureProperty(int property, int width, int height, double fps, long frame_count,
                       long position) {
  switch (property) {
    case cv::CAP_PROP_FRAME_WIDTH:
      return width;
    case cv::CAP_PROP_FRAME_HEIGHT:
      return height;
    case cv::CAP_PROP_FPS:
      return fps;
    case cv::CAP_PROP_FRAME_COUNT:
      return static_cast<double>(frame_count);
    case cv::CAP_PROP_POS_FRAMES:
      return static_cast<double>(position);
    default:
      return 0;
  }
}

cv::Mat ReadImage(const std::string& path, int flags, std::string* error) {
  const Api* api = Load(error);
  return api ? api->read_image(path, flags) : cv::Mat();
}

bool WriteImage(const std::string& path, const cv::Mat& image, std::string* error) {
  const Api* api = Load(error);
  return api && api->write_image(path, image);
}

bool EncodeJpeg(const cv::Mat& image, int quality, std::vector<std::uint8_t>& out) {
  return EncodeJpegNative(image, quality, out);  // TurboJPEG (jpeg.hpp): no plugin.
}

std::unique_ptr<Capture> OpenCapture(const std::string& source, int backend, std::string* error) {
  const Api* api = Load(error);
  return api ? api->open_capture(source, backend) : nullptr;
}

}  // namespace idog::media
