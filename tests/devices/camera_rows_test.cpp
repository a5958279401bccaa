// The simulated camera's row work (devices/sim/camera_rows.hpp) against the one-column-at-a-time
// arithmetic it stands for: the resampling (sixteen pixels at a time with AVX2 where the CPU has
// it) and the floor's runs must give the same pixels to the bit.
#include "devices/sim/camera_rows.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace idog::devices::sim {
namespace {

// One pixel of the tilted row, as the camera made it before the row work had its own file.
std::uint8_t Bilinear(const std::vector<std::uint8_t>& in, std::int64_t x) {
  const auto i = static_cast<std::size_t>(x >> 16);
  const auto wt = static_cast<std::uint32_t>(x & 0xFFFF);
  return static_cast<std::uint8_t>((in[i] * (65536u - wt) + in[i + 1] * wt + 32768u) >> 16);
}

TEST(CameraRows, ResamplingARowGivesEveryPixelTheBilinearFormulaGives) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pixel(0, 255);
  // Level rows a little wider than the tilted one, as the camera's are (3 degrees of tilt), and
  // steps either side of one pixel; the last pixels reach the row's last pair, where a 16-byte
  // load would read past the row.
  for (const int in_cols : {650, 671, 700}) {
    std::vector<std::uint8_t> in(static_cast<std::size_t>(in_cols));
    for (std::uint8_t& p : in) p = static_cast<std::uint8_t>(pixel(rng));
    // (1.5 is the widest step the AVX2 path takes, 1.6 goes one pixel at a time.)
    for (const double scale : {0.95, 0.999, 1.0, 1.013, 1.03, 1.2, 1.5, 1.6}) {
      // (A row as long as the step lets the level row hold: 640, or fewer at the wide steps.)
      const int n = std::min(640, static_cast<int>((in_cols - 2) / scale));
      const auto dx = static_cast<std::int64_t>(std::llround(scale * 65536.0));
      // From the row's start to as far right as the last pixel may go (i + 1 < in_cols).
      const std::int64_t last_x0 = (static_cast<std::int64_t>(in_cols) - 2) * 65536 - (n - 1) * dx;
      for (const std::int64_t x0 : {std::int64_t{0}, std::int64_t{12345}, last_x0 / 2, last_x0}) {
        if (x0 < 0 || x0 > last_x0) continue;  // Past the row's end: not a row the camera makes.
        std::vector<std::uint8_t> out(static_cast<std::size_t>(n), 0);
        ResampleRow(in.data(), in_cols, out.data(), n, x0, dx);
        for (int u = 0; u < n; ++u) {
          ASSERT_EQ(out[static_cast<std::size_t>(u)], Bilinear(in, x0 + u * dx))
              << "in_cols " << in_cols << ", scale " << scale << ", x0 " << x0 << ", u " << u;
        }
      }
    }
  }
}

TEST(CameraRows, PlaceOnGridAgreesWithTheGridTests) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> value(-40.0, 40.0);
  std::vector<double> values = {0.0, -0.0, 0.6, -0.6, 1.2, 0.012, 0.588, -0.012, 3.0, -1.5};
  for (int k = 0; k < 20000; ++k) values.push_back(value(rng));
  for (const double v : values) {
    for (const auto& [period, band] : {std::pair{0.6, 0.012}, std::pair{3.0, 0.3}}) {
      const double per = 1 / period;
      const GridPlace g = PlaceOnGrid(v, period, per, band);
      EXPECT_EQ(g.cell, Floor(v * per)) << v;
      EXPECT_EQ(g.phase != 1, FromGrid(v, period, per) < band) << v;
      EXPECT_EQ(g.cell, std::floor(v * per)) << v;
    }
  }
}

TEST(CameraRows, EveryRunOfARowIsShadedOnceAndWhole) {
  // Along a row the floor's point moves steadily: its tile and seam phase change only forward.
  // Each row is cut into runs with no guess at their ends, with the camera's (where the point
  // crosses the grid), and with guesses that are wrong on purpose (before, at and past the end).
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> wild(-5, 720);
  for (const double step : {0.0, 0.0031, -0.0047, 0.021, 0.35, -0.35}) {
    const int cols = 700;
    const double v0 = -1.234;
    const auto key_of = [&](int u) { return PlaceOnGrid(v0 + step * u, 0.6, 1 / 0.6, 0.012); };
    for (int guessing = 0; guessing < 3; ++guessing) {
      std::vector<int> times(cols, 0);
      int next = 0, guessed_right = 0, runs = 0;
      const auto guess = [&](int u, const GridPlace& key) {
        if (guessing == 0) return 0;
        if (guessing == 2) return wild(rng);
        const int g = RunEnd(u, cols, GridExit(v0, step, key, 0.6, 0.012));
        EXPECT_GT(g, u);
        EXPECT_LE(g, cols);
        return g;
      };
      ForEachRun(0, cols, key_of, guess, [&](int from, int to, const GridPlace& key) {
        ASSERT_EQ(from, next) << "step " << step;  // In order, no gap.
        ASSERT_LT(from, to);
        for (int u = from; u < to; ++u) {
          ++times[static_cast<std::size_t>(u)];
          ASSERT_EQ(key_of(u), key) << "step " << step << ", u " << u;
        }
        // Whole: the columns either side hold other values.
        if (to < cols) {
          ASSERT_FALSE(key_of(to) == key) << "step " << step << ", u " << to;
        }
        ++runs;
        if (guessing == 1 && RunEnd(from, cols, GridExit(v0, step, key, 0.6, 0.012)) == to) {
          ++guessed_right;
        }
        next = to;
      });
      EXPECT_EQ(next, cols);
      for (int u = 0; u < cols; ++u) EXPECT_EQ(times[static_cast<std::size_t>(u)], 1) << u;
      // The crossing is the run's end but where rounding puts it a column off.
      if (guessing == 1) {
        EXPECT_GE(guessed_right, runs - 1) << "step " << step;
      }
    }
  }
}

TEST(CameraRows, OnlyWhereNoWallStandsIsCopied) {
  const int cols = 37;
  std::vector<int> first(cols), last(cols);
  for (int u = 0; u < cols; ++u) {
    first[static_cast<std::size_t>(u)] = u % 5 == 0 ? 480 : 100 + u;  // Every fifth: no wall.
    last[static_cast<std::size_t>(u)] = u % 5 == 0 ? -1 : 200 + u;
  }
  std::vector<std::uint8_t> open(cols), shaded(cols, 77), row(cols, 9);
  const int v = 150;
  OpenRow(first.data(), last.data(), v, cols, open.data());
  CopyWhereOpen(open.data(), shaded.data(), 3, cols, row.data());
  for (int u = 0; u < cols; ++u) {
    const bool is_open = u % 5 == 0 || v < 100 + u;
    EXPECT_EQ(open[static_cast<std::size_t>(u)], is_open ? 1 : 0) << u;
    EXPECT_EQ(row[static_cast<std::size_t>(u)], is_open && u >= 3 ? 77 : 9) << u;
  }
}

// The plain walls drawn a row at a time give the frame the walls drawn down each column gave:
// face over rows first .. split - 1, baseboard over split .. last, nothing where first > last
// (no plain wall there: another wall, or none), the rest of each row as it was. Columns of odd
// counts, so that the vector loop's tail is reached.
TEST(CameraRows, PlainWallsDrawnByRowsAreThoseDrawnByColumns) {
  std::mt19937 rng(4);
  for (const int cols : {1, 15, 31, 33, 700, 703}) {
    const int rows = 480;
    std::vector<std::int16_t> first(cols), split(cols), last(cols);
    std::vector<std::uint8_t> face(cols), base(cols);
    for (int u = 0; u < cols; ++u) {
      const auto k = static_cast<std::size_t>(u);
      int f = static_cast<int>(rng() % (rows + 1)), l = static_cast<int>(rng() % (rows + 1)) - 1;
      if (u % 7 == 3) f = rows, l = -1;  // None.
      const int sp = f <= l ? f + static_cast<int>(rng() % static_cast<unsigned>(l - f + 2)) : 0;
      first[k] = static_cast<std::int16_t>(f);
      split[k] = static_cast<std::int16_t>(sp);
      last[k] = static_cast<std::int16_t>(l);
      face[k] = static_cast<std::uint8_t>(rng());
      base[k] = static_cast<std::uint8_t>(rng());
    }
    std::vector<std::uint8_t> background(static_cast<std::size_t>(rows * cols));
    for (auto& b : background) b = static_cast<std::uint8_t>(rng());
    std::vector<std::uint8_t> by_columns = background, by_rows = background;
    for (int u = 0; u < cols; ++u) {
      const auto k = static_cast<std::size_t>(u);
      for (int v = first[k]; v < split[k]; ++v) by_columns[v * cols + k] = face[k];
      for (int v = std::max<int>(split[k], first[k]); v <= last[k]; ++v) {
        by_columns[v * cols + k] = base[k];
      }
    }
    for (int v = 0; v < rows; ++v) {
      PlainWallRow(first.data(), split.data(), last.data(), face.data(), base.data(), v, cols,
                   by_rows.data() + static_cast<std::size_t>(v * cols));
    }
    EXPECT_EQ(by_rows, by_columns) << cols << " columns";
    EXPECT_NE(by_rows, background);
  }
}

}  // namespace
}  // namespace idog::devices::sim
