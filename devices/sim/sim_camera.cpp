#include "devices/sim/sim_camera.hpp"

#include <numbers>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "devices/sim/camera_rows.hpp"
#include "nav_core/vision/kernels/gaussian_blur.hpp"

namespace idog::devices::sim {
namespace {

constexpr double kCameraRangeM = 40.0;  // Metres; a 0.5 m box there is 8 pixels wide.
constexpr double kFacadeHeightM = 9.0;
constexpr int kNoiseImages = 8;
constexpr int kNoiseMargin = 64;  // Pixels of noise image beyond the frame, for the offsets.
constexpr int kMaxInColumn = 16;  // Obstacles one column can show (nearest first).

// A repeatable hash of integers to [0, 1), for textures that stay put as the camera moves.
double Hash(std::int64_t a, std::int64_t b, std::uint64_t seed) {
  std::uint64_t h = seed * 0x9E3779B97F4A7C15ull ^
                    static_cast<std::uint64_t>(a) * 0xBF58476D1CE4E5B9ull ^
                    static_cast<std::uint64_t>(b) * 0x94D049BB133111EBull;
  h ^= h >> 31;
  h *= 0xD6E8FEB86659FD93ull;
  h ^= h >> 32;
  return static_cast<double>(h & 0xFFFFFF) / static_cast<double>(0x1000000);
}

// What a column's ray meets before the wall: an obstacle's side, from t on, `top` high.
struct Slice {
  double t;
  double top;
  int shade;       // Its face.
  int edge_shade;  // Its top edge (boxes), or the face's shade.
  double light;    // The light there.
};

// What closes a column: the wall it meets (corridor side or end wall, facade, floor-plan wall).
// Its shade varies with height only by the baseboard, a door's head and a facade's windows.
enum class Backdrop { kNone, kCorridorWall, kDoor, kDoorFrame, kEndWall, kFacade, kMapWall };

}  // namespace

double CameraModel::FocalPx() const { return width / 2.0 / std::tan(hfov_deg * std::numbers::pi / 360.0); }

SimCamera::SimCamera(const CameraModel& model) : model_(model) {
  const double f = model.FocalPx(), cx = model.width / 2.0, cy = model.height / 2.0;
  const double th = model.tilt_deg * std::numbers::pi / 180.0, c = std::cos(th), s = std::sin(th);
  // A pixel (u, v) of the tilted camera looks along (forward, left, up) = R(tilt) (1, l, up)
  // with l = -(u + 0.5 - cx) / f, up = -(v + 0.5 - cy) / f: forward c + up s, up -s + up c,
  // both of v alone. So each row of the tilted image is one row of a level camera, looking up
  // by (-s + up c) / (c + up s), scaled about the centre by 1 / (c + up s): the level image is
  // rendered at exactly those rows, and each row resampled across.
  const auto rows = static_cast<std::size_t>(model.height);
  row_up_.resize(rows);
  row_x0_.resize(rows);
  row_dx_.resize(rows);
  double lo_u = 1e9, hi_u = -1e9;
  std::vector<double> scale(rows);
  for (std::size_t v = 0; v < rows; ++v) {
    const double up = -(static_cast<double>(v) + 0.5 - cy) / f;
    const double fwd2 = c + up * s;
    row_up_[v] = (-s + up * c) / fwd2;
    scale[v] = 1.0 / fwd2;
    // Level column of tilted column u: cx - 0.5 + (u + 0.5 - cx) scale.
    for (const double u : {0.0, model.width - 1.0}) {
      const double lu = cx - 0.5 + (u + 0.5 - cx) * scale[v];
      lo_u = std::min(lo_u, lu);
      hi_u = std::max(hi_u, lu);
    }
  }
  const double off_u = th == 0 ? 0 : std::floor(lo_u) - 1;
  level_cols_ = th == 0 ? model.width : static_cast<int>(std::ceil(hi_u) - off_u) + 2;
  level_rows_ = model.height;
  for (std::size_t v = 0; v < rows; ++v) {
    // In 16.16 fixed point: the level column of tilted column 0, and the step per column.
    const double x0 = cx - 0.5 + (0.5 - cx) * scale[v] - off_u;
    row_x0_[v] = static_cast<std::int64_t>(std::llround(x0 * 65536.0));
    row_dx_[v] = static_cast<std::int64_t>(std::llround(scale[v] * 65536.0));
  }
  col_left_.resize(static_cast<std::size_t>(level_cols_));
  for (int u = 0; u < level_cols_; ++u) {
    col_left_[static_cast<std::size_t>(u)] = -(u + off_u + 0.5 - cx) / f;
  }
  if (model.noise_sigma > 0) {
    cv::RNG rng(0x1D06);
    for (int i = 0; i < kNoiseImages; ++i) {
      cv::Mat n(model.height + kNoiseMargin, model.width + kNoiseMargin, CV_16SC1), up, down;
      rng.fill(n, cv::RNG::NORMAL, 0, model.noise_sigma);
      n.convertTo(up, CV_8U);              // The positive part (negatives saturate to 0).
      cv::Mat(-n).convertTo(down, CV_8U);  // The negative part.
      noise_up_.push_back(up);
      noise_down_.push_back(down);
    }
  }
}

void SimCamera::RenderLevel(const World& w, const RobotPose& pose, double t_s, cv::Mat& out) const {
  out.create(level_rows_, level_cols_, CV_8UC1);
  const double cyaw = std::cos(pose.yaw_rad), syaw = std::sin(pose.yaw_rad);
  const double ox = pose.x_m + model_.forward_m * cyaw, oy = pose.y_m + model_.forward_m * syaw;
  const double oz = model_.height_m;
  const bool map = w.kind == WorldKind::kMap && w.map;
  const bool indoor = w.kind != WorldKind::kSidewalk;
  const bool corridor = w.kind == WorldKind::kCorridor;
  const double half = w.width_m / 2, side = w.SideWallY();
  const double top = indoor ? w.wall_height_m : kFacadeHeightM;
  const std::uint64_t seed = w.texture_seed;
  const double lighting = w.lighting;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Light falls off with distance indoors; the lighting factor scales everything.
  auto falloff = [&](double t) {
    return indoor ? lighting / (1.0 + 0.015 * std::min(t, 60.0)) : lighting;
  };
  auto lit = [](double shade, double factor) {
    return cv::saturate_cast<std::uint8_t>(shade * factor);
  };

  // 1. Column by column, the wall it meets, over the rows its height covers at its distance
  // (kept per column: the floor is not drawn there, and the obstacles stand in front of it).
  // The rows whose rays meet heights 0..h at distance t (rows look less up going down).
  auto rows_of = [&](double t, double h, int& first, int& last) {
    const auto below = [](double a, double b) { return a > b; };
    first = static_cast<int>(std::lower_bound(row_up_.begin(), row_up_.end(), (h - oz) / t, below) -
                             row_up_.begin());
    last = static_cast<int>(std::upper_bound(row_up_.begin(), row_up_.end(), -oz / t, below) -
                            row_up_.begin()) -
           1;
  };
  const std::size_t stride = out.step[0];
  const auto cols = static_cast<std::size_t>(level_cols_);
  row_shades_.resize(cols);
  row_open_.resize(cols);
  wall_t_.assign(cols, kInf);
  wall_first_.assign(cols, level_rows_);  // Rows first..last: none.
  wall_last_.assign(cols, -1);
  // Rows fit 16 bits: a frame is at most 4096 rows (app/config.cpp), its level image a few more.
  plain_first_.assign(cols, std::numeric_limits<std::int16_t>::max());  // None.
  plain_split_.assign(cols, 0);
  plain_last_.assign(cols, -1);
  plain_face_.resize(cols);
  plain_base_.resize(cols);
  int plain_rows_first = level_rows_, plain_rows_last = -1;  // Rows with a plain wall in them.
  for (int u = 0; u < level_cols_; ++u) {
    const double l = col_left_[static_cast<std::size_t>(u)];
    const double dx = cyaw - syaw * l, dy = syaw + cyaw * l;  // Per unit forward distance.
    std::uint8_t* column = out.ptr<std::uint8_t>(0) + u;
    // The wall this column meets, and what it looks like there.
    double wall_t = kInf;
    Backdrop wall = Backdrop::kNone;
    int wall_shade = 0;
    double hit_x = 0;
    if (map) {
      if (const auto hit = w.map->Cast({ox, oy}, {dx, dy}, kCameraRangeM)) {
        wall_t = hit->t;
        wall = Backdrop::kMapWall;
        wall_shade = w.map->WallShade(hit->cell);
      }
    } else {
      if (std::abs(dy) > 1e-9) {
        const double t = ((dy > 0 ? side : -side) - oy) / dy;
        if (t > 0) {
          wall_t = t;
          hit_x = ox + dx * t;
          wall = corridor ? Backdrop::kCorridorWall : Backdrop::kFacade;
        }
      }
      if (corridor && std::abs(dx) > 1e-9) {
        const double t = ((dx > 0 ? w.length_m : -2.0) - ox) / dx;
        if (t > 0 && t < wall_t) {
          wall_t = t;
          wall = Backdrop::kEndWall;
        }
      }
      if (wall == Backdrop::kCorridorWall) {
        wall_shade = 165;
        for (const Door& d : w.doors) {
          if (d.left != (dy > 0) || hit_x < d.x_m - 0.06 || hit_x > d.x_m + d.width_m + 0.06)
            continue;
          wall =
              hit_x < d.x_m || hit_x > d.x_m + d.width_m ? Backdrop::kDoorFrame : Backdrop::kDoor;
        }
      } else if (wall == Backdrop::kFacade) {
        wall_shade =
            FromGrid(hit_x, 3.0) > 0.6
                ? -1  // A column of windows: the height decides.
                : static_cast<int>(
                      150 + 10 * (Hash(static_cast<std::int64_t>(hit_x / 3), 0, seed) - 0.5));
      } else if (wall == Backdrop::kEndWall) {
        wall_shade = 135;
      }
    }
    if (wall != Backdrop::kNone) {
      int first, last;
      rows_of(wall_t, top, first, last);
      wall_t_[static_cast<std::size_t>(u)] = wall_t;
      wall_first_[static_cast<std::size_t>(u)] = first;
      wall_last_[static_cast<std::size_t>(u)] = last;
      const double light = falloff(wall_t);
      // The height a row meets falls row by row (row_up_ falls, wall_t > 0), so where a band
      // of one shade ends on a wall is found by bisection with the test a pixel would make
      // (issue 13: the test on every pixel was a seventh of the frame): the first row from
      // which `below` holds.
      const auto first_row_where = [&](auto below) {
        int lo = first, hi = last + 1;
        while (lo < hi) {
          const int mid = lo + (hi - lo) / 2;
          if (below(oz + row_up_[static_cast<std::size_t>(mid)] * wall_t)) {
            hi = mid;
          } else {
            lo = mid + 1;
          }
        }
        return lo;
      };
      // One shade all the way up: a facade between its columns of windows, an end wall.
      const bool one_shade =
          (wall == Backdrop::kFacade && wall_shade >= 0) || wall == Backdrop::kEndWall;
      if (wall == Backdrop::kCorridorWall || wall == Backdrop::kMapWall || one_shade) {
        // Plain wall (most columns): one shade above the baseboard, one on it. Drawn with the
        // floor, a row at a time (2.).
        const std::uint8_t face = lit(wall_shade, light);
        const std::uint8_t baseboard = one_shade ? face : lit(70, light);
        const int split = one_shade ? last + 1 : first_row_where([](double z) { return z < 0.12; });
        const auto k = static_cast<std::size_t>(u);
        plain_first_[k] = static_cast<std::int16_t>(first);
        plain_split_[k] = static_cast<std::int16_t>(split);
        plain_last_[k] = static_cast<std::int16_t>(last);
        plain_face_[k] = face;
        plain_base_[k] = baseboard;
        plain_rows_first = std::min(plain_rows_first, first);
        plain_rows_last = std::max(plain_rows_last, last);
        continue;
      }
      if (first > last) continue;  // Out of sight above or below.
      std::uint8_t* p = column + static_cast<std::size_t>(first) * stride;
      const auto run = [&](int from, int to, std::uint8_t shade) {
        for (int v = from; v < to; ++v, p += stride) *p = shade;
      };
      if (wall == Backdrop::kDoor || wall == Backdrop::kDoorFrame) {
        // The wall above (over 2.06 m), the frame's top, and the door (2 m and under) or more
        // frame.
        const int frame = first_row_where([](double z) { return !(z > 2.06); });
        const int door = wall == Backdrop::kDoor
                             ? first_row_where([](double z) { return !(z > 2.0); })
                             : last + 1;
        run(first, frame, lit(165, light));
        run(frame, door, lit(60, light));
        run(door, last + 1, lit(105, light));
        continue;
      }
      // Left: a facade's column of windows, the wall between them one shade all the way up:
      // windows where the height is more than 0.5 m from a storey's line (FromGrid(z - 0.5,
      // 2.5)), drawn by runs of rows, one for each part of each storey (the height falls row by
      // row).
      const auto between_windows =
          static_cast<int>(150 + 10 * (Hash(static_cast<std::int64_t>(hit_x / 3), 0, seed) - 0.5));
      constexpr double kStoreyM = 2.5;
      struct Storey {
        double cell;
        int part;  // 1: a window; 0 and 2: the wall below and above the storey's line.
        bool operator==(const Storey&) const = default;
      };
      const auto storey_of = [&](int v) {
        const double g = oz + row_up_[static_cast<std::size_t>(v)] * wall_t - 0.5;
        const double cell = Floor(g * (1.0 / kStoreyM));
        const double m = g - kStoreyM * cell;  // As FromGrid makes it.
        return Storey{cell, std::min(m, kStoreyM - m) > 0.5 ? 1 : m < kStoreyM / 2 ? 0 : 2};
      };
      ForEachRun(
          first, last + 1, storey_of, [](int, const Storey&) { return 0; },
          [&](int from, int to, const Storey& k) {
            run(from, to, lit(k.part == 1 ? 70 : between_windows, light));
          });
    }
  }

  // 2. Row by row: the plain walls' pixels (kept by 1.), then floor and ceiling (or ground and
  // sky) where no wall stands in front of them (the walls' rows are known first, so that their
  // pixels are not shaded twice): along a row the floor is at one distance, and its point moves
  // linearly with the column.
  for (int v = 0; v < level_rows_; ++v) {
    const double up = row_up_[static_cast<std::size_t>(v)];
    std::uint8_t* row = out.ptr<std::uint8_t>(v);
    if (v >= plain_rows_first && v <= plain_rows_last) {
      PlainWallRow(plain_first_.data(), plain_split_.data(), plain_last_.data(), plain_face_.data(),
                   plain_base_.data(), v, level_cols_, row);
    }
    const bool floor = up < 0, ceiling = indoor && up > 0;
    if (!floor && !ceiling) {
      // Nothing: darkness indoors, sky outdoors.
      const std::uint8_t none = lit(indoor ? 30 : 205, falloff(1e9));
      OpenRow(wall_first_.data(), wall_last_.data(), v, level_cols_, row_open_.data());
      std::fill(row_shades_.begin(), row_shades_.end(), none);
      CopyWhereOpen(row_open_.data(), row_shades_.data(), 0, level_cols_, row);
      continue;
    }
    const double t = floor ? -oz / up : (w.wall_height_m - oz) / up;
    const double light = falloff(t);
    // The point for column u: o + t * (dx(u), dy(u)), with d(u) = R(yaw) (1, left(u)).
    const double l0 = col_left_[0];
    const double dl = level_cols_ > 1 ? col_left_[1] - col_left_[0] : 0;
    const double x0 = ox + t * (cyaw - syaw * l0), y0 = oy + t * (syaw + cyaw * l0);
    const double step_x = -t * syaw * dl, step_y = t * cyaw * dl;
    // Neighbouring pixels are mostly on the same tile: its shade is hashed, and lit, once.
    std::int64_t tile_x = std::numeric_limits<std::int64_t>::min(), tile_y = 0;
    std::uint8_t tile_face = 0, tile_seam = 0;
    const std::uint8_t panel_lit = lit(250, light), ceiling_lit = lit(200, light),
                       curb_lit = lit(215, light);
    // The shade changes only at a seam's, a panel's, a curb's or a patch's edge: the row is
    // shaded run by run (ForEachRun) over the columns from the first to the last where no wall
    // stands, then copied where none does (issue 13: a loop over the columns, a test each, was
    // a third of the frame).
    std::uint8_t* const is_open = row_open_.data();
    OpenRow(wall_first_.data(), wall_last_.data(), v, level_cols_, is_open);
    const void* const first_open = std::memchr(is_open, 1, cols);
    if (!first_open) continue;
    const int begin = static_cast<int>(static_cast<const std::uint8_t*>(first_open) - is_open);
    const int end =
        static_cast<int>(static_cast<const std::uint8_t*>(memrchr(is_open, 1, cols)) - is_open) + 1;
    std::uint8_t* const shaded = row_shades_.data();
    const auto fill = [&](int from, int to, std::uint8_t value) {
      std::fill(shaded + from, shaded + to, value);
    };
    if (indoor) {
      // Where a column's point lies on the grid along x and along y.
      struct Key {
        GridPlace x, y;
        bool operator==(const Key&) const = default;
      };
      if (ceiling) {
        const auto key_of = [&](int u) {
          const double x = x0 + step_x * u, y = y0 + step_y * u;
          const GridPlace gy = map ? PlaceOnGrid(y - 1.5, 3.0, 1 / 3.0, 0.3)
                                   : GridPlace{0, std::abs(y) < 0.3 ? 1
                                                  : y < 0           ? 0
                                                                    : 2};
          return Key{PlaceOnGrid(x - 1.5, 3.0, 1 / 3.0, 0.3), gy};
        };
        // The corridor's ceiling: a strip of panels along the middle, |y| < 0.3.
        const auto strip_exit = [&](const GridPlace& at) {
          // Going up y: from below the strip (0) to its edge at -0.3, in it (1) to +0.3, beyond
          // it (2) nowhere; going down, the other way round.
          if (step_y == 0.0 || at.phase == (step_y > 0 ? 2 : 0)) return 1e300;
          const double edge = (at.phase == 1) == (step_y > 0) ? 0.3 : -0.3;
          return (edge - y0) / step_y;
        };
        const auto guess = [&](int u, const Key& k) {
          const double ex = GridExit(x0 - 1.5, step_x, k.x, 3.0, 0.3);
          const double ey = map ? GridExit(y0 - 1.5, step_y, k.y, 3.0, 0.3) : strip_exit(k.y);
          return RunEnd(u, end, std::min(ex, ey));
        };
        ForEachRun(begin, end, key_of, guess, [&](int from, int to, const Key& k) {
          const bool panel = k.x.phase != 1 && (map ? k.y.phase != 1 : k.y.phase == 1);
          fill(from, to, panel ? panel_lit : ceiling_lit);
        });
      } else {
        const auto key_of = [&](int u) {
          const double x = x0 + step_x * u, y = y0 + step_y * u;
          return Key{PlaceOnGrid(x, 0.6, 1 / 0.6, 0.012), PlaceOnGrid(y, 0.6, 1 / 0.6, 0.012)};
        };
        const auto guess = [&](int u, const Key& k) {
          return RunEnd(u, end,
                        std::min(GridExit(x0, step_x, k.x, 0.6, 0.012),
                                 GridExit(y0, step_y, k.y, 0.6, 0.012)));
        };
        ForEachRun(begin, end, key_of, guess, [&](int from, int to, const Key& k) {
          const auto ix = static_cast<std::int64_t>(k.x.cell);
          const auto iy = static_cast<std::int64_t>(k.y.cell);
          if (ix != tile_x || iy != tile_y) {
            const double shade = 120 + 18 * (Hash(ix, iy, seed) - 0.5);
            tile_face = lit(shade, light);
            tile_seam = lit(shade - 35, light);
            tile_x = ix;
            tile_y = iy;
          }
          fill(from, to, k.x.phase != 1 || k.y.phase != 1 ? tile_seam : tile_face);
        });
      }
      CopyWhereOpen(is_open, shaded, begin, end, row);
      continue;
    }
    // Outdoors: slabs (1.5 m) with seams and a curb on the sidewalk, grass beside it (each
    // slab, seam, curb and patch of grass is one run along a row).
    constexpr double kSlabM = 1.5, kSeamM = 0.012, kCurbM = 0.06, kPatchM = 1 / 6.0;
    enum class Ground { kGrass, kSlab, kCurbLeft, kCurbRight };
    struct Key {
      Ground ground;
      GridPlace x, y;  // The slab or patch of grass (the curb: none).
      bool operator==(const Key&) const = default;
    };
    const auto key_of = [&](int u) {
      const double x = x0 + step_x * u, y = y0 + step_y * u;
      if (std::abs(y) <= half) {
        if (std::abs(std::abs(y) - half) < kCurbM) {
          return Key{y > 0 ? Ground::kCurbLeft : Ground::kCurbRight, {}, {}};
        }
        return Key{Ground::kSlab, PlaceOnGrid(x, kSlabM, 1 / kSlabM, kSeamM),
                   PlaceOnGrid(y, kSlabM, 1 / kSlabM, kSeamM)};
      }
      return Key{Ground::kGrass, {Floor(x * 6), 1}, {Floor(y * 6), 1}};
    };
    const auto guess = [&](int u, const Key& k) {
      double next = 1e300;  // Where y crosses the sidewalk's or a curb's edge.
      for (const double edge : {half, -half, half - kCurbM, kCurbM - half}) {
        const double at = step_y == 0.0 ? 1e300 : (edge - y0) / step_y;
        if (at > u) next = std::min(next, at);
      }
      if (k.ground == Ground::kSlab) {
        next = std::min({next, GridExit(x0, step_x, k.x, kSlabM, kSeamM),
                         GridExit(y0, step_y, k.y, kSlabM, kSeamM)});
      } else if (k.ground == Ground::kGrass) {
        next = std::min({next, GridExit(x0, step_x, k.x, kPatchM, 0.0),
                         GridExit(y0, step_y, k.y, kPatchM, 0.0)});
      }
      return RunEnd(u, end, next);
    };
    ForEachRun(begin, end, key_of, guess, [&](int from, int to, const Key& k) {
      std::uint8_t value = curb_lit;
      if (k.ground == Ground::kSlab) {
        const auto ix = static_cast<std::int64_t>(k.x.cell);
        const auto iy = static_cast<std::int64_t>(k.y.cell);
        if (ix != tile_x || iy != tile_y) {
          const double shade = 165 + 18 * (Hash(ix, iy, seed) - 0.5);
          tile_face = lit(shade, light);
          tile_seam = lit(shade - 35, light);
          tile_x = ix;
          tile_y = iy;
        }
        value = k.x.phase != 1 || k.y.phase != 1 ? tile_seam : tile_face;
      } else if (k.ground == Ground::kGrass) {
        // Grass beside the sidewalk: dark, mottled.
        value = lit(75 + 30 * (Hash(static_cast<std::int64_t>(k.x.cell),
                                    static_cast<std::int64_t>(k.y.cell), seed + 7) -
                               0.5),
                    light);
      }
      fill(from, to, value);
    });
    CopyWhereOpen(is_open, shaded, begin, end, row);
  }

  // 3. Column by column, the obstacles in front of the wall from the farthest to the nearest,
  // each over the rows its height covers at its distance. Beyond kCameraRange an obstacle
  // covers less than a few pixels: left out, as are those wholly behind the camera.
  const std::vector<VisibleObstacle> near =
      w.ObstaclesNear({ox, oy}, kCameraRangeM, t_s, cv::Point2d(cyaw, syaw));
  std::array<Slice, kMaxInColumn> slices;
  for (int u = 0; u < level_cols_; ++u) {
    const double l = col_left_[static_cast<std::size_t>(u)];
    const double dx = cyaw - syaw * l, dy = syaw + cyaw * l;  // Per unit forward distance.
    std::uint8_t* column = out.ptr<std::uint8_t>(0) + u;
    const double wall_t = wall_t_[static_cast<std::size_t>(u)];
    // The obstacles this column passes before the wall, the nearest kMaxInColumn of them.
    int n = 0;
    for (const VisibleObstacle& vis : near) {
      const Obstacle& o = *vis.obstacle;
      const std::optional<double> entry = o.RayEntry(vis.centre_m, {ox, oy}, {dx, dy});
      if (!entry || *entry <= 0 || *entry >= wall_t) continue;
      const double t = *entry;
      int shade = o.shade, edge = o.shade;
      if (o.shape == Obstacle::Shape::kBox) {
        // Box edges (vertical corners and the top) are drawn darker, as edges catch the eye.
        const cv::Point2d c = vis.centre_m;
        const double px = ox + dx * t, py = oy + dy * t;
        const double lx = c.x - o.size_m.x / 2, ly = c.y - o.size_m.y / 2;
        const double hx = c.x + o.size_m.x / 2, hy = c.y + o.size_m.y / 2;
        const bool corner = std::min(std::abs(px - lx) + std::abs(py - ly),
                                     std::abs(px - hx) + std::abs(py - hy)) < 0.03;
        edge = o.shade - 30;
        if (corner) shade = edge;
      }
      const Slice s{t, o.height_m, shade, edge, falloff(t)};
      if (n < kMaxInColumn) {
        slices[static_cast<std::size_t>(n++)] = s;
      } else if (t < slices[kMaxInColumn - 1].t) {
        slices[kMaxInColumn - 1] = s;
      } else {
        continue;
      }
      for (int i = n - 1; i > 0 && slices[static_cast<std::size_t>(i)].t <
                                       slices[static_cast<std::size_t>(i - 1)].t;
           --i) {
        std::swap(slices[static_cast<std::size_t>(i)], slices[static_cast<std::size_t>(i - 1)]);
      }
    }
    for (int i = n - 1; i >= 0; --i) {
      const Slice& s = slices[static_cast<std::size_t>(i)];
      // Indoors nothing shows above the ceiling.
      const double h = indoor ? std::min(s.top, w.wall_height_m) : s.top;
      int first, last;
      rows_of(s.t, h, first, last);
      const std::uint8_t face = lit(s.shade, s.light), edge = lit(s.edge_shade, s.light);
      for (int v = first; v <= last; ++v) {
        const double z = oz + row_up_[static_cast<std::size_t>(v)] * s.t;
        column[static_cast<std::size_t>(v) * stride] = std::abs(z - s.top) < 0.02 ? edge : face;
      }
    }
  }
}

cv::Mat SimCamera::Render(const World& w, const RobotPose& pose, double t_s,
                          std::uint64_t frame_index) const {
  if (level_cols_ == model_.width) {
    RenderLevel(w, pose, t_s, gray_);  // Level: nothing to resample.
  } else {
    RenderLevel(w, pose, t_s, level_);
    gray_.create(model_.height, model_.width, CV_8UC1);
    for (int v = 0; v < model_.height; ++v) {
      ResampleRow(level_.ptr<std::uint8_t>(v), level_.cols, gray_.ptr<std::uint8_t>(v),
                  model_.width, row_x0_[static_cast<std::size_t>(v)],
                  row_dx_[static_cast<std::size_t>(v)]);
    }
  }
  // The frame the caller keeps; gray_ is the next frame's.
  cv::Mat frame;
  if (model_.blur_sigma > 0) {
    // cv::GaussianBlur(gray_, gray_, cv::Size(0, 0), sigma)'s pixels: OpenCV's kernel size for
    // 8-bit images at that sigma and its fixed-point arithmetic (nav_core/vision/kernels/gaussian_blur.hpp),
    // straight into the frame (in place, OpenCV would copy the image first, and the frame
    // would be a third copy).
    const int taps = cvRound(model_.blur_sigma * 6.0 + 1.0) | 1;
    idog::nav::GaussianBlur8(gray_, frame, taps, model_.blur_sigma, blur_rows_);
  } else {
    frame = gray_.clone();
  }
  if (!noise_up_.empty()) {
    // A window of one of the noise images, at an offset from the frame and the world's seed.
    std::uint64_t h =
        (frame_index + 1) * 0x9E3779B97F4A7C15ull ^ w.texture_seed * 0xBF58476D1CE4E5B9ull;
    h ^= h >> 29;
    const std::size_t k = h % kNoiseImages;
    const cv::Rect window(static_cast<int>((h >> 8) % kNoiseMargin),
                          static_cast<int>((h >> 16) % kNoiseMargin), model_.width, model_.height);
    cv::add(frame, noise_up_[k](window), frame);
    cv::subtract(frame, noise_down_[k](window), frame);
  }
  return frame;
}

}  // namespace idog::devices::sim
