#include "devices/sim/camera_rows.hpp"

#include <cstddef>

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define IDOG_RESAMPLE_AVX2 1
#endif

#include "nav_core/vision/kernels/vector_clones.hpp"  // The per-row passes are written to be vectorised.

namespace idog::devices::sim {

// Both without a branch, so that the compiler vectorises them.
IDOG_VECTOR_CLONES void OpenRow(const int* __restrict first, const int* __restrict last, int v,
                                int cols, std::uint8_t* __restrict open) {
  for (int u = 0; u < cols; ++u) {
    open[u] = static_cast<std::uint8_t>((v < first[u]) | (v > last[u]));
  }
}

IDOG_VECTOR_CLONES void CopyWhereOpen(const std::uint8_t* __restrict open,
                                      const std::uint8_t* __restrict shaded, int from, int to,
                                      std::uint8_t* __restrict row) {
  for (int u = from; u < to; ++u) {
    const auto m = static_cast<std::uint8_t>(-open[u]);
    row[u] = static_cast<std::uint8_t>((shaded[u] & m) | (row[u] & ~m));
  }
}

IDOG_VECTOR_CLONES void PlainWallRow(const std::int16_t* __restrict first,
                                     const std::int16_t* __restrict split,
                                     const std::int16_t* __restrict last,
                                     const std::uint8_t* __restrict face,
                                     const std::uint8_t* __restrict baseboard, int v, int cols,
                                     std::uint8_t* __restrict row) {
  const auto at = static_cast<std::int16_t>(v);
  for (int u = 0; u < cols; ++u) {
    const auto on = static_cast<std::uint8_t>(-((first[u] <= at) & (at <= last[u])));
    const auto upper = static_cast<std::uint8_t>(-(at < split[u]));
    const auto wall = static_cast<std::uint8_t>((face[u] & upper) | (baseboard[u] & ~upper));
    row[u] = static_cast<std::uint8_t>((wall & on) | (row[u] & ~on));
  }
}

namespace {

// ResampleRow, one pixel at a time, for u in [from, n).
void ResampleRowFrom(const std::uint8_t* in, std::uint8_t* out, int from, int n, std::int64_t x0,
                     std::int64_t dx) {
  std::int64_t x = x0 + from * dx;
  for (int u = from; u < n; ++u, x += dx) {
    const auto i = static_cast<std::size_t>(x >> 16);
    const auto wt = static_cast<std::uint32_t>(x & 0xFFFF);
    out[u] = static_cast<std::uint8_t>((in[i] * (65536u - wt) + in[i + 1] * wt + 32768u) >> 16);
  }
}

#ifdef IDOG_RESAMPLE_AVX2
// Eight pixels of ResampleRow from x = first on (AVX2), as 32-bit lanes: in[i] and in[i + 1] of
// all eight lie in the 16 bytes from in[first >> 16] on (7 dx + 1 < 15 pixels while dx is at
// most 1.5 pixels), so one load and two byte shuffles fetch them, not a gather (issue 13: the
// gathers were a tenth of idog sim, and this takes a third of their time). The same integers
// as ResampleRowFrom: a (65536 - wt) + b wt = a 65536 + (b - a) wt, in 32 bits.
__attribute__((target("avx2"))) inline __m256i ResampleEight(const std::uint8_t* in,
                                                             std::int64_t first, __m256i lanes) {
  const int base = static_cast<int>(first >> 16);
  const __m256i bytes =
      _mm256_broadcastsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in + base)));
  const __m256i x = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(first)), lanes);
  const __m256i wt = _mm256_and_si256(x, _mm256_set1_epi32(0xFFFF));
  // Each lane's byte 0 picks in[i] (i - base of the 16 loaded); bytes 1..3 (0x80) give zeros.
  const __m256i pick_a =
      _mm256_or_si256(_mm256_sub_epi32(_mm256_srli_epi32(x, 16), _mm256_set1_epi32(base)),
                      _mm256_set1_epi32(static_cast<int>(0x80808000u)));
  const __m256i a = _mm256_shuffle_epi8(bytes, pick_a);
  const __m256i b = _mm256_shuffle_epi8(bytes, _mm256_add_epi32(pick_a, _mm256_set1_epi32(1)));
  const __m256i r =
      _mm256_add_epi32(_mm256_slli_epi32(a, 16), _mm256_mullo_epi32(_mm256_sub_epi32(b, a), wt));
  return _mm256_srli_epi32(_mm256_add_epi32(r, _mm256_set1_epi32(32768)), 16);
}

// ResampleRow sixteen pixels at a time, as far as the 16-byte loads stay in the row (`in_cols`
// bytes); returns how many pixels it made (ResampleRowFrom makes the rest).
__attribute__((target("avx2"))) int ResampleRowAvx2(const std::uint8_t* in, int in_cols,
                                                    std::uint8_t* out, int n, std::int64_t x0,
                                                    std::int64_t dx) {
  if (x0 < 0 || dx <= 0 || dx > (3 << 15) || x0 + n * dx >= (std::int64_t{1} << 31)) return 0;
  const __m256i lanes = _mm256_mullo_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
                                           _mm256_set1_epi32(static_cast<int>(dx)));
  // After the packs, 32-bit word k of each half holds four results: half 0 has pixels 0..3
  // (word 0) and 8..11 (word 1), half 1 pixels 4..7 and 12..15: words 0, 4, 1, 5 in order.
  const __m256i order = _mm256_setr_epi32(0, 4, 1, 5, 0, 0, 0, 0);
  int u = 0;
  for (; u + 16 <= n; u += 16) {
    const std::int64_t first = x0 + u * dx;
    if (((first + 8 * dx) >> 16) + 16 > in_cols) break;
    const __m256i lo = ResampleEight(in, first, lanes);
    const __m256i hi = ResampleEight(in, first + 8 * dx, lanes);
    const __m256i words = _mm256_packus_epi32(lo, hi);
    const __m256i packed = _mm256_packus_epi16(words, words);
    const __m256i ordered = _mm256_permutevar8x32_epi32(packed, order);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + u), _mm256_castsi256_si128(ordered));
  }
  return u;
}
#endif
}  // namespace

void ResampleRow(const std::uint8_t* in, int in_cols, std::uint8_t* out, int n, std::int64_t x0,
                 std::int64_t dx) {
  int done = 0;
#ifdef IDOG_RESAMPLE_AVX2
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) done = ResampleRowAvx2(in, in_cols, out, n, x0, dx);
#else
  (void)in_cols;
#endif
  ResampleRowFrom(in, out, done, n, x0, dx);
}

}  // namespace idog::devices::sim
