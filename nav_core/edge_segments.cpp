#include "nav_core/edge_segments.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "nav_core/vector_clones.hpp"  // The per-pixel passes are written to be vectorised.

namespace idog::nav {
namespace {
constexpr double kPi = 3.14159265358979323846;

// tan(22.5 deg) in 17.15 fixed point, rounded: the sector boundaries of Canny's non-maximum
// suppression as OpenCV draws them (imgproc/src/canny.cpp), so that its edges are ours.
constexpr std::int32_t kTan22Fixed = 13573;
constexpr int kFixedShift = 15;

// Pixel classes after the first pass, then after the flood fill.
constexpr std::uint8_t kWeak = 1;    // A local maximum above the low threshold.
constexpr std::uint8_t kStrong = 2;  // ... and above the high one.
constexpr std::uint8_t kEdge = 3;    // Connected to a strong pixel: on the edge map.

// While growing regions the same buffer holds: 1 an edge pixel no region holds, 3 one a
// region is looking at; 0 anything else, the image's outermost ring included.
constexpr std::uint8_t kFree = 1;
constexpr std::uint8_t kTaken = 3;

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

IDOG_VECTOR_CLONES void SquaredMagnitudeRow(const std::int16_t* __restrict dx,
                                            const std::int16_t* __restrict dy, int cols,
                                            std::int32_t* __restrict out) {
  for (int j = 0; j < cols; ++j) {
    out[j] = std::int32_t{dx[j]} * dx[j] + std::int32_t{dy[j]} * dy[j];
  }
}

// Non-maximum suppression and both thresholds for one row. `a` is the row's squared
// magnitudes, `p` and `n` the rows above and below; each is readable at -1 and `cols`.
// The gradient's direction picks the neighbours to compare with: left and right when it is
// within 22.5 degrees of horizontal, up and down within 22.5 of vertical, else the diagonal
// it points along; ties go as in OpenCV (strict on one side, not on the other).
IDOG_VECTOR_CLONES void SuppressRow(const std::int16_t* __restrict dx,
                                    const std::int16_t* __restrict dy,
                                    const std::int32_t* __restrict p,
                                    const std::int32_t* __restrict a,
                                    const std::int32_t* __restrict n, int cols, std::int32_t low,
                                    std::int32_t high, std::uint8_t* __restrict out) {
  for (int j = 0; j < cols; ++j) {
    // Every neighbour is loaded and every test made; the answer is picked with masks, so
    // that the loop has no branch for the vectoriser to give up on.
    const std::int32_t m = a[j];
    const std::int32_t xs = dx[j], ys = dy[j];
    const std::int32_t ax = std::abs(xs);
    const std::int32_t ay = std::abs(ys) * (1 << kFixedShift);
    const std::int32_t tg22x = ax * kTan22Fixed;
    const std::int32_t tg67x = tg22x + ax * (1 << (kFixedShift + 1));
    const std::int32_t horizontal = -std::int32_t(ay < tg22x);  // All ones or zero.
    const std::int32_t vertical = -std::int32_t(ay > tg67x) & ~horizontal;
    const std::int32_t diagonal = ~(horizontal | vertical);
    const std::int32_t same_sign = -std::int32_t((xs ^ ys) >= 0);
    const std::int32_t pd = (p[j - 1] & same_sign) | (p[j + 1] & ~same_sign);
    const std::int32_t nd = (n[j + 1] & same_sign) | (n[j - 1] & ~same_sign);
    const std::int32_t max_h = -std::int32_t((m > a[j - 1]) & (m >= a[j + 1]));
    const std::int32_t max_v = -std::int32_t((m > p[j]) & (m >= n[j]));
    const std::int32_t max_d = -std::int32_t((m > pd) & (m > nd));
    const std::int32_t peak = (horizontal & max_h) | (vertical & max_v) | (diagonal & max_d);
    const std::int32_t cls = (peak & std::int32_t(m > low)) * (1 + std::int32_t(m > high));
    out[j] = static_cast<std::uint8_t>(cls);
  }
}

// The 8 neighbours' offsets in a buffer of row stride `stride`, in the order they are visited:
// the row above, left and right, the row below (the growing pushes them in this order).
std::array<std::ptrdiff_t, 8> Around(std::size_t stride) {
  const std::ptrdiff_t w = static_cast<std::ptrdiff_t>(stride);
  return {-w - 1, -w, -w + 1, -1, 1, w - 1, w, w + 1};
}

// Canny's thresholds on the squared magnitude, as OpenCV turns them into integers.
std::pair<std::int32_t, std::int32_t> SquaredThresholds(double low, double high) {
  if (low > high) std::swap(low, high);
  low = std::min(32767.0, low);
  high = std::min(32767.0, high);
  if (low > 0) low *= low;
  if (high > 0) high *= high;
  return {cvFloor(low), cvFloor(high)};
}

// The classes of every pixel into `state` (bordered by one pixel of 0, stride cols + 2),
// then kEdge on every weak or strong pixel 8-connected to a strong one.
void CannyClasses(const cv::Mat& dx, const cv::Mat& dy, double low_threshold, double high_threshold,
                  std::vector<std::int32_t>& mag, std::vector<std::uint8_t>& state,
                  std::vector<std::int32_t>& flood) {
  CV_Assert(dx.type() == CV_16SC1 && dy.type() == CV_16SC1 && dx.size() == dy.size());
  const int rows = dx.rows, cols = dx.cols;
  const std::size_t stride = static_cast<std::size_t>(cols) + 2;
  const auto [low, high] = SquaredThresholds(low_threshold, high_threshold);
  mag.assign(4 * stride, 0);
  state.assign(stride * (static_cast<std::size_t>(rows) + 2), 0);
  // Rows of magnitudes, each with a 0 on both sides; `zero` stands for the rows outside.
  std::int32_t* zero = mag.data() + 1;
  std::int32_t* prev = zero + stride;
  std::int32_t* cur = prev + stride;
  std::int32_t* next = cur + stride;
  if (rows > 0) SquaredMagnitudeRow(dx.ptr<std::int16_t>(0), dy.ptr<std::int16_t>(0), cols, cur);
  for (int y = 0; y < rows; ++y) {
    const bool last = y + 1 == rows;
    if (!last) {
      SquaredMagnitudeRow(dx.ptr<std::int16_t>(y + 1), dy.ptr<std::int16_t>(y + 1), cols, next);
    }
    SuppressRow(dx.ptr<std::int16_t>(y), dy.ptr<std::int16_t>(y), y == 0 ? zero : prev, cur,
                last ? zero : next, cols, low, high,
                state.data() + (static_cast<std::size_t>(y) + 1) * stride + 1);
    std::swap(prev, cur);
    std::swap(cur, next);
  }
  // Hysteresis: a flood fill from each strong pixel through weak and strong ones.
  const std::array<std::ptrdiff_t, 8> around = Around(stride);
  std::uint8_t* s = state.data();
  const std::ptrdiff_t w = static_cast<std::ptrdiff_t>(stride);
  const std::ptrdiff_t end = static_cast<std::ptrdiff_t>(state.size()) - w;  // Not the border.
  for (std::ptrdiff_t i = w; i < end; ++i) {
    // Strong pixels are few: let memchr skip to the next.
    const void* found = std::memchr(s + i, kStrong, static_cast<std::size_t>(end - i));
    if (!found) break;
    i = static_cast<const std::uint8_t*>(found) - s;
    s[i] = kEdge;
    flood.clear();
    flood.push_back(static_cast<std::int32_t>(i));
    while (!flood.empty()) {
      const std::ptrdiff_t q = flood.back();
      flood.pop_back();
      for (const std::ptrdiff_t o : around) {
        std::uint8_t& c = s[q + o];
        if (c == kWeak || c == kStrong) {
          c = kEdge;
          flood.push_back(static_cast<std::int32_t>(q + o));
        }
      }
    }
  }
}

// The edge map (0 or 255) from the classes; with `ForGrowing`, the classes become the
// growing's kFree on edge pixels, 0 elsewhere.
template <bool ForGrowing>
IDOG_VECTOR_CLONES void EdgeRow(std::uint8_t* __restrict cls, int cols,
                                std::uint8_t* __restrict edges) {
  for (int x = 0; x < cols; ++x) {
    const std::uint8_t edge = static_cast<std::uint8_t>(cls[x] == kEdge);
    edges[x] = static_cast<std::uint8_t>(edge * 255);
    if constexpr (ForGrowing) cls[x] = static_cast<std::uint8_t>(edge * kFree);
  }
}

void WriteEdges(std::vector<std::uint8_t>& state, int rows, int cols, cv::Mat& edges,
                bool for_growing) {
  edges.create(rows, cols, CV_8UC1);
  const std::size_t stride = static_cast<std::size_t>(cols) + 2;
  for (int y = 0; y < rows; ++y) {
    std::uint8_t* cls = state.data() + (static_cast<std::size_t>(y) + 1) * stride + 1;
    if (for_growing) {
      EdgeRow<true>(cls, cols, edges.ptr<std::uint8_t>(y));
    } else {
      EdgeRow<false>(cls, cols, edges.ptr<std::uint8_t>(y));
    }
    if (for_growing && cols > 0) cls[0] = cls[cols - 1] = 0;
  }
  if (for_growing && rows > 0) {
    std::fill_n(state.data() + stride + 1, cols, std::uint8_t{0});
    std::fill_n(state.data() + static_cast<std::size_t>(rows) * stride + 1, cols, std::uint8_t{0});
  }
}

}  // namespace

void CannyFromDerivatives(const cv::Mat& dx, const cv::Mat& dy, double low, double high,
                          cv::Mat& edges) {
  // Any derivatives may come here, not only a Sobel of 8-bit pixels: keep the arithmetic in
  // range (the header says why 23170).
  for (const cv::Mat* d : {&dx, &dy}) {
    double lo = 0, hi = 0;
    if (!d->empty()) cv::minMaxIdx(*d, &lo, &hi);
    CV_Assert(lo >= -23170 && hi <= 23170);
  }
  std::vector<std::int32_t> mag, flood;
  std::vector<std::uint8_t> state;
  CannyClasses(dx, dy, low, high, mag, state, flood);
  WriteEdges(state, dx.rows, dx.cols, edges, false);
}

const cv::Mat& EdgeSegmentDetector::Edges(const cv::Mat& gray, double low, double high) {
  // Both 3x3 Sobel derivatives in one pass (the same values as two cv::Sobel calls).
  cv::spatialGradient(gray, dx_, dy_, 3);
  CannyClasses(dx_, dy_, low, high, mag_, state_, flood_);
  WriteEdges(state_, gray.rows, gray.cols, edges_, true);
  return edges_;
}

std::vector<ImageLine> EdgeSegmentDetector::Segments(const EdgeSegmentOptions& options) {
  std::vector<ImageLine> pieces;
  const int rows = edges_.rows, cols = edges_.cols;
  if (rows < 3 || cols < 3) return pieces;
  const std::size_t stride = static_cast<std::size_t>(cols) + 2;
  std::uint8_t* const s = state_.data();
  auto at = [&](cv::Point p) -> std::uint8_t& {
    return s[(static_cast<std::size_t>(p.y) + 1) * stride + static_cast<std::size_t>(p.x) + 1];
  };
  const std::int16_t* const gxs = dx_.ptr<std::int16_t>(0);
  const std::int16_t* const gys = dy_.ptr<std::int16_t>(0);
  const std::size_t gstride = dx_.step1();
  // Orientation doubled (so that theta and theta + pi agree) as a unit vector per edge pixel.
  const double cos_tol = std::cos(2.0 * options.angle_tolerance_deg * kPi / 180.0);
  const double cos_tol2 = cos_tol * cos_tol;
  const double max_offset = 1.5 * std::max(1.0, options.max_width_px);

  stack_.clear();
  region_.clear();
  // The 8 neighbours in the order they are pushed (rows above, beside, below).
  static constexpr int kOx[8] = {-1, 0, 1, -1, 1, -1, 0, 1};
  static constexpr int kOy[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
  const std::array<std::ptrdiff_t, 8> around = Around(stride);
  // Seeds in raster order over the image's rows 1 .. rows - 2 (bordered rows 2 .. rows - 1);
  // the image's ring and the border are never kFree, so memchr can run across row ends.
  const std::size_t last = static_cast<std::size_t>(rows) * stride;
  for (std::size_t i = 2 * stride; i < last; ++i) {
    {
      const void* found = std::memchr(s + i, kFree, last - i);
      if (!found) break;
      i = static_cast<std::size_t>(static_cast<const std::uint8_t*>(found) - s);
    }
    {
      const int y0 = static_cast<int>(i / stride) - 1, x0 = static_cast<int>(i % stride) - 1;
      // Grow a region from this seed. Every neighbour looked at is inside the image.
      region_.clear();
      stack_.clear();
      stack_.emplace_back(x0, y0);
      at({x0, y0}) = kTaken;
      double sum_c = 0.0, sum_s = 0.0;  // Sum of the doubled-angle unit vectors.
      Moments m;
      struct {
        std::size_t size = 0;  // Of the region it was fitted to (0: none yet).
        double mx = 0, my = 0, ux = 0, uy = 0, len2 = 0;
      } fit;
      while (!stack_.empty()) {
        const cv::Point p = stack_.back();
        stack_.pop_back();
        const std::size_t g =
            static_cast<std::size_t>(p.y) * gstride + static_cast<std::size_t>(p.x);
        const double gx = gxs[g], gy = gys[g];
        const double g2 = gx * gx + gy * gy;
        if (g2 <= 0.0) continue;
        // cos(2a), sin(2a) of the gradient angle a.
        const double c2 = (gx * gx - gy * gy) / g2, s2 = 2.0 * gx * gy / g2;
        bool fits = true;
        if (!region_.empty()) {
          // Within the tolerance of the region's mean orientation: in doubled angles,
          // dot >= cos_tol * |sum| (cos_tol > 0), compared squared to avoid a root.
          const double dot = c2 * sum_c + s2 * sum_s;
          fits = dot >= 0.0 && dot * dot >= cos_tol2 * (sum_c * sum_c + sum_s * sum_s);
        }
        if (fits && region_.size() >= 6) {
          // Grow only along a straight line: the pixel must lie near the line fitted so far,
          // or a region leaks through corners into neighbouring parallel edges. The fit
          // changes only when a pixel joins, so the pixels refused in between share it.
          if (fit.size != region_.size()) {
            fit.size = region_.size();
            const double n = static_cast<double>(region_.size());
            fit.mx = m.x / n;
            fit.my = m.y / n;
            const double sxx = m.xx / n - fit.mx * fit.mx, syy = m.yy / n - fit.my * fit.my,
                         sxy = m.xy / n - fit.mx * fit.my;
            // The major eigenvector of the covariance is the line's direction (ux, uy).
            const double half = 0.5 * (sxx - syy);
            const double root = std::sqrt(half * half + sxy * sxy);
            fit.ux = half + root;
            fit.uy = sxy;
            if (half < 0) {
              fit.ux = sxy;
              fit.uy = root - half;
            }
            fit.len2 = fit.ux * fit.ux + fit.uy * fit.uy;
          }
          if (fit.len2 > 1e-12) {
            const double cross = (p.x - fit.mx) * fit.uy - (p.y - fit.my) * fit.ux;
            fits = cross * cross <= max_offset * max_offset * fit.len2;
          }
        }
        if (!fits) {
          // Leave it for another region.
          at(p) = kFree;
          continue;
        }
        region_.push_back(p);
        m.Add(p);
        sum_c += c2;
        sum_s += s2;
        std::uint8_t* const here = &at(p);
        for (int k = 0; k < 8; ++k) {
          std::uint8_t& c = here[around[k]];
          if (c == kFree) {
            c = kTaken;
            stack_.emplace_back(p.x + kOx[k], p.y + kOy[k]);
          }
        }
      }
      if (static_cast<double>(region_.size()) < options.min_piece_px * 0.7) continue;

      // Principal axis of the region's pixels.
      double mx = 0, my = 0;
      for (const cv::Point& p : region_) {
        mx += p.x;
        my += p.y;
      }
      const double n = static_cast<double>(region_.size());
      mx /= n;
      my /= n;
      double sxx = 0, syy = 0, sxy = 0;
      for (const cv::Point& p : region_) {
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
      for (const cv::Point& p : region_) {
        const double t = (p.x - mx) * ux + (p.y - my) * uy;
        tmin = std::min(tmin, t);
        tmax = std::max(tmax, t);
      }
      if (tmax - tmin < options.min_piece_px) continue;
      pieces.push_back(ImageLine::FromSegment({mx + tmin * ux, my + tmin * uy},
                                              {mx + tmax * ux, my + tmax * uy}));
    }
  }
  std::vector<ImageLine> merged = MergeCollinear(std::move(pieces), options);
  std::vector<ImageLine> segments;
  segments.reserve(merged.size());
  for (ImageLine& l : merged) {
    if (l.LengthPx() >= options.min_length_px) segments.push_back(l);
  }
  return segments;
}

EdgeSegmentResult DetectEdgeSegments(const cv::Mat& gray, const EdgeSegmentOptions& options) {
  EdgeSegmentDetector detector;
  EdgeSegmentResult result;
  result.edges = detector.Edges(gray, options.canny_low, options.canny_high);
  result.segments = detector.Segments(options);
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
  const double reach = options.merge_gap_px + options.merge_offset_px + 1e-6;
  auto Box = [](const ImageLine& l) {
    return cv::Rect2d(std::min(l.p0.x, l.p1.x), std::min(l.p0.y, l.p1.y), std::abs(l.p1.x - l.p0.x),
                      std::abs(l.p1.y - l.p0.y));
  };
  // Pieces that joined in the last pass: only a pair with one of them in it can join in this
  // one (a pair neither of which has changed since was looked at then, both ways, and did not
  // join). From the second pass on, a piece that has not changed looks only at the pieces
  // that have (`dirty`), in the order and as far as its walk over all would reach them, so the
  // same joins are made in the same order (issue 14: the second pass, which found 0.3 joins a
  // York image, cost as much as the first).
  std::vector<char> dirty;
  bool first_pass = true;
  bool changed = true;
  // Each pass's working columns, kept from pass to pass. The walks go along the pieces in
  // direction order, so what they test of each piece (its direction, whether it is gone, its
  // box) is laid out in that order: a walk reads memory in sequence, and looks a piece up by
  // its index only when its box is near (one step in twenty on the York images).
  std::vector<double> dir, len, kdir, kx0, ky0, kx1, ky1;
  std::vector<std::size_t> by_dir, by_len, pos, dirty_at;
  std::vector<char> gone, joined, kgone;
  while (changed && pieces.size() > 1) {
    changed = false;
    const std::size_t n = pieces.size();
    dir.resize(n);
    len.resize(n);
    by_dir.resize(n);
    by_len.resize(n);
    pos.resize(n);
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
    const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(n);
    // A cheap necessary test first: b can only join a when their bounding boxes, grown by
    // the gap and the offset allowed, overlap (b then has a point within gap + offset of a).
    // Box edges as Box's rectangle gives them (x, x + width): the same test, bit for bit.
    kdir.resize(n);
    kx0.resize(n);
    ky0.resize(n);
    kx1.resize(n);
    ky1.resize(n);
    auto set_box = [&](std::size_t k, const ImageLine& l) {
      const cv::Rect2d b = Box(l);
      kx0[k] = b.x;
      ky0[k] = b.y;
      kx1[k] = b.x + b.width;
      ky1[k] = b.y + b.height;
    };
    for (std::size_t k = 0; k < n; ++k) {
      kdir[k] = dir[by_dir[k]];
      set_box(k, pieces[by_dir[k]]);
    }
    gone.assign(n, 0);
    joined.assign(n, 0);
    kgone.assign(n, 0);
    dirty.resize(n, 0);  // All 0 in the first pass, where every piece walks over all.
    dirty_at.clear();    // by_dir places of the dirty pieces, ascending.
    for (std::size_t i = 0; i < n; ++i) {
      if (dirty[i]) dirty_at.push_back(pos[i]);
    }
    std::sort(dirty_at.begin(), dirty_at.end());
    // i's direction and grown box, for its walks (the box grows as i joins others). The walks
    // test in locals and these columns' own pointers, and leave the loop only for a piece whose
    // box is near: the compiler keeps the whole test in registers.
    struct Query {
      double dir, x0, y0, x1, y1;
    };
    const double* const cdir = kdir.data();
    const double *const cx0 = kx0.data(), *const cy0 = ky0.data();
    const double *const cx1 = kx1.data(), *const cy1 = ky1.data();
    const char* const cgone = kgone.data();
    auto query = [&](std::size_t i) {
      const std::size_t k = pos[i];
      return Query{dir[i], cx0[k] - reach, cy0[k] - reach, cx1[k], cy1[k]};
    };
    const auto out_of_window = [cdir, window](const Query& q, std::size_t k) {
      double d = std::abs(cdir[k] - q.dir);
      d = std::min(d, 180.0 - d);
      return d > window;
    };
    const auto near = [=](const Query& q, std::size_t k) {
      return !cgone[k] && q.x0 <= cx1[k] && cx0[k] - reach <= q.x1 && q.y0 <= cy1[k] &&
             cy0[k] - reach <= q.y1;
    };
    // Joins the piece at place k into i when it can; true when it did (q is then i's new box).
    auto try_join = [&](std::size_t i, std::size_t k, Query& q) {
      const std::size_t j = by_dir[k];
      if (!joinable(pieces[i], pieces[j])) return false;
      pieces[i] = join(pieces[i], pieces[j]);
      set_box(pos[i], pieces[i]);
      q = query(i);
      gone[j] = 1;
      kgone[k] = 1;
      changed = true;
      if (!joined[i]) {
        joined[i] = 1;
        if (!dirty[i]) {
          dirty[i] = 1;
          dirty_at.insert(std::lower_bound(dirty_at.begin(), dirty_at.end(), pos[i]), pos[i]);
        }
      }
      return true;
    };
    // The walk over all, from `first` steps away on `side`, round the seam.
    auto walk_all = [&](std::size_t i, int side, std::size_t first) {
      Query q = query(i);
      const std::ptrdiff_t here = static_cast<std::ptrdiff_t>(pos[i]);
      for (std::size_t step = first; step < n; ++step) {
        std::ptrdiff_t k = here + side * static_cast<std::ptrdiff_t>(step);
        if (k < 0) {
          k += count;
        } else if (k >= count) {
          k -= count;
        }
        const auto at = static_cast<std::size_t>(k);
        if (out_of_window(q, at)) break;
        if (near(q, at)) try_join(i, at, q);
      }
    };
    // The walk over the dirty pieces only, in the walk over all's order. The pieces within
    // the window of i's direction are one run of places round i's, so the walk over all stops
    // at the first piece outside it and so does this. Returns the step of a join (after
    // which i has changed and walks over all), or 0.
    auto walk_dirty = [&](std::size_t i, int side) -> std::size_t {
      const std::size_t here = pos[i];
      const std::size_t m = dirty_at.size();
      // The first dirty place beyond here on this side, then round the seam.
      const std::size_t start =
          side > 0
              ? static_cast<std::size_t>(std::upper_bound(dirty_at.begin(), dirty_at.end(), here) -
                                         dirty_at.begin())
              : static_cast<std::size_t>(std::lower_bound(dirty_at.begin(), dirty_at.end(), here) -
                                         dirty_at.begin());
      Query q = query(i);
      for (std::size_t t = 0; t < m; ++t) {
        const std::size_t at =
            side > 0 ? dirty_at[(start + t) % m] : dirty_at[(start + m - 1 - t) % m];
        if (at == here) continue;
        if (out_of_window(q, at)) break;
        if (near(q, at) && try_join(i, at, q)) {
          return side > 0 ? (at + n - here) % n : (here + n - at) % n;
        }
      }
      return 0;
    };
    for (const std::size_t i : by_len) {
      if (gone[i]) continue;
      if (first_pass || dirty[i] || options.merge_every_pair_each_pass) {
        walk_all(i, +1, 1);
        walk_all(i, -1, 1);
        continue;
      }
      const std::size_t up = walk_dirty(i, +1);
      if (up) {
        walk_all(i, +1, up + 1);
        walk_all(i, -1, 1);
        continue;
      }
      const std::size_t down = walk_dirty(i, -1);
      if (down) walk_all(i, -1, down + 1);
    }
    std::vector<ImageLine> kept;
    std::vector<char> next_dirty;
    kept.reserve(n);
    next_dirty.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (gone[i]) continue;
      kept.push_back(pieces[i]);
      next_dirty.push_back(joined[i]);
    }
    pieces.swap(kept);
    dirty.swap(next_dirty);
    first_pass = false;
  }
  return pieces;
}

}  // namespace idog::nav
