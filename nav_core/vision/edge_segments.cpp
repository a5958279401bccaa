#include "nav_core/vision/edge_segments.hpp"
#include "nav_core/common/geometry.hpp"

#include <numbers>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "nav_core/vision/kernels/vector_clones.hpp"  // The per-pixel passes are written to be vectorised.

namespace idog::nav {
namespace {

// tan(22.5 deg) in 17.15 fixed point, rounded: the sector boundaries of Canny's non-maximum
// suppression as OpenCV draws them (imgproc/src/canny.cpp), so that its edges are ours.
constexpr std::int32_t kTan22Fixed = 13573;
constexpr int kFixedShift = 15;

// Pixel classes after the first pass, then after the flood fill.
constexpr std::uint8_t kWeak = 1;    // A local maximum above the low threshold.
constexpr std::uint8_t kStrong = 2;  // ... and above the high one.
constexpr std::uint8_t kEdge = 3;    // A weak one connected to a strong one: an edge too.

// While growing regions the same buffer holds: 1 an edge pixel no region holds, 3 one a
// region is looking at; 0 anything else, the image's outermost ring included.
constexpr std::uint8_t kFree = 1;
constexpr std::uint8_t kTaken = 3;

// Running sums of a region's pixel coordinates, for an O(1) line fit while it grows.
struct Moments {
  double x = 0, y = 0, xx = 0, yy = 0, xy = 0;
  void Add(EdgeSegmentDetector::Pixel p) {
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

// Non-maximum suppression and both thresholds for pixels [from, to) of one row. `a` is the
// row's squared magnitudes, `p` and `n` the rows above and below; each is readable at -1 and
// `cols`. The gradient's direction picks the neighbours to compare with: left and right when it
// is within 22.5 degrees of horizontal, up and down within 22.5 of vertical, else the diagonal
// it points along; ties go as in OpenCV (strict on one side, not on the other).
IDOG_VECTOR_CLONES void SuppressSpan(const std::int16_t* __restrict dx,
                                     const std::int16_t* __restrict dy,
                                     const std::int32_t* __restrict p,
                                     const std::int32_t* __restrict a,
                                     const std::int32_t* __restrict n, int from, int to,
                                     std::int32_t low, std::int32_t high,
                                     std::uint8_t* __restrict out) {
  for (int j = from; j < to; ++j) {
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

// Per block of kQuietBlock pixels of a row of squared magnitudes: 1 where one is above `low`.
constexpr int kQuietBlock = 16;
IDOG_VECTOR_CLONES void BusyBlocks(const std::int32_t* __restrict a, int blocks, std::int32_t low,
                                   std::uint8_t* __restrict busy) {
  for (int b = 0; b < blocks; ++b) {
    std::int32_t most = a[b * kQuietBlock];
    for (int k = 1; k < kQuietBlock; ++k) most = std::max(most, a[b * kQuietBlock + k]);
    busy[b] = static_cast<std::uint8_t>(most > low);
  }
}

// The whole row: where a block has no pixel above the low threshold, none of it is an edge
// pixel whatever its neighbours, and the tests are made only over the runs of other blocks
// (a quarter of the blocks of a real corridor photograph are such, two thirds of a simulated
// corridor's frame).
void SuppressRow(const std::int16_t* dx, const std::int16_t* dy, const std::int32_t* p,
                 const std::int32_t* a, const std::int32_t* n, int cols, std::int32_t low,
                 std::int32_t high, std::uint8_t* out, std::vector<std::uint8_t>& busy) {
  const int blocks = cols / kQuietBlock;
  busy.resize(static_cast<std::size_t>(blocks) + 1);
  BusyBlocks(a, blocks, low, busy.data());
  busy[static_cast<std::size_t>(blocks)] = 1;  // The row's tail is always tested.
  int b = 0;
  while (b <= blocks) {
    int e = b;
    if (busy[static_cast<std::size_t>(b)]) {
      while (e <= blocks && busy[static_cast<std::size_t>(e)]) ++e;
      SuppressSpan(dx, dy, p, a, n, b * kQuietBlock, std::min(cols, e * kQuietBlock), low, high,
                   out);
    } else {
      while (e <= blocks && !busy[static_cast<std::size_t>(e)]) ++e;
      std::memset(out + b * kQuietBlock, 0, static_cast<std::size_t>(e - b) * kQuietBlock);
    }
    b = e;
  }
}

// 1 in `out` where a pixel of the bordered row `row` (stride `stride`, readable one pixel
// around) is weak and one of its 8 neighbours is strong, else 0.
IDOG_VECTOR_CLONES void WeakBesideStrongRow(const std::uint8_t* __restrict row, std::size_t stride,
                                            int cols, std::uint8_t* __restrict out) {
  const std::uint8_t* const up = row - stride;
  const std::uint8_t* const down = row + stride;
  for (int x = 0; x < cols; ++x) {
    const bool strong = (up[x - 1] == kStrong) | (up[x] == kStrong) | (up[x + 1] == kStrong) |
                        (row[x - 1] == kStrong) | (row[x + 1] == kStrong) |
                        (down[x - 1] == kStrong) | (down[x] == kStrong) | (down[x + 1] == kStrong);
    out[x] = static_cast<std::uint8_t>(strong & (row[x] == kWeak));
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
// then kEdge on every weak pixel 8-connected to a strong one.
void CannyClasses(const cv::Mat& dx, const cv::Mat& dy, double low_threshold, double high_threshold,
                  std::vector<std::int32_t>& mag, std::vector<std::uint8_t>& state,
                  std::vector<std::int32_t>& flood, std::vector<std::uint8_t>& busy,
                  std::vector<std::uint8_t>& seeds) {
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
                state.data() + (static_cast<std::size_t>(y) + 1) * stride + 1, busy);
    std::swap(prev, cur);
    std::swap(cur, next);
  }
  // Hysteresis: every strong pixel is an edge pixel, and so is every weak one 8-connected to
  // a strong one. Such a weak pixel is reached from a strong one through weak ones alone (the
  // path's last strong pixel is next to the first weak one after it), so the flood runs only
  // through weak pixels, from those next to a strong one: a fifth of the edge pixels of a
  // real photograph, not all of them. Strong pixels keep their class; both are edges.
  const std::array<std::ptrdiff_t, 8> around = Around(stride);
  std::uint8_t* s = state.data();
  seeds.resize(stride);
  for (int y = 0; y < rows; ++y) {
    std::uint8_t* row = s + (static_cast<std::size_t>(y) + 1) * stride + 1;
    WeakBesideStrongRow(row, stride, cols, seeds.data());
    for (int x = 0; x < cols; ++x) {
      // Seeds are few: let memchr skip to the next.
      const void* found = std::memchr(seeds.data() + x, 1, static_cast<std::size_t>(cols - x));
      if (!found) break;
      x = static_cast<int>(static_cast<const std::uint8_t*>(found) - seeds.data());
      std::uint8_t* const seed = row + x;
      if (*seed != kWeak) continue;  // Reached from an earlier seed.
      *seed = kEdge;
      flood.clear();
      flood.push_back(static_cast<std::int32_t>(seed - s));
      while (!flood.empty()) {
        const std::ptrdiff_t q = flood.back();
        flood.pop_back();
        for (const std::ptrdiff_t o : around) {
          std::uint8_t& c = s[q + o];
          if (c == kWeak) {
            c = kEdge;
            flood.push_back(static_cast<std::int32_t>(q + o));
          }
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
    const std::uint8_t edge = static_cast<std::uint8_t>(cls[x] >= kStrong);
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
  std::vector<std::uint8_t> state, busy, seeds;
  CannyClasses(dx, dy, low, high, mag, state, flood, busy, seeds);
  WriteEdges(state, dx.rows, dx.cols, edges, false);
}

const cv::Mat& EdgeSegmentDetector::Edges(const cv::Mat& gray, double low, double high) {
  // Both 3x3 Sobel derivatives in one pass (the same values as two cv::Sobel calls).
  cv::spatialGradient(gray, dx_, dy_, 3);
  CannyClasses(dx_, dy_, low, high, mag_, state_, flood_, busy_, seeds_);
  WriteEdges(state_, gray.rows, gray.cols, edges_, true);
  return edges_;
}

std::vector<ImageLine> EdgeSegmentDetector::Segments(const EdgeSegmentOptions& options) {
  const int rows = edges_.rows, cols = edges_.cols;
  if (rows < 3 || cols < 3) return {};
  // The pieces and the merge's columns are kept from frame to frame (no allocation
  // but the list returned, once they have the sizes).
  std::vector<ImageLine>& pieces = pieces_;
  pieces.clear();
  const std::size_t stride = static_cast<std::size_t>(cols) + 2;
  std::uint8_t* const s = state_.data();
  auto at = [&](Pixel p) -> std::uint8_t& {
    return s[(static_cast<std::size_t>(p.y) + 1) * stride + static_cast<std::size_t>(p.x) + 1];
  };
  const std::int16_t* const gxs = dx_.ptr<std::int16_t>(0);
  const std::int16_t* const gys = dy_.ptr<std::int16_t>(0);
  const std::size_t gstride = dx_.step1();
  // Orientation doubled (so that theta and theta + pi agree) as a unit vector per edge pixel.
  const double cos_tol = std::cos(2.0 * DegToRad(options.angle_tolerance_deg));
  const double cos_tol2 = cos_tol * cos_tol;
  const double max_offset = 1.5 * std::max(1.0, options.max_width_px);

  // The stack and the region as raw arrays with local counts: a store through the state
  // buffer (uint8_t, which may alias anything) would otherwise make the compiler reload a
  // vector's end from memory after every neighbour marked. Neither outgrows the image: a
  // pixel is on the stack at most once at a time (kTaken while it is), and joins one region.
  const std::size_t capacity = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  if (capacity > pixels_capacity_) {
    stack_ = std::make_unique_for_overwrite<std::uint64_t[]>(capacity);
    region_ = std::make_unique_for_overwrite<Pixel[]>(capacity);
    pixels_capacity_ = capacity;
  }
  // The stack holds each pixel as one 64-bit word (y high, x low): the pixel pushed last is
  // the next popped, and a load of both halves written by two 32-bit stores is not forwarded
  // from them but waits for them to reach the cache (a tenth of the growing's time).
  std::uint64_t* const stk = stack_.get();
  const auto pack = [](int x, int y) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(y)) << 32) |
           static_cast<std::uint32_t>(x);
  };
  Pixel* const reg = region_.get();
  // The 8 neighbours in the order they are pushed (rows above, beside, below), as steps of
  // the stack's words: a pixel looked at is never in column 0, so x - 1 borrows nothing.
  constexpr std::uint64_t kRow = std::uint64_t{1} << 32;
  static constexpr std::uint64_t kStep[8] = {
      0 - kRow - 1, 0 - kRow, 0 - kRow + 1, 0 - std::uint64_t{1}, 1, kRow - 1, kRow, kRow + 1};
  // Seeds in raster order over the image's rows 1 .. rows - 2 (bordered rows 2 .. rows - 1);
  // the image's ring and the border are never kFree, so memchr can run across row ends.
  const std::size_t last = static_cast<std::size_t>(rows) * stride;
  std::size_t row_start = 2 * stride;
  int row_y = 1;
  for (std::size_t i = 2 * stride; i < last; ++i) {
    {
      const void* found = std::memchr(s + i, kFree, last - i);
      if (!found) break;
      i = static_cast<std::size_t>(static_cast<const std::uint8_t*>(found) - s);
    }
    {
      while (i >= row_start + stride) {
        row_start += stride;
        ++row_y;
      }
      const int y0 = row_y, x0 = static_cast<int>(i - row_start) - 1;
      // Grow a region from this seed. Every neighbour looked at is inside the image.
      std::size_t rn = 0, top = 0;
      stk[top++] = pack(x0, y0);
      at({x0, y0}) = kTaken;
      double sum_c = 0.0, sum_s = 0.0;  // Sum of the doubled-angle unit vectors.
      Moments m;
      struct {
        std::size_t size = 0;  // Of the region it was fitted to (0: none yet).
        double n = 0, ux = 0, uy = 0, bound = 0;
      } fit;
      while (top > 0) {
        const std::uint64_t word = stk[--top];
        const Pixel p{static_cast<int>(static_cast<std::uint32_t>(word)),
                      static_cast<int>(word >> 32)};
        const std::size_t g =
            static_cast<std::size_t>(p.y) * gstride + static_cast<std::size_t>(p.x);
        const double gx = gxs[g], gy = gys[g];
        const double g2 = gx * gx + gy * gy;
        if (g2 <= 0.0) continue;
        // g2 times cos(2a), sin(2a) of the gradient angle a.
        const double gc2 = gx * gx - gy * gy, gs2 = 2.0 * gx * gy;
        bool fits = true;
        if (rn > 0) {
          // Within the tolerance of the region's mean orientation: in doubled angles,
          // dot >= cos_tol * |sum| (cos_tol > 0), compared squared to avoid a root, and
          // both sides times g2 (so that no division stands before the branch).
          const double dot = gc2 * sum_c + gs2 * sum_s;
          fits = dot >= 0.0 && dot * dot >= cos_tol2 * (sum_c * sum_c + sum_s * sum_s) * (g2 * g2);
        }
        if (fits && rn >= 6) {
          // Grow only along a straight line: the pixel must lie near the line fitted so far,
          // or a region leaks through corners into neighbouring parallel edges. The fit
          // changes only when a pixel joins, so the pixels refused in between share it.
          // The fit is made from the moments times n (n^2 times the covariance), integers
          // held exactly in doubles, so that no division stands before the branch.
          if (fit.size != rn) {
            fit.size = rn;
            fit.n = static_cast<double>(rn);
            const double n = fit.n;
            const double sxx = n * m.xx - m.x * m.x, syy = n * m.yy - m.y * m.y,
                         sxy = n * m.xy - m.x * m.y;
            // The major eigenvector of the covariance is the line's direction (ux, uy).
            const double half = 0.5 * (sxx - syy);
            const double root = std::sqrt(half * half + sxy * sxy);
            fit.ux = half + root;
            fit.uy = sxy;
            if (half < 0) {
              fit.ux = sxy;
              fit.uy = root - half;
            }
            // The squared distance bound, times n^2 for the scaled offset below.
            fit.bound = max_offset * max_offset * n * n * (fit.ux * fit.ux + fit.uy * fit.uy);
          }
          if (fit.bound > 0.0) {
            // n times the pixel's offset from the mean, across the (unnormalised) direction.
            const double cross = (fit.n * p.x - m.x) * fit.uy - (fit.n * p.y - m.y) * fit.ux;
            fits = cross * cross <= fit.bound;
          }
        }
        if (!fits) {
          // Leave it for another region.
          at(p) = kFree;
          continue;
        }
        reg[rn++] = p;
        m.Add(p);
        sum_c += gc2 / g2;
        sum_s += gs2 / g2;
        std::uint8_t* const here = &at(p);
        std::uint8_t* const up = here - stride;
        std::uint8_t* const down = here + stride;
        // The eight neighbours written out, in kStep's order: each address is a register and
        // a constant, where a loop loaded its offset from a table (8 % of the
        // growing's time).
        const auto visit = [&](std::uint8_t* c, std::uint64_t step) {
          if (*c == kFree) {
            *c = kTaken;
            stk[top++] = word + step;
          }
        };
        visit(up - 1, kStep[0]);
        visit(up, kStep[1]);
        visit(up + 1, kStep[2]);
        visit(here - 1, kStep[3]);
        visit(here + 1, kStep[4]);
        visit(down - 1, kStep[5]);
        visit(down, kStep[6]);
        visit(down + 1, kStep[7]);
      }
      if (static_cast<double>(rn) < options.min_piece_px * 0.7) continue;
      const Pixel* const region_end = reg + rn;

      // Principal axis of the region's pixels, from its moments (exact integer sums).
      const double n = static_cast<double>(rn);
      const double mx = m.x / n, my = m.y / n;
      const double n2 = n * n;
      const double sxx = (n * m.xx - m.x * m.x) / n2, syy = (n * m.yy - m.y * m.y) / n2,
                   sxy = (n * m.xy - m.x * m.y) / n2;
      const double half = 0.5 * (sxx - syy);
      const double root = std::sqrt(half * half + sxy * sxy);
      const double minor = 0.5 * (sxx + syy) - root;
      if (minor > options.max_width_px * options.max_width_px) continue;
      double ex = half + root, ey = sxy;
      if (half < 0) {
        ex = sxy;
        ey = root - half;
      }
      if (ex < 0) {
        ex = -ex;
        ey = -ey;
      }
      const double norm = std::sqrt(ex * ex + ey * ey);
      const double ux = norm > 0 ? ex / norm : 1.0, uy = norm > 0 ? ey / norm : 0.0;
      double tmin = 0, tmax = 0;
      for (const Pixel* q = reg; q != region_end; ++q) {
        const Pixel& p = *q;
        const double t = (p.x - mx) * ux + (p.y - my) * uy;
        tmin = std::min(tmin, t);
        tmax = std::max(tmax, t);
      }
      if (tmax - tmin < options.min_piece_px) continue;
      pieces.push_back(ImageLine::FromSegment({mx + tmin * ux, my + tmin * uy},
                                              {mx + tmax * ux, my + tmax * uy}));
    }
  }
  MergeCollinear(pieces, options, merge_);
  std::vector<ImageLine> segments;
  segments.reserve(pieces.size());
  for (const ImageLine& l : pieces) {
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

}  // namespace idog::nav
