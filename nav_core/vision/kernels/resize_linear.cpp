#include "nav_core/vision/kernels/resize_linear.hpp"

#include <algorithm>
#include <cstring>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define IDOG_RESIZE_AVX2 1
#endif

#include "nav_core/vision/kernels/vector_clones.hpp"

namespace idog::nav {
namespace {

constexpr int kCoefBits = 11;  // OpenCV's INTER_RESIZE_COEF_BITS.
constexpr int kCoefScale = 1 << kCoefBits;
constexpr int kGroup = 8;  // Output columns a shuffle makes.

// OpenCV's source index and weights for each of `dst` outputs from `src` inputs (resizeGeneric_,
// INTER_LINEAR, fixed point); returns the first output whose right neighbour would be past the
// source's end (from there on the output is the last input, weight one).
int Coefficients(int src, int dst, std::int32_t* index, std::int16_t* weight) {
  const double scale = 1.0 / (static_cast<double>(dst) / src);
  int last = dst;
  for (int d = 0; d < dst; ++d) {
    float f = static_cast<float>((d + 0.5) * scale - 0.5);
    int s = cvFloor(f);
    f -= static_cast<float>(s);
    if (s < 0) {
      f = 0;
      s = 0;
    }
    if (s + 1 >= src) {
      last = std::min(last, d);
      if (s >= src - 1) {
        f = 0;
        s = src - 1;
      }
    }
    index[d] = s;
    weight[2 * d] = cv::saturate_cast<std::int16_t>((1.f - f) * kCoefScale);
    weight[2 * d + 1] = cv::saturate_cast<std::int16_t>(f * kCoefScale);
  }
  return last;
}

// One row's horizontal sums, one column at a time, for columns [from, to).
void HorizontalFrom(const std::uint8_t* s, const std::int32_t* index, const std::int16_t* weight,
                    int from, int to, int last, std::int32_t* out) {
  for (int x = from; x < to; ++x) {
    const std::uint8_t* p = s + index[x];
    out[x] = x < last ? p[0] * weight[2 * x] + p[1] * weight[2 * x + 1] : p[0] * kCoefScale;
  }
}

#ifdef IDOG_RESIZE_AVX2
// Eight columns a step: the two inputs of each (within 16 bytes of the group's first, as the
// caller checked) picked into 16-bit pairs by one shuffle, then times their weights and added in
// pairs (madd): a w0 + b w1, exact in 32 bits.
__attribute__((target("avx2"))) void HorizontalAvx2(const std::uint8_t* s,
                                                    const ResizeLinearBuffers& b, int groups,
                                                    std::int32_t* out) {
  const std::int16_t* weight = b.weights.data();
  const std::uint8_t* pick = b.shuffles.data();
  for (int g = 0; g < groups; ++g) {
    const int x = g * kGroup;
    if (!b.vector_group[static_cast<std::size_t>(g)]) continue;
    const __m256i bytes = _mm256_broadcastsi128_si256(
        _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + b.group_base[g])));
    const __m256i pairs = _mm256_shuffle_epi8(
        bytes, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pick + 32 * g)));
    const __m256i w = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(weight + 2 * x));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x), _mm256_madd_epi16(pairs, w));
  }
}
#endif

#ifdef IDOG_RESIZE_AVX2
// Sixteen sums shifted right by 4, in 16 bits (saturating, as OpenCV's pack; they fit).
__attribute__((target("avx2"))) inline __m256i Shifted16(const std::int32_t* h) {
  const __m256i lo = _mm256_srai_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(h)), 4);
  const __m256i hi =
      _mm256_srai_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(h + 8)), 4);
  return _mm256_packs_epi32(lo, hi);
}

// VerticalRow sixteen columns a step in 16-bit lanes, as OpenCV's vector loop does it (the sums
// shifted by 4 fit 16 bits: 255 x 2048 / 16); returns how many columns it made.
__attribute__((target("avx2"))) int VerticalAvx2(const std::int32_t* h0, const std::int32_t* h1,
                                                 int cols, std::int16_t b0, std::int16_t b1,
                                                 std::uint8_t* out) {
  const __m256i w0 = _mm256_set1_epi16(b0), w1 = _mm256_set1_epi16(b1);
  const __m256i two = _mm256_set1_epi16(2);
  // The packs work within each 128-bit half: 32-bit word k of the result holds columns
  // 0..3 (k = 0), 8..11 (1), 4..7 (4), 12..15 (5).
  const __m256i order = _mm256_setr_epi32(0, 4, 1, 5, 0, 0, 0, 0);
  int x = 0;
  for (; x + 16 <= cols; x += 16) {
    const __m256i v = _mm256_add_epi16(_mm256_mulhi_epi16(Shifted16(h0 + x), w0),
                                       _mm256_mulhi_epi16(Shifted16(h1 + x), w1));
    const __m256i r = _mm256_srai_epi16(_mm256_add_epi16(v, two), 2);
    const __m256i bytes = _mm256_packus_epi16(r, r);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x),
                     _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(bytes, order)));
  }
  return x;
}
#endif

// One output row from two rows of sums: OpenCV's vector arithmetic (VResizeLinearVec_32s8u).
IDOG_VECTOR_CLONES void VerticalRow(const std::int32_t* __restrict h0,
                                    const std::int32_t* __restrict h1, int cols, std::int32_t b0,
                                    std::int32_t b1, std::uint8_t* __restrict out) {
  for (int x = 0; x < cols; ++x) {
    const std::int32_t v = ((((h0[x] >> 4) * b0) >> 16) + (((h1[x] >> 4) * b1) >> 16) + 2) >> 2;
    out[x] = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
  }
}

}  // namespace

void ResizeLinear8(const cv::Mat& src, cv::Mat& dst, cv::Size size, ResizeLinearBuffers& b) {
  const int sw = src.cols, sh = src.rows, dw = size.width, dh = size.height;
  if (src.type() != CV_8UC1 || dw <= 0 || dh <= 0 || dw > sw || dh > sh || 2 * dw < sw ||
      2 * dh < sh || src.data == dst.data) {
    cv::resize(src, dst, size, 0, 0, cv::INTER_LINEAR);
    return;
  }
  b.columns.resize(static_cast<std::size_t>(dw));
  b.rows.resize(static_cast<std::size_t>(dh));
  b.weights.resize(2 * static_cast<std::size_t>(dw + dh));
  std::int16_t* const col_weight = b.weights.data();
  std::int16_t* const row_weight = b.weights.data() + 2 * dw;
  const int last = Coefficients(sw, dw, b.columns.data(), col_weight);
  Coefficients(sh, dh, b.rows.data(), row_weight);

  // The groups of eight columns the shuffle can make: both inputs of each within the 16 bytes
  // from the group's first input, those inside the row, and no column from `last` on.
  const int groups = dw / kGroup;
  b.vector_group.assign(static_cast<std::size_t>(groups), 0);
  b.group_base.resize(static_cast<std::size_t>(groups));
  b.shuffles.resize(32 * static_cast<std::size_t>(groups));
  bool any_vector = false;
#ifdef IDOG_RESIZE_AVX2
  static const bool avx2 = __builtin_cpu_supports("avx2");
  for (int g = 0; avx2 && g < groups; ++g) {
    const int x = g * kGroup;
    // The 16 bytes from the group's first input on, or the row's last 16 near its end.
    const int base = std::min(b.columns[static_cast<std::size_t>(x)], sw - 16);
    const int reach = b.columns[static_cast<std::size_t>(x + kGroup - 1)] + 1 - base;
    if (x + kGroup > last || base < 0 || reach > 15) continue;
    b.group_base[static_cast<std::size_t>(g)] = base;
    std::uint8_t* pick = b.shuffles.data() + 32 * g;
    for (int k = 0; k < kGroup; ++k) {
      // Column k's 32-bit lane (lanes 4..7 in the upper half, which holds the same 16 bytes):
      // its two inputs as 16-bit values, the high bytes zero (0x80 picks a zero).
      const auto i = static_cast<std::uint8_t>(b.columns[static_cast<std::size_t>(x + k)] - base);
      std::uint8_t* lane = pick + 4 * k;
      lane[0] = i;
      lane[1] = 0x80;
      lane[2] = static_cast<std::uint8_t>(i + 1);
      lane[3] = 0x80;
    }
    b.vector_group[static_cast<std::size_t>(g)] = 1;
    any_vector = true;
  }
#endif

  const std::size_t width = static_cast<std::size_t>(dw);
  b.sums.resize(2 * width);
  std::int32_t* slot[2] = {b.sums.data(), b.sums.data() + width};
  int held[2] = {-1, -1};  // The source row each slot holds.
  const auto sums_of = [&](int y, int keep) -> const std::int32_t* {
    for (int k = 0; k < 2; ++k) {
      if (held[k] == y) return slot[k];
    }
    const int k = held[0] == keep ? 1 : 0;
    const std::uint8_t* s = src.ptr<std::uint8_t>(y);
    std::int32_t* out = slot[k];
#ifdef IDOG_RESIZE_AVX2
    if (any_vector) {
      HorizontalAvx2(s, b, groups, out);
      for (int g = 0; g < groups; ++g) {
        if (!b.vector_group[static_cast<std::size_t>(g)]) {
          HorizontalFrom(s, b.columns.data(), col_weight, g * kGroup, (g + 1) * kGroup, last, out);
        }
      }
      HorizontalFrom(s, b.columns.data(), col_weight, groups * kGroup, dw, last, out);
    } else {
      HorizontalFrom(s, b.columns.data(), col_weight, 0, dw, last, out);
    }
#else
    HorizontalFrom(s, b.columns.data(), col_weight, 0, dw, last, out);
#endif
    held[k] = y;
    return out;
  };
  dst.create(dh, dw, CV_8UC1);
  for (int y = 0; y < dh; ++y) {
    const int y0 = b.rows[static_cast<std::size_t>(y)];
    const int y1 = std::min(y0 + 1, sh - 1);
    const std::int32_t* h0 = sums_of(y0, y1);
    const std::int32_t* h1 = sums_of(y1, y0);
    std::uint8_t* const out = dst.ptr<std::uint8_t>(y);
    int done = 0;
#ifdef IDOG_RESIZE_AVX2
    if (avx2) done = VerticalAvx2(h0, h1, dw, row_weight[2 * y], row_weight[2 * y + 1], out);
#endif
    VerticalRow(h0 + done, h1 + done, dw - done, row_weight[2 * y], row_weight[2 * y + 1],
                out + done);
  }
}

}  // namespace idog::nav
