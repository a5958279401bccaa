#include "nav_core/vision/kernels/gray_bgr.hpp"

#include <cstdint>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define IDOG_GRAY_AVX2 1
#endif

namespace idog::nav {
namespace {

constexpr std::uint32_t kBlue = 3735, kGreen = 19235, kRed = 9798;  // 15 fractional bits.
constexpr int kShift = 15;

inline std::uint8_t GrayOf(const std::uint8_t* p) {
  return static_cast<std::uint8_t>(
      (p[0] * kBlue + p[1] * kGreen + p[2] * kRed + (1u << (kShift - 1))) >> kShift);
}

#ifdef IDOG_GRAY_AVX2
// Pixels [0, n) of one row; returns how many it made (a multiple of 16; the rest are the
// caller's). Each step reads 52 bytes from its first pixel on, so it stops while that fits.
__attribute__((target("avx2"))) int RowAvx2(const std::uint8_t* s, int n, std::uint8_t* d) {
  // Per 128-bit lane of 12 bytes (four pixels): (B, G) as two 16-bit lanes, R as a 32-bit one.
  const __m256i pick_bg = _mm256_setr_epi8(0, -1, 1, -1, 3, -1, 4, -1, 6, -1, 7, -1, 9, -1, 10, -1,
                                           0, -1, 1, -1, 3, -1, 4, -1, 6, -1, 7, -1, 9, -1, 10, -1);
  const __m256i pick_r =
      _mm256_setr_epi8(2, -1, -1, -1, 5, -1, -1, -1, 8, -1, -1, -1, 11, -1, -1, -1, 2, -1, -1, -1,
                       5, -1, -1, -1, 8, -1, -1, -1, 11, -1, -1, -1);
  const __m256i blue_green = _mm256_set1_epi32(static_cast<int>((kGreen << 16) | kBlue));
  const __m256i red = _mm256_set1_epi32(static_cast<int>(kRed));
  const __m256i half = _mm256_set1_epi32(1 << (kShift - 1));
  // Four pixels of each lane come in the order 0-3 | 4-7 (first half), 8-11 | 12-15 (second):
  // packing gives 0-3, 8-11 | 4-7, 12-15, which this puts back in order.
  const __m256i order = _mm256_setr_epi32(0, 4, 1, 5, 0, 0, 0, 0);
  int i = 0;
  for (; i + 16 <= n && 3 * i + 52 <= 3 * n; i += 16) {
    const std::uint8_t* p = s + 3 * i;
    __m256i sums[2];
    for (int h = 0; h < 2; ++h) {
      const __m256i v = _mm256_inserti128_si256(
          _mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 24 * h))),
          _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 24 * h + 12)), 1);
      const __m256i bg = _mm256_madd_epi16(_mm256_shuffle_epi8(v, pick_bg), blue_green);
      const __m256i r = _mm256_mullo_epi32(_mm256_shuffle_epi8(v, pick_r), red);
      sums[h] = _mm256_srli_epi32(_mm256_add_epi32(_mm256_add_epi32(bg, r), half), kShift);
    }
    const __m256i words = _mm256_packus_epi32(sums[0], sums[1]);
    const __m256i bytes = _mm256_permutevar8x32_epi32(_mm256_packus_epi16(words, words), order);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(d + i), _mm256_castsi256_si128(bytes));
  }
  return i;
}
#endif

}  // namespace

void BgrToGray8(const cv::Mat& bgr, cv::Mat& gray) {
  CV_Assert(bgr.type() == CV_8UC3);
#ifdef IDOG_GRAY_AVX2
  static const bool avx2 = __builtin_cpu_supports("avx2");
#else
  constexpr bool avx2 = false;
#endif
  if (!avx2) {
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    return;
  }
  gray.create(bgr.size(), CV_8UC1);
  // A continuous frame is one long row: one tail, not one a row.
  const bool one_row = bgr.isContinuous() && gray.isContinuous();
  const int rows = one_row ? 1 : bgr.rows;
  const int cols = one_row ? bgr.rows * bgr.cols : bgr.cols;
  for (int y = 0; y < rows; ++y) {
    const std::uint8_t* s = bgr.ptr<std::uint8_t>(y);
    std::uint8_t* d = gray.ptr<std::uint8_t>(y);
    int x = 0;
#ifdef IDOG_GRAY_AVX2
    x = RowAvx2(s, cols, d);
#endif
    for (; x < cols; ++x) d[x] = GrayOf(s + 3 * x);
  }
}

}  // namespace idog::nav
