#include "app/commands/vp_command.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <ostream>
#include <system_error>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>  // The IMREAD_ flags only: the media plugin reads.

#include "devices/media/media.hpp"
#include "nav_core/vision/vanishing_point.hpp"
#include "nav_core/vision/vp_overlay.hpp"

namespace idog::app {
namespace {

namespace fs = std::filesystem;

nav::StageClock SteadyClock() {
  return [] { return std::chrono::steady_clock::now().time_since_epoch(); };
}

// Reads an image as stored (keeping 16-bit depth and alpha, which the estimator handles), or
// says in words why it cannot.
cv::Mat ReadImage(const std::string& path, std::string* error) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) {
    *error = "no such file";
    return {};
  }
  if (fs::is_directory(st)) {
    *error = "is a folder, not an image";
    return {};
  }
  const auto size = fs::file_size(path, ec);
  if (!ec && size == 0) {
    *error = "the file is empty";
    return {};
  }
  std::string why;
  cv::Mat image = media::ReadImage(path, cv::IMREAD_UNCHANGED, &why);
  if (!why.empty()) {
    *error = why;
    return {};
  }
  if (image.empty()) {
    *error = "not a readable image (corrupt, truncated or an unknown format)";
  }
  return image;
}

nlohmann::json Point(const std::optional<cv::Point2d>& p) {
  if (!p) return nullptr;
  auto r = [](double v) { return std::round(v * 100.0) / 100.0; };
  return nlohmann::json::array({r(p->x), r(p->y)});
}

nlohmann::json ReportJson(const std::string& path, const nav::VpReport& r) {
  nlohmann::json j;
  j["image"] = path;
  j["found"] = r.found;
  j["vp"] = Point(r.vp_least_squares);
  j["vp_frame"] = Point(r.vp_frame);
  j["vp_buffered"] = Point(r.vp_buffered);
  j["deviation"] = r.deviation ? nlohmann::json(*r.deviation) : nlohmann::json(nullptr);
  j["lines"] = r.lines_kept;
  j["lines_detected"] = r.lines_detected;
  j["inliers"] = r.inliers;
  j["confidence"] = std::round(r.confidence * 1000.0) / 1000.0;
  j["iterations"] = r.iterations;
  j["time_ms"] = std::round(r.times.total_ms * 1000.0) / 1000.0;
  j["times_ms"] = {{"preprocess", r.times.preprocess_ms}, {"edges", r.times.edges_ms},
                   {"lines", r.times.lines_ms},           {"filter", r.times.filter_ms},
                   {"consensus", r.times.consensus_ms},   {"refine", r.times.refine_ms}};
  j["width"] = r.image_size.width;
  j["height"] = r.image_size.height;
  if (!r.found) j["reason"] = r.reason;
  return j;
}

std::string Text(const std::string& path, const nav::VpReport& r) {
  char buf[512];
  if (r.found) {
    std::snprintf(buf, sizeof buf,
                  "%s: vanishing point at (%.1f, %.1f), deviation %d (128 = straight ahead); "
                  "%d of %d lines agree, confidence %.2f; %.1f ms",
                  path.c_str(), r.vp_least_squares->x, r.vp_least_squares->y,
                  r.deviation.value_or(-1), r.inliers, r.lines_kept, r.confidence,
                  r.times.total_ms);
  } else {
    std::snprintf(buf, sizeof buf, "%s: no vanishing point: %s; %.1f ms", path.c_str(),
                  r.reason.c_str(), r.times.total_ms);
  }
  return buf;
}

}  // namespace

int RunVpCommand(const VpCommandArgs& args, std::ostream& out, std::ostream& err) {
  if (const Status s = args.options.Validate(); !s.ok()) {
    err << "idog vp: " << s.message() << "\n";
    return kExitUsage;
  }
  if (args.overlay_dir) {
    std::error_code ec;
    fs::create_directories(*args.overlay_dir, ec);
    if (ec || !fs::is_directory(*args.overlay_dir)) {
      err << "idog vp: cannot create the overlay folder '" << *args.overlay_dir
          << "': " << (ec ? ec.message() : "not a folder") << "\n";
      return kExitUsage;
    }
  }
  nav::VanishingPointEstimator estimator(args.options);
  const nav::StageClock clock = SteadyClock();
  std::map<std::string, int> overlay_names;
  int status = kExitOk;
  for (const std::string& path : args.images) {
    std::string error;
    const cv::Mat image = ReadImage(path, &error);
    if (image.empty()) {
      status = kExitUnreadable;
      if (args.json) {
        out << nlohmann::json{{"image", path}, {"found", false}, {"vp", nullptr}, {"error", error}}
                   .dump()
            << "\n";
      } else {
        err << "idog vp: " << path << ": " << error << "\n";
      }
      continue;
    }
    if (!args.sequence) estimator.Reset();
    nav::VpReport r = estimator.Estimate(image, clock, args.overlay_dir.has_value());
    nlohmann::json j = ReportJson(path, r);
    if (args.overlay_dir) {
      std::string stem = fs::path(path).stem().string();
      const int n = ++overlay_names[stem];
      if (n > 1) stem += "-" + std::to_string(n);
      const std::string file = (fs::path(*args.overlay_dir) / (stem + ".vp.png")).string();
      if (media::WriteImage(file, nav::DrawVpOverlay(image, r))) {
        j["overlay"] = file;
      } else {
        err << "idog vp: could not write the overlay " << file << "\n";
        status = kExitUsage;
      }
    }
    if (args.json) {
      out << j.dump() << "\n";
    } else {
      out << Text(path, r) << "\n";
      if (j.contains("overlay")) out << "  overlay: " << j["overlay"].get<std::string>() << "\n";
    }
  }
  out.flush();
  return status;
}

}  // namespace idog::app
