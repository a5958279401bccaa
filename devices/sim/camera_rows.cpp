#include "devices/sim/camera_rows.hpp"

#include <cstddef>

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define IDOG_RESAMPLE_AVX2 1
#endif

#include "nav_core/vector_clones.hpp"  // The per-row passes are written to be vectorised.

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
// The same, eight pixels at a time with AVX2 (issue 13: the row's gathers were a tenth of
// idog sim): each gather reads in[i .. i + 3], so it goes only as far as that stays in the row
// (`in_cols` bytes); returns how many pixels it made (ResampleRowFrom makes the rest). The
// same integers as ResampleRowFrom: every product and sum fits 32 bits.
__attribute__((target("avx2"))) int ResampleRowAvx2(const std::uint8_t* in, int in_cols,
                                                    std::uint8_t* out, int n, std::int64_t x0,
                                                    std::int64_t dx) {
  if (x0 < 0 || dx <= 0 || dx > (1 << 20) || x0 + n * dx >= (std::int64_t{1} << 31)) return 0;
  const __m256i lanes = _mm256_mullo_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
                                           _mm256_set1_epi32(static_cast<int>(dx)));
  const __m256i low16 = _mm256_set1_epi32(0xFFFF), byte = _mm256_set1_epi32(0xFF);
  const __m256i one = _mm256_set1_epi32(65536), half = _mm256_set1_epi32(32768);
  // Byte 0 of each 32-bit result to the front of its 128-bit half, then both halves together.
  const __m256i pick =
      _mm256_setr_epi8(0, 4, 8, 12, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 0, 4, 8, 12, -1,
                       -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
  const __m256i join = _mm256_setr_epi32(0, 4, 0, 0, 0, 0, 0, 0);
  int u = 0;
  for (; u + 8 <= n; u += 8) {
    const std::int64_t first = x0 + u * dx;
    if (((first + 7 * dx) >> 16) + 3 >= in_cols) break;
    const __m256i x = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(first)), lanes);
    const __m256i i = _mm256_srli_epi32(x, 16);
    const __m256i wt = _mm256_and_si256(x, low16);
    const __m256i g = _mm256_i32gather_epi32(reinterpret_cast<const int*>(in), i, 1);
    const __m256i a = _mm256_and_si256(g, byte);
    const __m256i b = _mm256_and_si256(_mm256_srli_epi32(g, 8), byte);
    __m256i r = _mm256_add_epi32(_mm256_mullo_epi32(a, _mm256_sub_epi32(one, wt)),
                                 _mm256_mullo_epi32(b, wt));
    r = _mm256_srli_epi32(_mm256_add_epi32(r, half), 16);
    const __m256i packed = _mm256_permutevar8x32_epi32(_mm256_shuffle_epi8(r, pick), join);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out + u), _mm256_castsi256_si128(packed));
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
