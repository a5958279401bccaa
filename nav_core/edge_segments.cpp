#include "nav_core/edge_segments.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <opencv2/imgproc.hpp>

namespace idog::nav {
namespace {
constexpr double kPi = 3.14159265358979323846;

// Running sums of a region's pixel coordinates, for an O(1) line fit while it grows.
struct Moments {
  double x = 0, y = 0, xx = 0, yy = 0, xy = 0;
  void Add(cv::Point p) {
    x += p.x;
    y += p.y;
    xx += double(p.x) * p.x;
    yy += double(p.y) * p.y;
    xy += double(p.x) * p.y;
  }
};
}  // namespace

EdgeSegmentResult DetectEdgeSegments(const cv::Mat& gray, const EdgeSegmentOptions& options) {
  EdgeSegmentResult result;
  cv::Mat dx, dy;
  cv::Sobel(gray, dx, CV_16S, 1, 0, 3);
  cv::Sobel(gray, dy, CV_16S, 0, 1, 3);
  cv::Canny(dx, dy, result.edges, options.canny_low, options.canny_high, true);

  const int rows = gray.rows, cols = gray.cols;
  // Orientation doubled (so that theta and theta + pi agree) as a unit vector per edge pixel.
  cv::Mat visited(rows, cols, CV_8U, cv::Scalar(0));
  const double cos_tol = std::cos(2.0 * options.angle_tolerance_deg * kPi / 180.0);
  const double cos_tol2 = cos_tol * cos_tol;
  const double max_offset = 1.5 * std::max(1.0, options.max_width_px);

  std::vector<cv::Point> stack, region;
  stack.reserve(1024);
  region.reserve(1024);
  for (int y0 = 1; y0 < rows - 1; ++y0) {
    const std::uint8_t* erow = result.edges.ptr<std::uint8_t>(y0);
    for (int x0 = 1; x0 < cols - 1; ++x0) {
      if (!erow[x0] || visited.at<std::uint8_t>(y0, x0)) continue;
      // Grow a region from this seed.
      region.clear();
      stack.clear();
      stack.emplace_back(x0, y0);
      visited.at<std::uint8_t>(y0, x0) = 1;
      double sum_c = 0.0, sum_s = 0.0;  // Sum of the doubled-angle unit vectors.
      Moments m;
      while (!stack.empty()) {
        const cv::Point p = stack.back();
        stack.pop_back();
        const double gx = dx.at<std::int16_t>(p), gy = dy.at<std::int16_t>(p);
        const double g2 = gx * gx + gy * gy;
        if (g2 <= 0.0) continue;
        // cos(2a), sin(2a) of the gradient angle a.
        const double c2 = (gx * gx - gy * gy) / g2, s2 = 2.0 * gx * gy / g2;
        bool fits = true;
        if (!region.empty()) {
          // Within the tolerance of the region's mean orientation: in doubled angles,
          // dot >= cos_tol * |sum| (cos_tol > 0), compared squared to avoid a root.
          const double dot = c2 * sum_c + s2 * sum_s;
          fits = dot >= 0.0 && dot * dot >= cos_tol2 * (sum_c * sum_c + sum_s * sum_s);
        }
        if (fits && region.size() >= 6) {
          // Grow only along a straight line: the pixel must lie near the line fitted so far,
          // or a region leaks through corners into neighbouring parallel edges.
          const double n = static_cast<double>(region.size());
          const double mx = m.x / n, my = m.y / n;
          const double sxx = m.xx / n - mx * mx, syy = m.yy / n - my * my, sxy = m.xy / n - mx * my;
          // The major eigenvector of the covariance is the line's direction (ux, uy).
          const double half = 0.5 * (sxx - syy);
          const double root = std::sqrt(half * half + sxy * sxy);
          double ux = half + root, uy = sxy;
          if (half < 0) {
            ux = sxy;
            uy = root - half;
          }
          const double len2 = ux * ux + uy * uy;
          if (len2 > 1e-12) {
            const double cross = (p.x - mx) * uy - (p.y - my) * ux;
            fits = cross * cross <= max_offset * max_offset * len2;
          }
        }
        if (!fits) {
          // Leave it for another region.
          visited.at<std::uint8_t>(p) = 0;
          continue;
        }
        region.push_back(p);
        m.Add(p);
        sum_c += c2;
        sum_s += s2;
        for (int oy = -1; oy <= 1; ++oy) {
          for (int ox = -1; ox <= 1; ++ox) {
            const int x = p.x + ox, y = p.y + oy;
            if ((ox || oy) && x > 0 && y > 0 && x < cols - 1 && y < rows - 1 &&
                result.edges.at<std::uint8_t>(y, x) && !visited.at<std::uint8_t>(y, x)) {
              visited.at<std::uint8_t>(y, x) = 1;
              stack.emplace_back(x, y);
            }
          }
        }
      }
      if (static_cast<double>(region.size()) < options.min_piece_px * 0.7) continue;

      // Principal axis of the region's pixels.
      double mx = 0, my = 0;
      for (const cv::Point& p : region) {
        mx += p.x;
        my += p.y;
      }
      const double n = static_cast<double>(region.size());
      mx /= n;
      my /= n;
      double sxx = 0, syy = 0, sxy = 0;
      for (const cv::Point& p : region) {
        const double ex = p.x - mx, ey = p.y - my;
        sxx += ex * ex;
        syy += ey * ey;
        sxy += ex * ey;
      }
      sxx /= n;
      syy /= n;
      sxy /= n;
      const double tr = sxx + syy, det = sxx * syy - sxy * sxy;
      const double disc = std::sqrt(std::max(0.0, tr * tr / 4.0 - det));
      const double minor = tr / 2.0 - disc;
      if (minor > options.max_width_px * options.max_width_px) continue;
      const double axis = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
      const double ux = std::cos(axis), uy = std::sin(axis);
      double tmin = 0, tmax = 0;
      for (const cv::Point& p : region) {
        const double t = (p.x - mx) * ux + (p.y - my) * uy;
        tmin = std::min(tmin, t);
        tmax = std::max(tmax, t);
      }
      if (tmax - tmin < options.min_piece_px) continue;
      result.segments.push_back(ImageLine::FromSegment({mx + tmin * ux, my + tmin * uy},
                                                       {mx + tmax * ux, my + tmax * uy}));
    }
  }
  std::vector<ImageLine> merged = MergeCollinear(std::move(result.segments), options);
  result.segments.clear();
  for (ImageLine& l : merged) {
    if (l.LengthPx() >= options.min_length_px) result.segments.push_back(l);
  }
  return result;
}

std::vector<ImageLine> MergeCollinear(std::vector<ImageLine> pieces,
                                      const EdgeSegmentOptions& options) {
  const double cos_angle = std::cos(options.merge_angle_deg * kPi / 180.0);
  // Can b be joined to a? Both directions agree, b's ends lie on a's line and a's on b's, and
  // the gap between them along a's direction is small.
  auto joinable = [&](const ImageLine& a, const ImageLine& b) {
    const cv::Point2d da = a.p1 - a.p0, db = b.p1 - b.p0;
    const double la = std::sqrt(da.dot(da)), lb = std::sqrt(db.dot(db));
    if (la <= 0 || lb <= 0) return false;
    if (std::abs(da.dot(db)) < cos_angle * la * lb) return false;
    // Distances to each line from its unit normal, without trigonometry.
    const cv::Point2d na(-da.y / la, da.x / la), nb(-db.y / lb, db.x / lb);
    const double tol = options.merge_offset_px;
    if (std::abs((b.p0 - a.p0).dot(na)) > tol || std::abs((b.p1 - a.p0).dot(na)) > tol ||
        std::abs((a.p0 - b.p0).dot(nb)) > tol || std::abs((a.p1 - b.p0).dot(nb)) > tol) {
      return false;
    }
    const cv::Point2d u = da / la;
    const double b0 = (b.p0 - a.p0).dot(u), b1 = (b.p1 - a.p0).dot(u);
    const double gap = std::max(std::min(b0, b1) - la, -std::max(b0, b1));
    return gap <= options.merge_gap_px;
  };
  // Joins b into a: the line through both pieces' end points, weighted by length, spanning
  // the extremes of their projections.
  auto join = [](const ImageLine& a, const ImageLine& b) {
    const double la = a.LengthPx(), lb = b.LengthPx();
    cv::Point2d ua = (a.p1 - a.p0) / la, ub = (b.p1 - b.p0) / lb;
    if (ua.dot(ub) < 0) ub = -ub;
    cv::Point2d u = ua * la + ub * lb;
    u /= std::sqrt(u.dot(u));
    const cv::Point2d c = (a.Midpoint() * la + b.Midpoint() * lb) / (la + lb);
    double tmin = 0, tmax = 0;
    for (const cv::Point2d& p : {a.p0, a.p1, b.p0, b.p1}) {
      const double t = (p - c).dot(u);
      tmin = std::min(tmin, t);
      tmax = std::max(tmax, t);
    }
    return ImageLine::FromSegment(c + u * tmin, c + u * tmax);
  };
  // Only pieces of nearly the same direction can join: sort by direction and compare each
  // piece with its neighbours in that order within the angle, across the 180/0 degree seam
  // too. Longer pieces absorb shorter ones first. Joining changes a piece's direction a
  // little, so repeat until nothing joins.
  const double window = options.merge_angle_deg;
  bool changed = true;
  while (changed && pieces.size() > 1) {
    changed = false;
    const std::size_t n = pieces.size();
    std::vector<double> dir(n), len(n);
    std::vector<std::size_t> by_dir(n), by_len(n), pos(n);
    for (std::size_t i = 0; i < n; ++i) {
      dir[i] = pieces[i].DirectionDeg();
      len[i] = pieces[i].LengthPx();
      by_dir[i] = by_len[i] = i;
    }
    std::sort(by_dir.begin(), by_dir.end(),
              [&](std::size_t a, std::size_t b) { return dir[a] < dir[b]; });
    std::stable_sort(by_len.begin(), by_len.end(),
                     [&](std::size_t a, std::size_t b) { return len[a] > len[b]; });
    for (std::size_t k = 0; k < n; ++k) pos[by_dir[k]] = k;
    std::vector<bool> gone(n, false);
    for (const std::size_t i : by_len) {
      if (gone[i]) continue;
      for (int side : {+1, -1}) {
        for (std::size_t step = 1; step < n; ++step) {
          const std::size_t k = (pos[i] + n + side * static_cast<std::ptrdiff_t>(step)) % n;
          const std::size_t j = by_dir[k];
          double d = std::abs(dir[j] - dir[i]);
          d = std::min(d, 180.0 - d);
          if (d > window) break;
          if (j == i || gone[j] || !joinable(pieces[i], pieces[j])) continue;
          pieces[i] = join(pieces[i], pieces[j]);
          gone[j] = true;
          changed = true;
        }
      }
    }
    std::vector<ImageLine> kept;
    kept.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (!gone[i]) kept.push_back(pieces[i]);
    }
    pieces.swap(kept);
  }
  return pieces;
}

}  // namespace idog::nav
