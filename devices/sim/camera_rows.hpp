// The simulated camera's work along one row (issue 13), apart so that it is tested on its own:
// the floor's grid (Floor, FromGrid, PlaceOnGrid), the runs a row is shaded in (ForEachRun), the
// masks of where no wall stands (OpenRow, CopyWhereOpen), the plain walls (PlainWallRow), and the
// tilted camera's resampling of a row (ResampleRow, sixteen pixels at a time with AVX2 where the
// CPU has it). Each gives, to the bit, what a loop over the columns one at a time gives.
#pragma once

#include <algorithm>
#include <cstdint>

namespace idog::devices::sim {

// floor(v) for |v| < 2^62, inline (without SSE4.1 std::floor is a library call, and the floor
// texture takes a few per pixel).
inline double Floor(double v) {
  const auto i = static_cast<std::int64_t>(v);
  return static_cast<double>(v < static_cast<double>(i) ? i - 1 : i);
}

// Distance of v from the nearest multiple of `period` (1 / period given too: no division).
inline double FromGrid(double v, double period, double per) {
  const double m = v - period * Floor(v * per);
  return std::min(m, period - m);
}
inline double FromGrid(double v, double period) { return FromGrid(v, period, 1.0 / period); }

// Where v lies in its cell of a grid of `period` (its cell's index, and 0 within `band` of the
// cell's low edge, 2 within it of the high edge, else 1), by the same arithmetic as
// FromGrid(v, period, per) < band: along a row of the floor, v grows (or falls) steadily with the
// column, so that each (cell, phase) holds over one run of columns.
struct GridPlace {
  double cell;
  int phase;
  bool operator==(const GridPlace&) const = default;
};
inline GridPlace PlaceOnGrid(double v, double period, double per, double band) {
  const double cell = Floor(v * per);
  const double m = v - period * cell;
  return {cell, m < band ? 0 : period - m < band ? 2 : 1};
}

// Where v0 + step u leaves the (cell, phase) `at` of PlaceOnGrid(., period, 1 / period, band)
// it is in, going the way step goes: the real u of the edge it meets next (infinity for step 0).
// A guess for ForEachRun, which checks it.
inline double GridExit(double v0, double step, const GridPlace& at, double period, double band) {
  if (step == 0.0) return 1e300;
  const double low = at.cell * period;
  const double edge = step > 0 ? low + (at.phase == 0   ? band
                                        : at.phase == 1 ? period - band
                                                        : period)
                               : low + (at.phase == 0   ? 0.0
                                        : at.phase == 1 ? band
                                                        : period - band);
  return (edge - v0) / step;
}

// The first column past u_exit, in (u, end]: GridExit's crossing as a guess at a run's end.
inline int RunEnd(int u, int end, double u_exit) {
  if (!(u_exit < end)) return end;  // Infinity too.
  if (!(u_exit > u)) return u + 1;
  return static_cast<int>(-Floor(-u_exit));
}

// Calls shade(from, to, key) for each run of columns [from, to) of [begin, end) over which
// key_of(column) holds one value, in order. Each value must hold over one run only (then a
// run's end is found by galloping and bisection: a few tests a run, not one a column). With
// guess_end(u, key), a guess at the end of the run that starts at u (any value; the floor's
// comes from where its point crosses the grid), the guess is tested first, and where it is
// right (almost always) two tests find the run; where it is wrong, the search goes on from it
// (a guess of 0 is no guess).
template <typename KeyOf, typename GuessEnd, typename Shade>
void ForEachRun(int begin, int end, const KeyOf& key_of, const GuessEnd& guess_end,
                const Shade& shade) {
  int u = begin;
  while (u < end) {
    const auto key = key_of(u);
    int same = u, differs = end;  // key_of(same) == key; the run ends at or before `differs`.
    const int guess = guess_end(u, key);
    if (guess > u + 1 && guess <= end) {
      if (key_of(guess - 1) == key) {
        same = guess - 1;
        if (guess < end) {
          if (key_of(guess) == key) {
            same = guess;
          } else {
            differs = guess;
          }
        }
      } else {
        differs = guess - 1;
      }
    }
    for (int step = 1; same + step < differs; step *= 2) {
      if (!(key_of(same + step) == key)) {
        differs = same + step;
        break;
      }
      same += step;
    }
    while (differs - same > 1) {
      const int mid = same + (differs - same) / 2;
      if (key_of(mid) == key) {
        same = mid;
      } else {
        differs = mid;
      }
    }
    shade(u, differs, key);
    u = differs;
  }
}

// Which columns of level row v show the floor or ceiling (open[u] = 1): those whose wall covers
// rows first[u] .. last[u] without v (none when first > last).
void OpenRow(const int* first, const int* last, int v, int cols, std::uint8_t* open);

// The plain walls' pixels of level row v: face[u] on rows first[u] .. split[u] - 1, baseboard[u]
// on rows split[u] .. last[u] (none when first > last); the row's other pixels stay. Drawn a row
// at a time (issue 13: written down each column, a byte a row apart, they were a fifteenth of
// idog sim's time on a floor plan).
void PlainWallRow(const std::int16_t* first, const std::int16_t* split, const std::int16_t* last,
                  const std::uint8_t* face, const std::uint8_t* baseboard, int v, int cols,
                  std::uint8_t* row);

// row[u] = shaded[u] where open[u] is 1 (0 elsewhere: the row's pixel stays), u in [from, to).
void CopyWhereOpen(const std::uint8_t* open, const std::uint8_t* shaded, int from, int to,
                   std::uint8_t* row);

// One row of the tilted image from a row of the level one (`in`, in_cols pixels): out[u],
// u in [0, n), bilinear between in[i] and in[i + 1] at x = x0 + u dx in 16.16 fixed point
// (i = x >> 16, which must stay below in_cols - 1), rounded.
void ResampleRow(const std::uint8_t* in, int in_cols, std::uint8_t* out, int n, std::int64_t x0,
                 std::int64_t dx);

}  // namespace idog::devices::sim
