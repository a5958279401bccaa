// Joining the collinear pieces of one edge (MergeCollinear, edge_segments.hpp): the edge
// detector's last stage, in a file of its own.
#include <numbers>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <vector>

#include <opencv2/core/types.hpp>

#include "nav_core/vision/edge_segments.hpp"
#include "nav_core/common/geometry.hpp"
#include "nav_core/vision/kernels/vector_clones.hpp"

namespace idog::nav {
namespace {

// A walk's box test (`near` in MergeCollinear) on every place of [lo, hi) at once: out[k] is 1
// where the piece at place k is not gone and its box, grown by `reach`, meets the query's (qx0
// and qy0 already grown). No branch, so that the compiler vectorises it (the walk over
// all, one place at a time, was half the merge's time).
IDOG_VECTOR_CLONES void MarkNear(const double* __restrict x0, const double* __restrict y0,
                                 const double* __restrict x1, const double* __restrict y1,
                                 const char* __restrict gone, std::size_t lo, std::size_t hi,
                                 double qx0, double qy0, double qx1, double qy1, double reach,
                                 char* __restrict out) {
  for (std::size_t k = lo; k < hi; ++k) {
    out[k] = static_cast<char>((gone[k] == 0) & (qx0 <= x1[k]) & (x0[k] - reach <= qx1) &
                               (qy0 <= y1[k]) & (y0[k] - reach <= qy1));
  }
}
}  // namespace

// By insertion into runs of 8, then merges of runs through `buffer`.
void StableSortByLength(std::vector<std::size_t>& order, const std::vector<double>& len,
                        std::vector<std::size_t>& buffer) {
  const std::size_t n = order.size();
  const auto before = [&](std::size_t a, std::size_t b) { return len[a] > len[b]; };
  constexpr std::size_t kRun = 8;
  for (std::size_t lo = 0; lo < n; lo += kRun) {
    const std::size_t hi = std::min(n, lo + kRun);
    for (std::size_t i = lo + 1; i < hi; ++i) {
      const std::size_t v = order[i];
      std::size_t j = i;
      for (; j > lo && before(v, order[j - 1]); --j) order[j] = order[j - 1];
      order[j] = v;
    }
  }
  buffer.resize(n);
  std::size_t* from = order.data();
  std::size_t* to = buffer.data();
  for (std::size_t width = kRun; width < n; width *= 2) {
    for (std::size_t lo = 0; lo < n; lo += 2 * width) {
      const std::size_t mid = std::min(n, lo + width), hi = std::min(n, lo + 2 * width);
      std::size_t a = lo, b = mid, k = lo;
      // From the right run only when strictly before: equal lengths keep their order.
      while (a < mid && b < hi) to[k++] = before(from[b], from[a]) ? from[b++] : from[a++];
      while (a < mid) to[k++] = from[a++];
      while (b < hi) to[k++] = from[b++];
    }
    std::swap(from, to);
  }
  if (from != order.data()) std::copy(from, from + n, order.data());
}

std::vector<ImageLine> MergeCollinear(std::vector<ImageLine> pieces,
                                      const EdgeSegmentOptions& options) {
  MergeScratch scratch;
  MergeCollinear(pieces, options, scratch);
  return pieces;
}

void MergeCollinear(std::vector<ImageLine>& pieces, const EdgeSegmentOptions& options,
                    MergeScratch& scratch) {
  const double cos_angle = std::cos(DegToRad(options.merge_angle_deg));
  // Can b be joined to a? Both directions agree, b's ends lie on a's line and a's on b's, and
  // the gap between them along a's direction is small.
  auto joinable = [&](const ImageLine& a, const ImageLine& b) {
    const cv::Point2d da = a.p1 - a.p0, db = b.p1 - b.p0;
    const double la = std::sqrt(da.dot(da)), lb = std::sqrt(db.dot(db));
    if (la <= 0 || lb <= 0) return false;
    if (std::abs(da.dot(db)) < cos_angle * la * lb) return false;
    // Distances to each line from its unit normal, without trigonometry.
    const cv::Point2d na(-da.y / la, da.x / la), nb(-db.y / lb, db.x / lb);
    const double tol = options.merge_offset_px;
    if (std::abs((b.p0 - a.p0).dot(na)) > tol || std::abs((b.p1 - a.p0).dot(na)) > tol ||
        std::abs((a.p0 - b.p0).dot(nb)) > tol || std::abs((a.p1 - b.p0).dot(nb)) > tol) {
      return false;
    }
    const cv::Point2d u = da / la;
    const double b0 = (b.p0 - a.p0).dot(u), b1 = (b.p1 - a.p0).dot(u);
    const double gap = std::max(std::min(b0, b1) - la, -std::max(b0, b1));
    return gap <= options.merge_gap_px;
  };
  // Joins b into a: the line through both pieces' end points, weighted by length, spanning
  // the extremes of their projections.
  auto join = [](const ImageLine& a, const ImageLine& b) {
    const double la = a.LengthPx(), lb = b.LengthPx();
    cv::Point2d ua = (a.p1 - a.p0) / la, ub = (b.p1 - b.p0) / lb;
    if (ua.dot(ub) < 0) ub = -ub;
    cv::Point2d u = ua * la + ub * lb;
    u /= std::sqrt(u.dot(u));
    const cv::Point2d c = (a.Midpoint() * la + b.Midpoint() * lb) / (la + lb);
    double tmin = 0, tmax = 0;
    for (const cv::Point2d& p : {a.p0, a.p1, b.p0, b.p1}) {
      const double t = (p - c).dot(u);
      tmin = std::min(tmin, t);
      tmax = std::max(tmax, t);
    }
    return ImageLine::FromSegment(c + u * tmin, c + u * tmax);
  };
  // Only pieces of nearly the same direction can join: sort by direction and compare each
  // piece with its neighbours in that order within the angle, across the 180/0 degree seam
  // too. Longer pieces absorb shorter ones first. Joining changes a piece's direction a
  // little, so repeat until nothing joins.
  const double window = options.merge_angle_deg;
  const double reach = options.merge_gap_px + options.merge_offset_px + 1e-6;
  auto Box = [](const ImageLine& l) {
    return cv::Rect2d(std::min(l.p0.x, l.p1.x), std::min(l.p0.y, l.p1.y), std::abs(l.p1.x - l.p0.x),
                      std::abs(l.p1.y - l.p0.y));
  };
  // Pieces that joined in the last pass: only a pair with one of them in it can join in this
  // one (a pair neither of which has changed since was looked at then, both ways, and did not
  // join). From the second pass on, a piece that has not changed looks only at the pieces
  // that have (`dirty`), in the order and as far as its walk over all would reach them, so the
  // same joins are made in the same order (the second pass, which found 0.3 joins a
  // York image, cost as much as the first).
  std::vector<char>& dirty = scratch.dirty;
  dirty.clear();
  bool first_pass = true;
  bool changed = true;
  // Each pass's working columns, kept from pass to pass. The walks go along the pieces in
  // direction order, so what they test of each piece (its direction, whether it is gone, its
  // box) is laid out in that order: a walk reads memory in sequence, and looks a piece up by
  // its index only when its box is near (one step in twenty on the York images).
  // They live in `scratch`, so that a caller merging frame after frame allocates nothing once
  // it has the sizes.
  auto& dir = scratch.dir;
  auto& len = scratch.len;
  auto& kdir = scratch.kdir;
  auto& kx0 = scratch.kx0;
  auto& ky0 = scratch.ky0;
  auto& kx1 = scratch.kx1;
  auto& ky1 = scratch.ky1;
  auto& by_dir = scratch.by_dir;
  auto& by_len = scratch.by_len;
  auto& pos = scratch.pos;
  auto& dirty_at = scratch.dirty_at;
  auto& sort_buffer = scratch.sort_buffer;
  auto& gone = scratch.gone;
  auto& joined = scratch.joined;
  auto& kgone = scratch.kgone;
  auto& knear = scratch.knear;
  while (changed && pieces.size() > 1) {
    changed = false;
    const std::size_t n = pieces.size();
    dir.resize(n);
    len.resize(n);
    by_dir.resize(n);
    by_len.resize(n);
    pos.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      dir[i] = pieces[i].DirectionDeg();
      len[i] = pieces[i].LengthPx();
      by_dir[i] = by_len[i] = i;
    }
    std::sort(by_dir.begin(), by_dir.end(),
              [&](std::size_t a, std::size_t b) { return dir[a] < dir[b]; });
    // Longest first, ties in index order (stable_sort's order), merging through a kept buffer
    // where stable_sort would take one of its own each pass.
    StableSortByLength(by_len, len, sort_buffer);
    for (std::size_t k = 0; k < n; ++k) pos[by_dir[k]] = k;
    // A cheap necessary test first: b can only join a when their bounding boxes, grown by
    // the gap and the offset allowed, overlap (b then has a point within gap + offset of a).
    // Box edges as Box's rectangle gives them (x, x + width): the same test, bit for bit.
    kdir.resize(n);
    kx0.resize(n);
    ky0.resize(n);
    kx1.resize(n);
    ky1.resize(n);
    auto set_box = [&](std::size_t k, const ImageLine& l) {
      const cv::Rect2d b = Box(l);
      kx0[k] = b.x;
      ky0[k] = b.y;
      kx1[k] = b.x + b.width;
      ky1[k] = b.y + b.height;
    };
    for (std::size_t k = 0; k < n; ++k) {
      kdir[k] = dir[by_dir[k]];
      set_box(k, pieces[by_dir[k]]);
    }
    gone.assign(n, 0);
    joined.assign(n, 0);
    kgone.assign(n, 0);
    knear.resize(n);
    dirty.resize(n, 0);  // All 0 in the first pass, where every piece walks over all.
    dirty_at.clear();    // by_dir places of the dirty pieces, ascending.
    for (std::size_t i = 0; i < n; ++i) {
      if (dirty[i]) dirty_at.push_back(pos[i]);
    }
    std::sort(dirty_at.begin(), dirty_at.end());
    // i's direction and grown box, for its walks (the box grows as i joins others). The walks
    // test in locals and these columns' own pointers, and leave the loop only for a piece whose
    // box is near: the compiler keeps the whole test in registers.
    struct Query {
      double dir, x0, y0, x1, y1;
    };
    const double* const cdir = kdir.data();
    const double *const cx0 = kx0.data(), *const cy0 = ky0.data();
    const double *const cx1 = kx1.data(), *const cy1 = ky1.data();
    const char* const cgone = kgone.data();
    char* const cnear = knear.data();
    auto query = [&](std::size_t i) {
      const std::size_t k = pos[i];
      return Query{dir[i], cx0[k] - reach, cy0[k] - reach, cx1[k], cy1[k]};
    };
    const auto out_of_window = [cdir, window](const Query& q, std::size_t k) {
      double d = std::abs(cdir[k] - q.dir);
      d = std::min(d, 180.0 - d);
      return d > window;
    };
    const auto near = [=](const Query& q, std::size_t k) {
      return !cgone[k] && q.x0 <= cx1[k] && cx0[k] - reach <= q.x1 && q.y0 <= cy1[k] &&
             cy0[k] - reach <= q.y1;
    };
    // Joins the piece at place k into i when it can; true when it did (q is then i's new box).
    auto try_join = [&](std::size_t i, std::size_t k, Query& q) {
      const std::size_t j = by_dir[k];
      if (!joinable(pieces[i], pieces[j])) return false;
      pieces[i] = join(pieces[i], pieces[j]);
      set_box(pos[i], pieces[i]);
      q = query(i);
      gone[j] = 1;
      kgone[k] = 1;
      changed = true;
      if (!joined[i]) {
        joined[i] = 1;
        if (!dirty[i]) {
          dirty[i] = 1;
          dirty_at.insert(std::lower_bound(dirty_at.begin(), dirty_at.end(), pos[i]), pos[i]);
        }
      }
      return true;
    };
    // The walk over all, from `first` steps away on `side`, round the seam, up to the first
    // piece out of i's window (which does not change as i joins others). The places it goes
    // over are found first, as at most two runs; then each run's box tests are made at once
    // (MarkNear), and made again for the rest of the run after a join (i's box has grown).
    // The same places are tried, in the same order, as one step at a time would.
    auto walk_all = [&](std::size_t i, int side, std::size_t first) {
      if (first >= n) return;
      Query q = query(i);
      const std::size_t here = pos[i];
      const std::size_t start = side > 0 ? (here + first) % n : (here + n - first % n) % n;
      std::size_t steps = 0;
      for (std::size_t k = start; steps < n - first && !out_of_window(q, k); ++steps) {
        k = side > 0 ? (k + 1 == n ? 0 : k + 1) : (k == 0 ? n - 1 : k - 1);
      }
      const auto mark = [&](std::size_t lo, std::size_t hi) {
        MarkNear(cx0, cy0, cx1, cy1, cgone, lo, hi, q.x0, q.y0, q.x1, q.y1, reach, cnear);
      };
      // The places [lo, hi), ascending on side +1, descending on side -1.
      const auto run = [&](std::size_t lo, std::size_t hi) {
        mark(lo, hi);
        if (side > 0) {
          for (std::size_t k = lo; k < hi; ++k) {
            const void* found = std::memchr(cnear + k, 1, hi - k);
            if (!found) break;
            k = static_cast<std::size_t>(static_cast<const char*>(found) - cnear);
            if (try_join(i, k, q)) mark(k + 1, hi);
          }
        } else {
          for (std::size_t k = hi; k > lo;) {
            const void* found = memrchr(cnear + lo, 1, k - lo);
            if (!found) break;
            k = static_cast<std::size_t>(static_cast<const char*>(found) - cnear);
            if (try_join(i, k, q)) mark(lo, k);
          }
        }
      };
      if (side > 0) {
        const std::size_t a = std::min(steps, n - start);
        if (a > 0) run(start, start + a);
        if (steps > a) run(0, steps - a);
      } else {
        const std::size_t a = std::min(steps, start + 1);
        if (a > 0) run(start + 1 - a, start + 1);
        if (steps > a) run(n - (steps - a), n);
      }
    };
    // The walk over the dirty pieces only, in the walk over all's order. The pieces within
    // the window of i's direction are one run of places round i's, so the walk over all stops
    // at the first piece outside it and so does this. Returns the step of a join (after
    // which i has changed and walks over all), or 0.
    auto walk_dirty = [&](std::size_t i, int side) -> std::size_t {
      const std::size_t here = pos[i];
      const std::size_t m = dirty_at.size();
      // The first dirty place beyond here on this side, then round the seam.
      const std::size_t start =
          side > 0
              ? static_cast<std::size_t>(std::upper_bound(dirty_at.begin(), dirty_at.end(), here) -
                                         dirty_at.begin())
              : static_cast<std::size_t>(std::lower_bound(dirty_at.begin(), dirty_at.end(), here) -
                                         dirty_at.begin());
      Query q = query(i);
      for (std::size_t t = 0; t < m; ++t) {
        const std::size_t at =
            side > 0 ? dirty_at[(start + t) % m] : dirty_at[(start + m - 1 - t) % m];
        if (at == here) continue;
        if (out_of_window(q, at)) break;
        if (near(q, at) && try_join(i, at, q)) {
          return side > 0 ? (at + n - here) % n : (here + n - at) % n;
        }
      }
      return 0;
    };
    for (const std::size_t i : by_len) {
      if (gone[i]) continue;
      if (first_pass || dirty[i] || options.merge_every_pair_each_pass) {
        walk_all(i, +1, 1);
        walk_all(i, -1, 1);
        continue;
      }
      const std::size_t up = walk_dirty(i, +1);
      if (up) {
        walk_all(i, +1, up + 1);
        walk_all(i, -1, 1);
        continue;
      }
      const std::size_t down = walk_dirty(i, -1);
      if (down) walk_all(i, -1, down + 1);
    }
    std::vector<ImageLine>& kept = scratch.kept;
    std::vector<char>& next_dirty = scratch.next_dirty;
    kept.clear();
    next_dirty.clear();
    for (std::size_t i = 0; i < n; ++i) {
      if (gone[i]) continue;
      kept.push_back(pieces[i]);
      next_dirty.push_back(joined[i]);
    }
    pieces.swap(kept);
    dirty.swap(next_dirty);
    first_pass = false;
  }
}

}  // namespace idog::nav
