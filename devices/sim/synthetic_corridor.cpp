#include "devices/sim/synthetic_corridor.hpp"

#include <random>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace idog::devices::sim {
namespace {

cv::Point Px(cv::Point2d p) { return {cvRound(p.x * 16), cvRound(p.y * 16)}; }

void Poly(cv::Mat& img, std::vector<cv::Point2d> pts, cv::Scalar color) {
  std::vector<cv::Point> p;
  for (auto& q : pts) p.push_back(Px(q));
  cv::fillConvexPoly(img, p, color, cv::LINE_AA, 4);
}

void Line(cv::Mat& img, cv::Point2d a, cv::Point2d b, cv::Scalar color, int thickness) {
  cv::line(img, Px(a), Px(b), color, thickness, cv::LINE_AA, 4);
}

cv::Point2d Lerp(cv::Point2d a, cv::Point2d b, double t) { return a + (b - a) * t; }

}  // namespace

cv::Mat DrawSyntheticCorridor(const SyntheticCorridorOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double w = o.size.width, h = o.size.height;
  cv::Mat img(o.size, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Point2d vp = o.vp;
  // The near frame lies outside the image so the walls run off its edges.
  const cv::Point2d near_tl(-0.3 * w, -0.3 * h), near_tr(1.3 * w, -0.3 * h),
      near_br(1.3 * w, 1.3 * h), near_bl(-0.3 * w, 1.3 * h);
  auto far = [&](cv::Point2d p) { return vp + (p - vp) * o.far_fraction; };
  const cv::Point2d far_tl = far(near_tl), far_tr = far(near_tr), far_br = far(near_br),
                    far_bl = far(near_bl);
  auto shade = [&](double base) {
    const double v = base + 20.0 * (u(rng) - 0.5);
    return cv::Scalar(v * 0.95, v, v * 1.05);
  };
  Poly(img, {far_tl, far_tr, near_tr, near_tl}, shade(205));  // Ceiling.
  Poly(img, {far_bl, far_br, near_br, near_bl}, shade(95));   // Floor.
  Poly(img, {far_tl, far_bl, near_bl, near_tl}, shade(160));  // Left wall.
  Poly(img, {far_tr, far_br, near_br, near_tr}, shade(145));  // Right wall.
  Poly(img, {far_tl, far_tr, far_br, far_bl}, shade(120));    // End wall.

  // Floor tile seams and baseboards, all aimed at the VP.
  for (int i = 1; i < o.floor_tiles; ++i) {
    const double t = static_cast<double>(i) / o.floor_tiles;
    Line(img, Lerp(far_bl, far_br, t), Lerp(near_bl, near_br, t), cv::Scalar(60, 60, 60), 1);
  }
  const double base = 0.93;  // Baseboard height as a fraction from ceiling to floor.
  Line(img, Lerp(far_tl, far_bl, base), Lerp(near_tl, near_bl, base), cv::Scalar(70, 70, 80), 3);
  Line(img, Lerp(far_tr, far_br, base), Lerp(near_tr, near_br, base), cv::Scalar(70, 70, 80), 3);

  // Doors: a darker panel between two depths on each wall, its top edge aimed at the VP.
  for (int side = 0; side < 2; ++side) {
    const cv::Point2d ft = side ? far_tr : far_tl, fb = side ? far_br : far_bl;
    const cv::Point2d nt = side ? near_tr : near_tl, nb = side ? near_br : near_bl;
    for (int d = 0; d < o.doors_per_wall; ++d) {
      const double s0 = 0.15 + 0.25 * d + 0.05 * u(rng), s1 = s0 + 0.08;
      const double top = 0.35;
      const cv::Point2d a0 = Lerp(Lerp(ft, fb, top), Lerp(nt, nb, top), s0);
      const cv::Point2d a1 = Lerp(Lerp(ft, fb, top), Lerp(nt, nb, top), s1);
      const cv::Point2d b0 = Lerp(Lerp(ft, fb, base), Lerp(nt, nb, base), s0);
      const cv::Point2d b1 = Lerp(Lerp(ft, fb, base), Lerp(nt, nb, base), s1);
      Poly(img, {a0, a1, b1, b0}, shade(80));
      Line(img, a0, a1, cv::Scalar(40, 40, 40), 2);
    }
  }
  // Clutter: segments in random places and directions.
  for (int i = 0; i < o.clutter_lines; ++i) {
    // Drawn one at a time: a constructor's arguments are evaluated in an unspecified order,
    // g++ and clang drew these two the other way round, and one seed made two images (the
    // sanitizer build's clang saw another corridor than the release build's g++). The order
    // g++ drew them in is kept.
    const double ay = u(rng), ax = u(rng);
    const cv::Point2d a(ax * w, ay * h);
    const double ang = u(rng) * CV_PI, len = 40 + 120 * u(rng);
    const cv::Point2d b = a + cv::Point2d(std::cos(ang), std::sin(ang)) * len;
    const double v = u(rng) < 0.5 ? 30 : 235;
    Line(img, a, b, cv::Scalar(v, v, v), 2);
  }
  if (o.blur_sigma > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), o.blur_sigma);
  if (o.noise_sigma > 0) {
    cv::Mat noise(img.size(), CV_16SC3);
    cv::RNG noise_rng(o.seed * 2654435761u + 1);
    noise_rng.fill(noise, cv::RNG::NORMAL, 0, o.noise_sigma);
    cv::Mat tmp;
    img.convertTo(tmp, CV_16SC3);
    tmp += noise;
    tmp.convertTo(img, CV_8UC3);
  }
  return img;
}

}  // namespace idog::devices::sim
