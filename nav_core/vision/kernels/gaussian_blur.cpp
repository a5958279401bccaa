#include "nav_core/vision/kernels/gaussian_blur.hpp"

#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "nav_core/vision/kernels/vector_clones.hpp"

namespace idog::nav {
namespace {

// BORDER_REFLECT_101 for an index at most one side's length outside [0, n).
int Reflect101(int i, int n) {
  if (i < 0) return -i;
  if (i >= n) return 2 * (n - 1) - i;
  return i;
}

// One row's horizontal sums, 8 fractional bits, exact in 16 (255 x 256 at most). `s` is
// readable from -r to cols - 1 + r: the caller gives a row padded by reflection.
IDOG_VECTOR_CLONES void HorizontalRow(const std::uint8_t* __restrict s, int cols,
                                      const std::uint16_t* __restrict k, int taps,
                                      std::uint16_t* __restrict out) {
  const int r = taps / 2;
  if (taps == 5) {
    // The kernels in use (vision: sigma 1 over +-2 sigma; the simulated camera: sigma 0.7, as
    // OpenCV sizes it) have five taps: symmetric, so three products a pixel.
    const std::uint16_t k0 = k[0], k1 = k[1], k2 = k[2];
    for (int x = 0; x < cols; ++x) {
      out[x] = static_cast<std::uint16_t>(k0 * (s[x - 2] + s[x + 2]) + k1 * (s[x - 1] + s[x + 1]) +
                                          k2 * s[x]);
    }
    return;
  }
  for (int x = 0; x < cols; ++x) {
    unsigned sum = 0;
    for (int i = 0; i < taps; ++i) sum += unsigned{k[i]} * s[x - r + i];
    out[x] = static_cast<std::uint16_t>(sum);
  }
}

// One output row from the taps rows of horizontal sums around it: 16 fractional bits, exact in
// 32 (255 x 2^16 at most), rounded to the nearest once.
IDOG_VECTOR_CLONES void VerticalRow(const std::uint16_t* const* __restrict h, int cols,
                                    const std::uint16_t* __restrict k, int taps,
                                    std::uint8_t* __restrict out) {
  if (taps == 5) {
    // In 16-bit lanes, twice as many a vector: each sum split as 256 a + b (a, b < 256), so
    // that sum x k = 256 A + B with A = sum of k a and B = sum of k b, each at most 255 x 256
    // (k sums to 256). With A = 256 A1 + A0 and B = 256 B1 + B0, (256 A + B + 2^15) >> 16 is
    // A1 + ((A0 + B1 + 128) >> 8) exactly (B0 < 256 cannot carry).
    const std::uint16_t k0 = k[0], k1 = k[1], k2 = k[2];
    const std::uint16_t* __restrict h0 = h[0];
    const std::uint16_t* __restrict h1 = h[1];
    const std::uint16_t* __restrict h2 = h[2];
    const std::uint16_t* __restrict h3 = h[3];
    const std::uint16_t* __restrict h4 = h[4];
    for (int x = 0; x < cols; ++x) {
      const std::uint16_t a =
          static_cast<std::uint16_t>(k0 * ((h0[x] >> 8) + (h4[x] >> 8)) +
                                     k1 * ((h1[x] >> 8) + (h3[x] >> 8)) + k2 * (h2[x] >> 8));
      const std::uint16_t b =
          static_cast<std::uint16_t>(k0 * ((h0[x] & 255) + (h4[x] & 255)) +
                                     k1 * ((h1[x] & 255) + (h3[x] & 255)) + k2 * (h2[x] & 255));
      out[x] = static_cast<std::uint8_t>((a >> 8) + (((a & 255) + (b >> 8) + 128) >> 8));
    }
    return;
  }
  for (int x = 0; x < cols; ++x) {
    std::uint32_t sum = 0;
    for (int i = 0; i < taps; ++i) sum += std::uint32_t{k[i]} * h[i][x];
    out[x] = static_cast<std::uint8_t>((sum + (1u << 15)) >> 16);
  }
}

// The most taps the fast path takes (sigma up to 15 at +-2 sigma); more go to OpenCV.
constexpr int kMaxTaps = 63;

void KernelInto(int taps, double sigma_px, std::uint16_t* k) {
  double w[kMaxTaps];
  double sum = 0.0;
  const double scale = -0.5 / (sigma_px * sigma_px);
  for (int i = 0; i < taps; ++i) {
    const double x = i - (taps - 1) / 2;
    w[i] = std::exp(scale * x * x);
    sum += w[i];
  }
  // OpenCV's error diffusion (imgproc/src/smooth.dispatch.cpp): each outer weight rounded with
  // the last one's error carried in, mirrored, and the centre the rest of 256.
  const int half = taps / 2;
  double err = 0.0;
  int outer = 0;
  for (int i = 0; i < half; ++i) {
    const double v = w[i] / sum * 256.0 + err;
    const int q = cvRound(v);
    err = v - q;
    k[i] = k[taps - 1 - i] = static_cast<std::uint16_t>(q);
    outer += q;
  }
  k[half] = static_cast<std::uint16_t>(256 - 2 * outer);
}

}  // namespace

std::vector<std::uint16_t> GaussianKernelFixed8(int taps, double sigma_px) {
  CV_Assert(taps >= 1 && taps % 2 == 1 && taps <= kMaxTaps && sigma_px > 0.0);
  std::vector<std::uint16_t> k(static_cast<std::size_t>(taps));
  KernelInto(taps, sigma_px, k.data());
  return k;
}

void GaussianBlur8(const cv::Mat& src, cv::Mat& dst, int taps, double sigma_px,
                   std::vector<std::uint16_t>& rows) {
  CV_Assert(src.type() == CV_8UC1 && src.data != dst.data);
  if (src.rows < taps || src.cols < taps || taps > kMaxTaps || taps % 2 == 0 || !(sigma_px > 0.0) ||
      src.isSubmatrix()) {
    cv::GaussianBlur(src, dst, cv::Size(taps, taps), sigma_px, sigma_px);
    return;
  }
  std::uint16_t k[kMaxTaps];
  KernelInto(taps, sigma_px, k);
  const int r = taps / 2, cols = src.cols;
  const std::size_t width = static_cast<std::size_t>(cols);
  // A ring of taps rows of horizontal sums, then one padded source row. Output row y needs
  // source rows y - r .. y + r reflected, all among the last taps rows computed.
  const std::size_t padded = width + 2 * static_cast<std::size_t>(r);
  rows.resize(static_cast<std::size_t>(taps) * width + (padded + 1) / 2);
  std::uint8_t* const line = reinterpret_cast<std::uint8_t*>(rows.data() + taps * width) + r;
  const auto horizontal = [&](int y) {
    const std::uint8_t* s = src.ptr<std::uint8_t>(y);
    std::copy(s, s + cols, line);
    for (int i = 1; i <= r; ++i) {
      line[-i] = s[Reflect101(-i, cols)];
      line[cols - 1 + i] = s[Reflect101(cols - 1 + i, cols)];
    }
    HorizontalRow(line, cols, k, taps, rows.data() + (y % taps) * width);
  };
  dst.create(src.size(), CV_8UC1);
  const std::uint16_t* h[kMaxTaps];
  int done = 0;  // Source rows summed so far.
  for (int y = 0; y < src.rows; ++y) {
    for (; done < std::min(src.rows, y + r + 1); ++done) horizontal(done);
    for (int i = 0; i < taps; ++i) {
      h[i] = rows.data() + (Reflect101(y - r + i, src.rows) % taps) * width;
    }
    VerticalRow(h, cols, k, taps, dst.ptr<std::uint8_t>(y));
  }
}

}  // namespace idog::nav
