#include "nav_core/laser/scan_filters.hpp"

#include <algorithm>
#include <cmath>

namespace idog::nav {
namespace {

template <typename Reduce>
LaserScan Filter(const LaserScan& scan, int window, Reduce reduce) {
  LaserScan out = scan;
  const int half = std::max(0, window / 2);
  const int n = static_cast<int>(scan.ranges_mm.size());
  std::vector<std::uint16_t> values;
  values.reserve(static_cast<std::size_t>(2 * half + 1));
  for (int i = 0; i < n; ++i) {
    if (!scan.Valid(i)) continue;  // An error code stays one: there is nothing there to smooth.
    values.clear();
    for (int j = std::max(0, i - half); j <= std::min(n - 1, i + half); ++j) {
      if (scan.Valid(j)) values.push_back(scan.ranges_mm[j]);
    }
    out.ranges_mm[i] = reduce(values);
  }
  return out;
}

}  // namespace

LaserScan MovingAverage(const LaserScan& scan, int window) {
  return Filter(scan, window, [](const std::vector<std::uint16_t>& v) {
    double sum = 0;
    for (auto x : v) sum += x;
    return static_cast<std::uint16_t>(std::lround(sum / static_cast<double>(v.size())));
  });
}

LaserScan MovingMedian(const LaserScan& scan, int window) {
  return Filter(scan, window, [](std::vector<std::uint16_t> v) {
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    if (v.size() % 2 == 1) return *mid;
    const auto lo = *std::max_element(v.begin(), mid);
    return static_cast<std::uint16_t>((lo + *mid + 1) / 2);
  });
}

}  // namespace idog::nav
