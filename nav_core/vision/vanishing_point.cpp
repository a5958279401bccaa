#include "nav_core/vision/vanishing_point.hpp"
#include "nav_core/common/geometry.hpp"

#include <numbers>
#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "nav_core/vision/edge_segments.hpp"
#include "nav_core/vision/kernels/gray_bgr.hpp"
#include "nav_core/vision/segment_refine.hpp"
#include "nav_core/vision/kernels/vector_clones.hpp"

namespace idog::nav {
namespace {


double Ms(std::chrono::nanoseconds d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

bool Inside(const cv::Rect2d& r, cv::Point2d p) {
  return p.x >= r.x && p.x <= r.x + r.width && p.y >= r.y && p.y <= r.y + r.height;
}

// Moves a line found in an image shifted down by `dy` and scaled by `s` into input pixels.
void ToInputFrame(ImageLine& line, double dy, double s) {
  line.rho_px = (line.rho_px + dy * std::sin(line.theta_rad)) / s;
  line.p0 = cv::Point2d(line.p0.x, line.p0.y + dy) / s;
  line.p1 = cv::Point2d(line.p1.x, line.p1.y + dy) / s;
}

// How much a segment supports a vanishing point at `vp`: its length, tapered by how far off it
// points, and nothing when it points elsewhere or when `vp` lies on the segment itself (two
// pieces of one edge always meet there, which is the Hough pipeline's favourite mistake).
using vp_detail::SegmentGeometry;

double Support(const SegmentGeometry& g, cv::Point2d vp, double sin2_tol, double* sin2_out) {
  const double wx = vp.x - g.mid.x, wy = vp.y - g.mid.y;
  const double l2 = wx * wx + wy * wy;
  const double t = wx * g.dir.x + wy * g.dir.y;
  if (std::abs(t) <= g.half_length) return 0.0;
  const double cross = g.dir.x * wy - g.dir.y * wx;
  const double sin2 = cross * cross / l2;
  if (sin2_out) *sin2_out = sin2;
  if (sin2 >= sin2_tol) return 0.0;
  return g.length * (1.0 - sin2 / sin2_tol);
}

// A candidate's score: the support of all segments, gathered by the direction they lie in as
// seen from the candidate (kScoreSectors sectors around it), with the square root taken per
// sector. A true corridor VP is pointed at from several sides (floor, ceiling, both walls);
// a bundle of parallel lines in one patch (floor mats, a facade's window rows) points at every
// point along its direction, and must not outvote them just by being numerous.
constexpr int kScoreSectors = 12;  // DirectionSector12's.

// The segments' geometry in columns, for the candidates' scores: a score is a pass over every
// segment, a thousand times a frame, and in columns the support test (Support's, the same
// arithmetic) vectorises. The columns live in the estimator's buffer, kept from
// frame to frame.
struct SegmentColumns {
  double *mx, *my, *dx, *dy, *half, *length;
  double* support;  // Each segment's support of the candidate last scored.
  std::size_t n;
  SegmentColumns(const std::vector<SegmentGeometry>& geo, std::vector<double>& storage)
      : n(geo.size()) {
    storage.resize(7 * n);
    double* p = storage.data();
    for (double** c : {&mx, &my, &dx, &dy, &half, &length, &support}) {
      *c = p;
      p += n;
    }
    for (std::size_t i = 0; i < n; ++i) {
      mx[i] = geo[i].mid.x;
      my[i] = geo[i].mid.y;
      dx[i] = geo[i].dir.x;
      dy[i] = geo[i].dir.y;
      half[i] = geo[i].half_length;
      length[i] = geo[i].length;
    }
  }
};

IDOG_VECTOR_CLONES void SupportColumns(const double* __restrict mx, const double* __restrict my,
                                       const double* __restrict dx, const double* __restrict dy,
                                       const double* __restrict half,
                                       const double* __restrict length, std::size_t n, double vx,
                                       double vy, double sin2_tol, double* __restrict out) {
  for (std::size_t i = 0; i < n; ++i) {
    const double wx = vx - mx[i], wy = vy - my[i];
    const double t = wx * dx[i] + wy * dy[i];
    const double cross = dx[i] * wy - dy[i] * wx;
    // Where |t| > half the length, l2 >= t * t > 0; elsewhere the quotient is not used.
    const double l2 = std::max(wx * wx + wy * wy, 1e-300);
    const double sin2 = cross * cross / l2;
    // A product, not a choice: the vectoriser takes no branch (0 or -0 where it is not).
    const double supports = static_cast<double>((std::abs(t) > half[i]) & (sin2 < sin2_tol));
    out[i] = length[i] * (1.0 - sin2 / sin2_tol) * supports;
  }
}

double Score(const SegmentColumns& c, cv::Point2d vp, double sin2_tol) {
  const std::size_t n = c.n;
  SupportColumns(c.mx, c.my, c.dx, c.dy, c.half, c.length, n, vp.x, vp.y, sin2_tol, c.support);
  double sector[kScoreSectors] = {};
  for (std::size_t i = 0; i < n; ++i) {
    const double s = c.support[i];
    if (s <= 0.0) continue;
    // The direction from the segment to the candidate: atan2(mid - vp) + pi, as before.
    sector[DirectionSector12(vp.x - c.mx[i], vp.y - c.my[i])] += s;
  }
  double score = 0;
  for (double s : sector) score += std::sqrt(s);
  return score;
}

}  // namespace

const char* ToString(VpFailure failure) {
  switch (failure) {
    case VpFailure::kNone:
      return "none";
    case VpFailure::kEmptyImage:
      return "empty image";
    case VpFailure::kUnsupportedImage:
      return "unsupported image";
    case VpFailure::kImageTooSmall:
      return "image too small";
    case VpFailure::kTooFewLines:
      return "too few lines";
    case VpFailure::kNoCandidate:
      return "no candidate";
    case VpFailure::kNoConsensus:
      return "no consensus";
  }
  return "?";
}

VanishingPointEstimator::VanishingPointEstimator(const VpOptions& options)
    : options_(options), buffer_(options.temporal_window) {}

VpReport VanishingPointEstimator::Estimate(const cv::Mat& image, const StageClock& clock,
                                           bool keep_edges) {
  VpReport report;
  const auto t_start = clock();
  auto fail = [&](VpFailure f, std::string why) {
    report.found = false;
    report.failure = f;
    report.reason = std::move(why);
    report.vp_buffered = buffer_.Add(std::nullopt);
    track_.reset();
    if (report.vp_buffered && report.image_size.width > 0) {
      report.deviation =
          Deviation(report.vp_buffered->x, report.principal_point.x, report.image_size.width);
    }
    report.times.total_ms = Ms(clock() - t_start);
    return report;
  };

  if (image.empty()) return fail(VpFailure::kEmptyImage, "the image has no pixels");
  report.image_size = image.size();
  report.principal_point =
      options_.principal_point_px.value_or(cv::Point2d(image.cols / 2.0, image.rows / 2.0));
  if (image.cols < options_.min_image_side_px || image.rows < options_.min_image_side_px) {
    return fail(VpFailure::kImageTooSmall, "the image is " + std::to_string(image.cols) + "x" +
                                               std::to_string(image.rows) + " pixels; at least " +
                                               std::to_string(options_.min_image_side_px) +
                                               " on each side is needed");
  }
  std::string error;
  cv::Mat gray;
  if (options_.method == VpMethod::kRobust && image.type() == CV_8UC3) {
    // OpenCV's pixels, faster; the paper preset stays plain OpenCV throughout.
    BgrToGray8(image, gray_);
    gray = gray_;
  } else {
    gray = ToGray8(image, gray_, &error);
  }
  if (gray.empty()) return fail(VpFailure::kUnsupportedImage, error);

  // Large frames are shrunk: the VP does not need more pixels, and the stages scale with them.
  double scale = 1.0;
  if (gray.cols > options_.max_processing_width_px) {
    scale = static_cast<double>(options_.max_processing_width_px) / gray.cols;
    cv::Mat small;
    cv::resize(gray, small, cv::Size(), scale, scale, cv::INTER_AREA);
    gray = small;
  }
  report.scale = scale;
  const cv::Rect2d region = CandidateRegion(gray.size(), options_);
  report.candidate_region =
      cv::Rect2d(region.x / scale, region.y / scale, region.width / scale, region.height / scale);
  // Outdoors only the lower half of the image is processed (paper 3.2).
  const int roi_top = options_.scene == VpScene::kOutdoor ? gray.rows / 2 : 0;
  const cv::Mat roi = gray.rowRange(roi_top, gray.rows);

  // The robust method finds its segments on a reduced copy and refines them on `roi`.
  const int detect_width =
      options_.method == VpMethod::kRobust ? options_.segment_detection_width_px : 0;
  const bool reduce = detect_width > 0 && detect_width < roi.cols;
  if (reduce) {
    const int detect_height = std::max(
        1, static_cast<int>(std::lround(static_cast<double>(roi.rows) * detect_width / roi.cols)));
    // Bilinear: the Gaussian of step 1 that follows takes out what it aliases, and it costs a
    // third of INTER_AREA at a ratio that is not whole (1.6 for 640 to 400). OpenCV's pixels
    // (nav_core/vision/kernels/resize_linear.hpp).
    ResizeLinear8(roi, reduced_, cv::Size(detect_width, detect_height), resize_buffers_);
  }
  const cv::Mat& pre = Preprocess(reduce ? reduced_ : roi, options_, pre_a_, pre_b_, blur_rows_);
  const double fx = static_cast<double>(pre.cols) / roi.cols;
  const double fy = static_cast<double>(pre.rows) / roi.rows;
  report.edges_scale = scale * fx;
  const auto t_pre = clock();
  report.times.preprocess_ms = Ms(t_pre - t_start);

  const CannyThresholds thresholds = AdaptiveCannyThresholds(pre, options_);
  std::vector<ImageLine> lines;
  cv::Mat edges;
  auto t_edges = t_pre;
  if (options_.method == VpMethod::kPaper) {
    cv::Canny(pre, edges, thresholds.low, thresholds.high);
    t_edges = clock();
    // Keep the strongest max_lines, then drop near-vertical and near-horizontal ones (steps 3, 4).
    lines = HoughLinesStrongestFirst(edges, options_, options_.max_lines);
  } else {
    EdgeSegmentOptions so;
    so.angle_tolerance_deg = options_.segment_angle_tolerance_deg;
    so.max_width_px = options_.segment_max_width_px;
    so.min_length_px =
        std::max(3.0, options_.min_segment_length_px * std::min(1.0, pre.cols / 640.0));
    edges = segments_.Edges(pre, thresholds.low, thresholds.high);
    t_edges = clock();
    lines = segments_.Segments(so);
    if (reduce) {
      // Back to `roi`'s pixels (pixel centres map to pixel centres), then measured again there.
      const SegmentRefineOptions ro;
      for (ImageLine& line : lines) {
        const auto up = [&](cv::Point2d p) {
          return cv::Point2d((p.x + 0.5) / fx - 0.5, (p.y + 0.5) / fy - 0.5);
        };
        ImageLine full = ImageLine::FromSegment(up(line.p0), up(line.p1));
        full.use = line.use;
        // Only what step 4 may keep is worth measuring again (a degree's margin either way).
        if (AngleFromVerticalDeg(full) + 1.0 >= options_.reject_vertical_deg &&
            AngleFromHorizontalDeg(full) + 1.0 >= options_.reject_horizontal_deg) {
          RefineSegment(roi, full, ro);
        }
        line = full;
      }
    }
  }
  const auto t_lines = clock();
  report.times.edges_ms = Ms(t_edges - t_pre);
  report.times.lines_ms = Ms(t_lines - t_edges);
  report.lines_detected = static_cast<int>(lines.size());
  for (ImageLine& line : lines) ToInputFrame(line, roi_top, 1.0);
  report.lines_kept = RejectByAngle(lines, options_);
  const auto t_filter = clock();
  report.times.filter_ms = Ms(t_filter - t_lines);
  // The robust method's map is the detector's buffer, rewritten by the next frame.
  if (keep_edges) report.edges = options_.method == VpMethod::kPaper ? edges : edges.clone();

  if (report.lines_kept < 2) {
    for (ImageLine& line : lines) ToInputFrame(line, 0.0, scale);
    report.lines = std::move(lines);
    return fail(VpFailure::kTooFewLines,
                "only " + std::to_string(report.lines_kept) +
                    " usable line(s) in the image; a vanishing point needs at least 2");
  }
  if (options_.method == VpMethod::kPaper) {
    EstimatePaper(lines, region, clock, report);
  } else {
    EstimateRobust(lines, region, clock, report);
  }
  const auto t_refine = clock();
  report.times.refine_ms = Ms(t_refine - t_filter) - report.times.consensus_ms;

  for (ImageLine& line : lines) ToInputFrame(line, 0.0, scale);
  report.lines = std::move(lines);
  if (report.failure != VpFailure::kNone) {
    const VpFailure f = report.failure;
    std::string why = report.reason;
    report.failure = VpFailure::kNone;
    report.vp_frame.reset();
    report.vp_least_squares.reset();
    return fail(f, why);
  }
  report.vp_frame = *report.vp_frame / scale;
  report.vp_least_squares = *report.vp_least_squares / scale;
  report.found = true;
  report.vp_buffered = buffer_.Add(report.vp_least_squares);
  report.deviation =
      Deviation(report.vp_buffered->x, report.principal_point.x, report.image_size.width);
  report.times.total_ms = Ms(clock() - t_start);
  return report;
}

void VanishingPointEstimator::EstimatePaper(std::vector<ImageLine>& lines, cv::Rect2d region,
                                            const StageClock& clock, VpReport& report) const {
  // Step 5: RANSAC over pairs of kept lines, with the adaptive sample count.
  const auto t0 = clock();
  std::vector<int> kept;
  for (int i = 0; i < static_cast<int>(lines.size()); ++i) {
    if (lines[i].use == LineUse::kKept) kept.push_back(i);
  }
  const int k = static_cast<int>(kept.size());
  const PairRansacResult ransac = PairRansac(lines, kept, region, options_);
  report.iterations = ransac.iterations;
  report.times.consensus_ms = Ms(clock() - t0);
  if (!ransac.any_candidate) {
    report.failure = VpFailure::kNoCandidate;
    report.reason = "no two lines meet inside the search band";
    return;
  }
  if (ransac.inliers < options_.min_inliers) {
    report.failure = VpFailure::kNoConsensus;
    report.reason = "the lines do not agree on a vanishing point";
    return;
  }
  const cv::Point2d best = *ransac.vp;
  // Step 7: least squares over the inliers.
  std::vector<ImageLine> inliers;
  for (int i : kept) {
    lines[i].inlier = IsInlier(lines[i], best, options_.sigma_px);
    if (lines[i].inlier) inliers.push_back(lines[i]);
  }
  report.vp_frame = best;
  report.vp_least_squares = LeastSquaresVp(inliers).value_or(best);
  report.inliers = static_cast<int>(inliers.size());
  report.confidence = static_cast<double>(inliers.size()) / k;
}

void VanishingPointEstimator::EstimateRobust(std::vector<ImageLine>& lines, cv::Rect2d region,
                                             const StageClock& clock, VpReport& report) {
  const auto t0 = clock();
  // The lists are the estimator's, kept from frame to frame.
  std::vector<int>& kept = kept_;
  kept.clear();
  for (int i = 0; i < static_cast<int>(lines.size()); ++i) {
    if (lines[i].use == LineUse::kKept) kept.push_back(i);
  }
  std::vector<SegmentGeometry>& geo = geo_;
  geo.clear();
  double total_length = 0;
  for (int i : kept) {
    const ImageLine& l = lines[i];
    SegmentGeometry g;
    g.mid = l.Midpoint();
    g.length = l.LengthPx();
    g.half_length = g.length / 2.0;
    g.dir = (l.p1 - l.p0) / std::max(g.length, 1e-9);
    geo.push_back(g);
    total_length += g.length;
  }
  const double sin_tol = std::sin(DegToRad(options_.inlier_angle_deg));
  const double sin2_tol = sin_tol * sin_tol;
  const SegmentColumns columns(geo, columns_);

  // Candidates: every pair among the longest segments (deterministic, no sampling needed),
  // those meeting inside `where`; the best-scoring one.
  std::vector<int>& order = order_;
  order.resize(kept.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return geo[a].length > geo[b].length; });
  const int h = std::min<int>(static_cast<int>(order.size()), options_.hypothesis_segments);
  // The hypothesis lines' normals, once (Intersect's arithmetic on them, not its four calls
  // of cos and sin a pair: 780 pairs at 40 lines).
  hypothesis_.resize(static_cast<std::size_t>(h));
  for (int a = 0; a < h; ++a) {
    const ImageLine& l = lines[kept[order[a]]];
    hypothesis_[a] = {std::cos(l.theta_rad), std::sin(l.theta_rad), l.rho_px};
  }
  int tried = 0;
  const auto search = [&](const cv::Rect2d& where) {
    double best_score = 0;
    std::optional<cv::Point2d> best;
    for (int a = 0; a < h; ++a) {
      for (int b = a + 1; b < h; ++b) {
        const auto p = Intersect(hypothesis_[a], hypothesis_[b]);
        if (!p || !Inside(where, *p)) continue;
        ++tried;
        const double score = Score(columns, *p, sin2_tol);
        if (score > best_score) {
          best_score = score;
          best = p;
        }
      }
    }
    return best;
  };

  // Step 7, reweighted: least squares over the supporting segments, each weighted by its length
  // over its squared distance to the point, so the residual is the angle it is off by.
  const auto collect = [&](cv::Point2d at, std::vector<ImageLine>* in, std::vector<double>* w) {
    int n = 0;
    double len = 0;
    for (std::size_t j = 0; j < geo.size(); ++j) {
      if (Support(geo[j], at, sin2_tol, nullptr) <= 0.0) continue;
      ++n;
      len += geo[j].length;
      if (in) {
        in->push_back(lines[kept[j]]);
        const double d2 = std::max(1.0, (at.x - geo[j].mid.x) * (at.x - geo[j].mid.x) +
                                            (at.y - geo[j].mid.y) * (at.y - geo[j].mid.y));
        w->push_back(geo[j].length / d2);
      }
    }
    return std::pair<int, double>(n, len);
  };
  struct Settled {
    cv::Point2d candidate, vp;
    int n = 0;
    double confidence = 0;
  };
  const auto settle = [&](cv::Point2d candidate) {
    Settled r;
    r.candidate = r.vp = candidate;
    for (int k = 0; k < options_.refine_iterations; ++k) {
      std::vector<ImageLine>& in = settle_lines_;
      std::vector<double>& w = settle_weights_;
      in.clear();
      w.clear();
      collect(r.vp, &in, &w);
      const auto ls = LeastSquaresVp(in, w);
      // The refined point may move, but not out of the region the candidates came from.
      const double margin = 0.05 * region.width;
      const cv::Rect2d allowed(region.x - margin, region.y - margin, region.width + 2 * margin,
                               region.height + 2 * margin);
      if (!ls || !Inside(allowed, *ls)) break;
      r.vp = *ls;
    }
    const auto [n, len] = collect(r.vp, nullptr, nullptr);
    r.n = n;
    r.confidence = total_length > 0 ? len / total_length : 0.0;
    return r;
  };

  // Temporal reuse: in a stream, the point moves little from frame to frame, so the
  // candidates are first looked for only near the last frame's point. That answer is taken when
  // it is as well supported as the last full search's (track_keep_fraction of its confidence);
  // otherwise, and every track_full_every frames, the whole region is searched again, so a
  // sudden change (a turn into another corridor) is found in the frame it shows.
  std::optional<Settled> result;
  if (options_.track_radius_px > 0 && track_ && tracked_frames_ < options_.track_full_every) {
    const double r = options_.track_radius_px * region.width / 640.0;
    const cv::Rect2d window = cv::Rect2d(track_->x - r, track_->y - r, 2 * r, 2 * r) & region;
    if (const auto best = search(window)) {
      const Settled near = settle(*best);
      if (near.n >= options_.min_inliers &&
          near.confidence >= options_.track_keep_fraction * track_confidence_) {
        result = near;
        report.tracked = true;
      }
    }
  }
  if (!result) {
    if (const auto best = search(region)) result = settle(*best);
  }
  report.iterations = tried;
  report.times.consensus_ms = Ms(clock() - t0);
  if (!result) {
    report.failure = VpFailure::kNoCandidate;
    report.reason = "no two lines meet inside the search band";
    return;
  }
  if (result->n < options_.min_inliers) {
    report.failure = VpFailure::kNoConsensus;
    report.reason = "the lines do not agree on a vanishing point";
    return;
  }
  for (std::size_t j = 0; j < geo.size(); ++j) {
    lines[kept[j]].inlier = Support(geo[j], result->vp, sin2_tol, nullptr) > 0.0;
  }
  report.vp_frame = result->candidate;
  report.vp_least_squares = result->vp;
  report.inliers = result->n;
  report.confidence = result->confidence;
  // What the next frame's search starts from (processed pixels).
  track_ = result->vp;
  if (report.tracked) {
    ++tracked_frames_;
  } else {
    tracked_frames_ = 0;
    track_confidence_ = result->confidence;
  }
}

}  // namespace idog::nav
