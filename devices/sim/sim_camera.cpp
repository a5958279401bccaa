#include "devices/sim/sim_camera.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace idog::devices::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kCameraRangeM = 40.0;  // Metres; a 0.5 m box there is 8 pixels wide.

// A repeatable hash of integers to [0, 1), for textures that stay put as the camera moves.
double Hash(std::int64_t a, std::int64_t b, std::uint64_t seed) {
  std::uint64_t h = seed * 0x9E3779B97F4A7C15ull ^
                    static_cast<std::uint64_t>(a) * 0xBF58476D1CE4E5B9ull ^
                    static_cast<std::uint64_t>(b) * 0x94D049BB133111EBull;
  h ^= h >> 31;
  h *= 0xD6E8FEB86659FD93ull;
  h ^= h >> 32;
  return static_cast<double>(h & 0xFFFFFF) / static_cast<double>(0x1000000);
}

// Distance of v from the nearest multiple of `period`.
double FromGrid(double v, double period) {
  const double m = v - period * std::floor(v / period);
  return std::min(m, period - m);
}

struct Hit {
  double t = 1e9;
  int shade = 0;
};

}  // namespace

double CameraModel::FocalPx() const { return width / 2.0 / std::tan(hfov_deg * kPi / 360.0); }

SimCamera::SimCamera(const CameraModel& model) : model_(model) {
  rays_.create(model.height, model.width, CV_32FC3);
  const double f = model.FocalPx(), cx = model.width / 2.0, cy = model.height / 2.0;
  const double th = model.tilt_deg * kPi / 180.0, c = std::cos(th), s = std::sin(th);
  for (int v = 0; v < model.height; ++v) {
    for (int u = 0; u < model.width; ++u) {
      // Camera frame: x right, y down, z forward -> robot frame (forward, left, up), then the
      // pitch: a forward ray of a camera tilted down points down.
      const double fwd = 1.0, left = -(u + 0.5 - cx) / f, up = -(v + 0.5 - cy) / f;
      rays_.at<cv::Vec3f>(v, u) =
          cv::Vec3f(static_cast<float>(fwd * c + up * s), static_cast<float>(left),
                    static_cast<float>(-fwd * s + up * c));
    }
  }
}

cv::Mat SimCamera::Render(const World& w, const RobotPose& pose, double t_s,
                          std::uint64_t frame_index) const {
  const int rows = model_.height, cols = model_.width;
  cv::Mat gray(rows, cols, CV_8UC1);
  const double cy = std::cos(pose.yaw_rad), sy = std::sin(pose.yaw_rad);
  const double ox = pose.x_m + model_.forward_m * cy, oy = pose.y_m + model_.forward_m * sy;
  const double oz = model_.height_m;
  const bool corridor = w.kind == WorldKind::kCorridor;
  const double half = w.width_m / 2, side = w.SideWallY();
  const double facade_h = 9.0;
  // Beyond kCameraRange an obstacle covers less than a few pixels: left out, as are those
  // wholly behind the camera.
  const std::vector<VisibleObstacle> near =
      w.ObstaclesNear({ox, oy}, kCameraRangeM, t_s, cv::Point2d(cy, sy));
  const std::uint64_t seed = w.texture_seed;

  for (int v = 0; v < rows; ++v) {
    const cv::Vec3f* ray = rays_.ptr<cv::Vec3f>(v);
    std::uint8_t* out = gray.ptr<std::uint8_t>(v);
    for (int u = 0; u < cols; ++u) {
      const double dx = ray[u][0] * cy - ray[u][1] * sy;
      const double dy = ray[u][0] * sy + ray[u][1] * cy;
      const double dz = ray[u][2];
      Hit hit;
      hit.shade = corridor ? 30 : 205;  // Beyond everything: darkness indoors, sky outdoors.
      auto at = [&](double t) { return cv::Point3d(ox + dx * t, oy + dy * t, oz + dz * t); };
      // Floor / ground.
      if (dz < 0) {
        const double t = -oz / dz;
        if (t < hit.t) {
          const cv::Point3d p = at(t);
          double s;
          if (corridor || std::abs(p.y) <= half) {
            // Tiles (0.6 m) or slabs (1.5 m) with seams, each a slightly different shade.
            const double period = corridor ? 0.6 : 1.5;
            const auto ix = static_cast<std::int64_t>(std::floor(p.x / period));
            const auto iy = static_cast<std::int64_t>(std::floor(p.y / period));
            s = (corridor ? 120 : 165) + 18 * (Hash(ix, iy, seed) - 0.5);
            if (FromGrid(p.x, period) < 0.012 || FromGrid(p.y, period) < 0.012) s -= 35;
            if (!corridor && std::abs(std::abs(p.y) - half) < 0.06) s = 215;  // Curb.
          } else {
            // Grass beside the sidewalk: dark, mottled.
            s = 75 + 30 * (Hash(static_cast<std::int64_t>(std::floor(p.x * 6)),
                                static_cast<std::int64_t>(std::floor(p.y * 6)), seed + 7) -
                           0.5);
          }
          hit = {t, static_cast<int>(s)};
        }
      }
      // Ceiling with light panels.
      if (corridor && dz > 0) {
        const double t = (w.wall_height_m - oz) / dz;
        if (t < hit.t) {
          const cv::Point3d p = at(t);
          const bool panel = FromGrid(p.x - 1.5, 3.0) < 0.3 && std::abs(p.y) < 0.3;
          hit = {t, panel ? 250 : 200};
        }
      }
      // Side walls (corridor) or facades (sidewalk).
      if (std::abs(dy) > 1e-9) {
        const double wall_y = dy > 0 ? side : -side;
        const double t = (wall_y - oy) / dy;
        if (t > 0 && t < hit.t) {
          const cv::Point3d p = at(t);
          const double top = corridor ? w.wall_height_m : facade_h;
          if (p.z >= 0 && p.z <= top) {
            double s = corridor ? 165 : 140;
            if (corridor) {
              if (p.z < 0.12) s = 70;  // Baseboard.
              for (const Door& d : w.doors) {
                if (d.left != (dy > 0) || p.x < d.x_m - 0.06 || p.x > d.x_m + d.width_m + 0.06 ||
                    p.z > 2.06)
                  continue;
                const bool frame = p.x < d.x_m || p.x > d.x_m + d.width_m || p.z > 2.0;
                s = frame ? 60 : 105;
              }
            } else {
              // Windows in rows and columns.
              const bool window = FromGrid(p.z - 0.5, 2.5) > 0.5 && FromGrid(p.x, 3.0) > 0.6;
              s = window ? 70
                         : 150 + 10 * (Hash(static_cast<std::int64_t>(p.x / 3), 0, seed) - 0.5);
            }
            hit = {t, static_cast<int>(s)};
          }
        }
      }
      // End walls (corridor).
      if (corridor && std::abs(dx) > 1e-9) {
        const double t = ((dx > 0 ? w.length_m : -2.0) - ox) / dx;
        if (t > 0 && t < hit.t) {
          const cv::Point3d p = at(t);
          if (p.z >= 0 && p.z <= w.wall_height_m) hit = {t, 135};
        }
      }
      // Obstacles.
      for (const VisibleObstacle& vis : near) {
        const Obstacle& o = *vis.obstacle;
        const cv::Point2d c = vis.centre_m;
        const std::optional<double> entry = o.RayEntry(c, {ox, oy}, {dx, dy});
        const double t = entry.value_or(-1);
        bool edge = false;
        if (entry && o.shape == Obstacle::Shape::kBox) {
          // Box edges (vertical corners and the top) are drawn darker, as edges catch the eye.
          const cv::Point3d p = at(t);
          const double lx = c.x - o.size_m.x / 2, ly = c.y - o.size_m.y / 2;
          const double hx = c.x + o.size_m.x / 2, hy = c.y + o.size_m.y / 2;
          edge = std::min(std::abs(p.x - lx) + std::abs(p.y - ly),
                          std::abs(p.x - hx) + std::abs(p.y - hy)) < 0.03 ||
                 std::abs(p.z - o.height_m) < 0.02;
        }
        if (t > 0 && t < hit.t) {
          const double z = oz + dz * t;
          if (z >= 0 && z <= o.height_m) hit = {t, edge ? o.shade - 30 : o.shade};
        }
      }
      // Light falls off with distance indoors; the lighting factor scales everything.
      double s = hit.shade * w.lighting;
      if (corridor) s *= 1.0 / (1.0 + 0.015 * std::min(hit.t, 60.0));
      out[u] = cv::saturate_cast<std::uint8_t>(s);
    }
  }
  if (model_.blur_sigma > 0) cv::GaussianBlur(gray, gray, cv::Size(0, 0), model_.blur_sigma);
  if (model_.noise_sigma > 0) {
    cv::Mat noise(gray.size(), CV_16SC1), wide;
    cv::RNG rng(0x1D06 + frame_index * 7919 + seed);
    rng.fill(noise, cv::RNG::NORMAL, 0, model_.noise_sigma);
    gray.convertTo(wide, CV_16SC1);
    wide += noise;
    wide.convertTo(gray, CV_8UC1);
  }
  cv::Mat bgr;
  cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

}  // namespace idog::devices::sim
