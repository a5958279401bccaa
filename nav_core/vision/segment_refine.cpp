#include "nav_core/vision/segment_refine.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#define IDOG_REFINE_SSE2 1
#endif

namespace idog::nav {
namespace {

constexpr int kMaxReach = 8;  // search_px is clamped to this, so the profile fits the stack.

// Moments of the edge points of one polarity, in the segment's own frame: t along it from p0,
// s across it (along the normal). s = alpha + beta t is fitted by weighted least squares.
struct Moments {
  double w = 0, wt = 0, ws = 0, wtt = 0, wts = 0;
  int n = 0;
  void Add(double t, double s, double weight) {
    w += weight;
    wt += weight * t;
    ws += weight * s;
    wtt += weight * t * t;
    wts += weight * t * s;
    ++n;
  }
};

ProfilePeak PeakScalar(const std::uint8_t* p, std::ptrdiff_t v_step, int m) {
  int profile[2 * kMaxReach + 3];
  for (int k = 0; k < m; ++k) profile[k] = p[k * v_step];
  ProfilePeak peak{-1, 0};
  for (int j = 1; j < m - 1; ++j) {
    const int g = std::abs(profile[j + 1] - profile[j - 1]);
    if (g > peak.step) peak = {j, g};
  }
  return peak;
}

#ifdef IDOG_REFINE_SSE2
// PeakScalar's answer for m <= 16, the profile in one vector (the scalar search's chain
// of comparisons was a quarter of the refinement's time). `end` is the image's last byte + 1.
ProfilePeak PeakSse2(const std::uint8_t* p, std::ptrdiff_t v_step, int m, const std::uint8_t* end) {
  __m128i bytes;
  if (v_step == 1 && p + 16 <= end) {
    bytes = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));  // Along a row: at once.
  } else {
    // Down a column, built in two registers: bytes stored one by one and loaded as a vector
    // would wait for the stores to reach the cache.
    std::uint64_t lo = 0, hi = 0;
    const int m_lo = std::min(m, 8);
    for (int k = 0; k < m_lo; ++k) lo |= std::uint64_t{p[k * v_step]} << (8 * k);
    for (int k = 8; k < m; ++k) hi |= std::uint64_t{p[k * v_step]} << (8 * (k - 8));
    bytes = _mm_set_epi64x(static_cast<long long>(hi), static_cast<long long>(lo));
  }
  // Lane j - 1: |profile[j + 1] - profile[j - 1]| for j = 1 .. m - 2; the other lanes 0.
  const __m128i keep =
      _mm_cmpgt_epi8(_mm_set1_epi8(static_cast<char>(m - 2)),
                     _mm_setr_epi8(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15));
  const __m128i ahead = _mm_srli_si128(bytes, 2);
  const __m128i steps =
      _mm_and_si128(_mm_or_si128(_mm_subs_epu8(ahead, bytes), _mm_subs_epu8(bytes, ahead)), keep);
  // The largest in the low lane, then the first lane holding it.
  __m128i most = _mm_max_epu8(steps, _mm_srli_si128(steps, 8));
  most = _mm_max_epu8(most, _mm_srli_si128(most, 4));
  most = _mm_max_epu8(most, _mm_srli_si128(most, 2));
  most = _mm_max_epu8(most, _mm_srli_si128(most, 1));
  const int step = _mm_cvtsi128_si32(most) & 0xff;
  if (step == 0) return {-1, 0};
  const int equal =
      _mm_movemask_epi8(_mm_cmpeq_epi8(steps, _mm_set1_epi8(static_cast<char>(step))));
  return {1 + std::countr_zero(static_cast<unsigned>(equal)), step};
}
#endif

inline ProfilePeak Strongest(const std::uint8_t* p, std::ptrdiff_t stride, int m,
                             [[maybe_unused]] const std::uint8_t* end) {
#ifdef IDOG_REFINE_SSE2
  if (m <= 16) return PeakSse2(p, stride, m, end);
#endif
  return PeakScalar(p, stride, m);
}

}  // namespace

ProfilePeak StrongestStep(const std::uint8_t* p, std::ptrdiff_t stride, int m,
                          const std::uint8_t* end) {
  return Strongest(p, stride, m, end);
}

bool RefineSegment(const cv::Mat& gray, ImageLine& line, const SegmentRefineOptions& options) {
  if (gray.empty() || gray.type() != CV_8UC1) return false;
  const cv::Point2d ab = line.p1 - line.p0;
  const double len = std::sqrt(ab.x * ab.x + ab.y * ab.y);
  if (!(len >= 4.0)) return false;
  // Profiles are read along the image axis closer to the segment's normal (columns for a
  // segment nearer horizontal, rows otherwise): whole pixels, no interpolation. u runs along
  // the other axis, v along the profile; the line is v = v0 + slope (u - u0).
  const bool mostly_horizontal = std::abs(ab.x) >= std::abs(ab.y);
  const auto u_of = [&](cv::Point2d p) { return mostly_horizontal ? p.x : p.y; };
  const auto v_of = [&](cv::Point2d p) { return mostly_horizontal ? p.y : p.x; };
  const double u0 = u_of(line.p0), u1 = u_of(line.p1);
  const double v0 = v_of(line.p0);
  const double slope = (v_of(line.p1) - v0) / (u1 - u0);
  // Distances across the line are the profile's distances times this.
  const double across = 1.0 / std::sqrt(1.0 + slope * slope);
  const int reach =
      std::clamp(static_cast<int>(std::ceil(options.search_px / across)), 1, kMaxReach);
  const int u_size = mostly_horizontal ? gray.cols : gray.rows;
  const int v_size = mostly_horizontal ? gray.rows : gray.cols;
  const std::ptrdiff_t u_step = mostly_horizontal ? 1 : static_cast<std::ptrdiff_t>(gray.step[0]);
  const std::ptrdiff_t v_step = mostly_horizontal ? static_cast<std::ptrdiff_t>(gray.step[0]) : 1;
  const int u_first = std::max(0, static_cast<int>(std::ceil(std::min(u0, u1))) + 1);
  const int u_last = std::min(u_size - 1, static_cast<int>(std::floor(std::max(u0, u1))) - 1);
  Moments pos, neg;
  int samples = 0;
  const std::uint8_t* base = gray.ptr<std::uint8_t>(0);
  const std::uint8_t* const end = base + gray.step[0] * static_cast<std::size_t>(gray.rows - 1) +
                                  static_cast<std::size_t>(gray.cols);
  for (int u = u_first; u <= u_last; ++u) {
    ++samples;
    const double v_line = v0 + slope * (u - u0);
    // Profile from vc - reach - 1 to vc + reach + 1 (vc: v_line rounded, halves away from 0),
    // the derivative from -reach to reach: skipped unless it lies inside the image.
    if (!(v_line >= reach + 0.5 && v_line < v_size - reach - 1.5)) continue;
    // std::lround's answer for such a v_line, without a call (a tenth of this loop's time).
    const int vc = static_cast<int>(v_line + 0.5);
    const std::uint8_t* p = base + u * u_step + (vc - reach - 1) * v_step;
    const int m = 2 * reach + 3;
    const ProfilePeak peak = Strongest(p, v_step, m, end);
    const int best = peak.at, best_abs = peak.step;
    const auto profile = [&](int k) { return static_cast<int>(p[k * v_step]); };
    // A peak counts only strictly inside the profile, where it is a local maximum.
    if (best <= 1 || best >= m - 2 || best_abs < options.min_contrast) continue;
    const int g0 = std::abs(profile(best) - profile(best - 2));
    const int g2 = std::abs(profile(best + 2) - profile(best));
    const int curve = g0 - 2 * best_abs + g2;
    const double delta =
        curve < 0 ? std::clamp(0.5 * static_cast<double>(g0 - g2) / curve, -0.5, 0.5) : 0.0;
    const double dv = vc - reach - 1 + best + delta - v_line;  // Off the coarse line.
    const bool rising = profile(best + 1) > profile(best - 1);
    (rising ? pos : neg).Add(u - u0, dv, best_abs);
  }
  const Moments& fit = pos.w >= neg.w ? pos : neg;
  if (samples == 0 || fit.n < 3 || fit.n < options.min_support * samples) return false;
  // dv = alpha + beta (u - u0), fitted by weighted least squares.
  const double det = fit.w * fit.wtt - fit.wt * fit.wt;
  if (!(det > 1e-9 * fit.w * fit.w)) return false;
  const double beta = (fit.w * fit.wts - fit.wt * fit.ws) / det;
  const double alpha = (fit.ws - beta * fit.wt) / fit.w;
  const double dv0 = alpha, dv1 = alpha + beta * (u1 - u0);
  if (std::abs(dv0) * across > options.max_shift_px ||
      std::abs(dv1) * across > options.max_shift_px) {
    return false;
  }
  const auto at = [&](double u, double dv) {
    const double v = v0 + slope * (u - u0) + dv;
    return mostly_horizontal ? cv::Point2d(u, v) : cv::Point2d(v, u);
  };
  // The old end points projected on the refined line.
  const cv::Point2d q0 = at(u0, dv0), q1 = at(u1, dv1);
  const cv::Point2d e = (q1 - q0) / std::sqrt((q1 - q0).dot(q1 - q0));
  ImageLine refined =
      ImageLine::FromSegment(q0 + e * (line.p0 - q0).dot(e), q0 + e * (line.p1 - q0).dot(e));
  refined.strength = line.strength;
  refined.use = line.use;
  refined.inlier = line.inlier;
  line = refined;
  return true;
}

}  // namespace idog::nav
