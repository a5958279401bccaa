#include "nav_core/localize/monte_carlo_localizer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>

namespace idog::nav {
namespace {

// A particle standing where no one can stand (in a wall, or in unmapped space) is this much
// less likely, in log terms before the returns' power: not impossible, for a free space drawn a
// cell too narrow must not lose the robot standing at its edge.
constexpr double kOffFloorLogPenalty = 40.0;
// Fewer returns than this say nothing about where the robot is (a laser looking into the open).
constexpr std::size_t kMinReturns = 8;
// Placing particles where the scan fits: this many poses drawn over the free space for each
// one kept (and no more than kMostCandidates in all).
constexpr std::size_t kCandidatesPerPlaced = 10;
constexpr std::size_t kMostCandidates = 400000;
// Placed anew where the scan fits, the belief is given this many weighed scans to settle before
// it can be found lost again (and the work of placing is not done at every scan).
constexpr int kScansBetweenPlacings = 5;
// The weight of the latest scan in the recent fit.
constexpr double kRecentFitWeight = 0.3;

}  // namespace

double KldSampleSize(int bins, double error, double z) {
  // The chi-square quantile with k - 1 degrees of freedom in the Wilson-Hilferty form.
  if (bins <= 1) return 1;
  const double km1 = bins - 1;
  const double a = 2.0 / (9.0 * km1);
  const double b = 1.0 - a + std::sqrt(a) * z;
  return km1 / (2.0 * error) * b * b * b;
}

std::vector<std::size_t> DrawByWeight(const std::vector<double>& weights, std::size_t count,
                                      std::mt19937_64& rng) {
  std::vector<double> cumulative(weights.size());
  double run = 0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    run += std::max(weights[i], 0.0);
    cumulative[i] = run;
  }
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::size_t> out(count);
  for (std::size_t& i : out) {
    // The first index whose cumulative weight passes the draw: a zero weight is never drawn.
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), unit(rng) * run);
    i = std::min(static_cast<std::size_t>(it - cumulative.begin()), weights.size() - 1);
  }
  return out;
}

Status LocalizerOptions::Validate() const {
  if (!(min_particles >= 50 && min_particles <= 200000)) {
    return Status::Error("min_particles must be 50 to 200000");
  }
  if (!(max_particles >= min_particles && max_particles <= 200000)) {
    return Status::Error("max_particles must be min_particles to 200000");
  }
  if (!(kld_error >= 0.001 && kld_error <= 0.5))
    return Status::Error("kld_error must be 0.001 to 0.5");
  if (!(kld_z >= 0.5 && kld_z <= 5)) return Status::Error("kld_z must be 0.5 to 5");
  if (!(bin_m >= 0.05 && bin_m <= 5)) return Status::Error("bin_m must be 0.05 to 5 metres");
  if (!(bin_deg >= 1 && bin_deg <= 90)) return Status::Error("bin_deg must be 1 to 90 degrees");
  if (!(update_min_m >= 0 && update_min_m <= 2)) {
    return Status::Error("update_min_m must be 0 to 2 metres");
  }
  if (!(update_min_deg >= 0 && update_min_deg <= 90)) {
    return Status::Error("update_min_deg must be 0 to 90 degrees");
  }
  if (!(max_returns >= 10 && max_returns <= 1000))
    return Status::Error("max_returns must be 10 to 1000");
  if (!(return_weight >= 0.01 && return_weight <= 1)) {
    return Status::Error("return_weight must be 0.01 to 1");
  }
  if (!(alpha_slow > 0 && alpha_slow < alpha_fast && alpha_fast <= 1)) {
    return Status::Error("alpha_slow and alpha_fast must be 0 < alpha_slow < alpha_fast <= 1");
  }
  if (!(lost_ratio >= 0.1 && lost_ratio <= 1)) return Status::Error("lost_ratio must be 0.1 to 1");
  if (!(trust_after_m >= 0 && trust_after_m <= 50)) {
    return Status::Error("trust_after_m must be 0 to 50 metres");
  }
  if (!(converged_fit >= 0 && converged_fit <= 1)) {
    return Status::Error("converged_fit must be 0 to 1");
  }
  if (!(converged_share >= 0.1 && converged_share <= 1)) {
    return Status::Error("converged_share must be 0.1 to 1");
  }
  if (!(converged_std_m > 0 && converged_std_m <= 5)) {
    return Status::Error("converged_std_m must be above 0 and at most 5 metres");
  }
  if (!(converged_std_deg > 0 && converged_std_deg <= 90)) {
    return Status::Error("converged_std_deg must be above 0 and at most 90 degrees");
  }
  if (Status s = motion.Validate(); !s.ok()) return Status::Error("motion: " + s.message());
  if (Status s = field.Validate(); !s.ok()) return Status::Error("field: " + s.message());
  return Status::Ok();
}

MonteCarloLocalizer::MonteCarloLocalizer(std::shared_ptr<const FloorPlan> plan,
                                         const LocalizerOptions& options)
    : plan_(std::move(plan)),
      options_(options),
      field_(*plan_, options.field),
      rng_(options.seed) {}

Pose2d MonteCarloLocalizer::RandomFreePose() {
  const auto& cells = plan_->free_cells();
  std::uniform_int_distribution<std::size_t> pick(0, cells.size() - 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const cv::Point2i c = plan_->CellAt(cells[pick(rng_)]);
  const double res = plan_->resolution_m();
  const cv::Point2d o = plan_->origin_m();
  return {o.x + (c.x + unit(rng_)) * res, o.y + (c.y + unit(rng_)) * res,
          (2 * unit(rng_) - 1) * std::numbers::pi};
}

std::vector<Pose2d> MonteCarloLocalizer::PlaceByScan(std::size_t count,
                                                     const std::vector<cv::Point2f>& returns) {
  const std::size_t n = std::min(count * kCandidatesPerPlaced, std::max(kMostCandidates, count));
  std::vector<Pose2d> candidates(n);
  std::vector<double> log_w(n);
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    candidates[i] = RandomFreePose();
    log_w[i] = options_.return_weight * field_.ScanLogLikelihood(candidates[i], returns);
    best = std::max(best, log_w[i]);
  }
  for (double& w : log_w) w = std::exp(w - best);
  std::vector<Pose2d> out;
  out.reserve(count);
  for (std::size_t i : DrawByWeight(log_w, count, rng_)) out.push_back(candidates[i]);
  return out;
}

void MonteCarloLocalizer::StartAt(const Pose2d& pose, double std_xy_m, double std_yaw_rad) {
  std::normal_distribution<double> unit(0.0, 1.0);
  place_by_scan_ = false;
  particles_.assign(static_cast<std::size_t>(options_.min_particles), {});
  const double w = 1.0 / static_cast<double>(particles_.size());
  for (Particle& p : particles_) {
    p.pose = {pose.x_m + std_xy_m * unit(rng_), pose.y_m + std_xy_m * unit(rng_),
              WrapAngle(pose.yaw_rad + std_yaw_rad * unit(rng_))};
    p.weight = w;
  }
  have_odometry_ = false;
  weigh_next_ = true;
  w_slow_ = w_fast_ = 0;
  recent_fit_ = -1;
  weighed_since_placing_ = 0;
  untrusted_m_ = 0;
  last_ = {};
  last_.started = true;
  last_.pose = pose;
  last_.std_xy_m = std_xy_m;
  last_.std_yaw_rad = std_yaw_rad;
  last_.particles = static_cast<int>(particles_.size());
}

void MonteCarloLocalizer::StartAnywhere() {
  // Until the first scan, the belief is even over the free space: a sample of it stands for it.
  particles_.assign(static_cast<std::size_t>(options_.min_particles), {});
  const double w = 1.0 / static_cast<double>(particles_.size());
  for (Particle& p : particles_) p = {RandomFreePose(), w};
  place_by_scan_ = true;
  have_odometry_ = false;
  weigh_next_ = true;
  w_slow_ = w_fast_ = 0;
  recent_fit_ = -1;
  weighed_since_placing_ = 0;
  untrusted_m_ = options_.trust_after_m;
  last_ = {};
  last_.started = true;
  last_.particles = static_cast<int>(particles_.size());
}

std::vector<cv::Point2f> MonteCarloLocalizer::PickReturns(
    const std::vector<cv::Point2d>& returns) const {
  std::vector<cv::Point2f> out;
  const std::size_t n = returns.size();
  const auto want = static_cast<std::size_t>(options_.max_returns);
  if (n == 0) return out;
  out.reserve(std::min(n, want));
  // Evenly across the scan, the first and the last among them.
  if (n <= want) {
    for (const cv::Point2d& p : returns) out.emplace_back(p);
    return out;
  }
  for (std::size_t i = 0; i < want; ++i) {
    out.emplace_back(returns[i * (n - 1) / (want - 1)]);
  }
  return out;
}

LocalizationReport MonteCarloLocalizer::Update(
    const Pose2d& odometry, const std::vector<cv::Point2d>& returns_robot_frame) {
  if (particles_.empty()) return last_;
  if (!have_odometry_) {
    odometry_at_weighing_ = odometry;
    have_odometry_ = true;
  }
  const double moved = std::hypot(odometry.x_m - odometry_at_weighing_.x_m,
                                  odometry.y_m - odometry_at_weighing_.y_m);
  const double turned = std::abs(WrapAngle(odometry.yaw_rad - odometry_at_weighing_.yaw_rad));
  const std::vector<cv::Point2f> returns = PickReturns(returns_robot_frame);
  const bool due =
      weigh_next_ || moved >= options_.update_min_m || turned >= DegToRad(options_.update_min_deg);
  if (!due || returns.size() < kMinReturns) {
    // Nothing weighed: the estimate moves on with the odometry, the particles wait for the
    // whole move (its error is drawn once, for the move as a whole).
    LocalizationReport r = last_;
    r.weighed = false;
    r.resampled = false;
    r.placed_anew = 0;
    r.pose = ApplyOdometry(last_.pose, odometry_at_weighing_, odometry);
    return r;
  }
  const Pose2d before = odometry_at_weighing_;
  odometry_at_weighing_ = odometry;
  weigh_next_ = false;
  untrusted_m_ = std::max(0.0, untrusted_m_ - moved);
  if (place_by_scan_) {
    // The start anywhere's first scan: the particles are drawn where it fits.
    place_by_scan_ = false;
    PlaceAllByScan(returns);
    return last_;
  }
  for (Particle& p : particles_) {
    p.pose = SampleOdometryMotion(p.pose, before, odometry, options_.motion, rng_);
  }
  Weigh(returns);
  ++weighed_since_placing_;
  Estimate(returns);
  // Augmented MCL's averages, of how well the scans fit from the estimate (the belief's own
  // average fit falls whenever its particles spread, as after a turn, and says nothing then).
  if (w_slow_ == 0) {
    w_slow_ = w_fast_ = last_.fit;
  } else {
    w_slow_ += options_.alpha_slow * (last_.fit - w_slow_);
    w_fast_ += options_.alpha_fast * (last_.fit - w_fast_);
  }
  if (w_fast_ < options_.lost_ratio * w_slow_ && weighed_since_placing_ >= kScansBetweenPlacings) {
    // Lost, or so it seems: what is seen has fitted far worse of late than it used to (a crowd
    // round the robot does that too). Half the belief is placed where the scan fits, half
    // kept, and the scans to come choose between them.
    PlaceHalfByScan(returns);
    return last_;
  }
  last_.weighed = true;
  last_.resampled = false;
  last_.placed_anew = 0;
  if (effective_ < 0.5 * static_cast<double>(particles_.size())) Resample();
  return last_;
}

void MonteCarloLocalizer::PlaceHalfByScan(const std::vector<cv::Point2f>& returns) {
  const auto half = static_cast<std::size_t>(options_.max_particles) / 2;
  std::vector<double> weights(particles_.size());
  for (std::size_t i = 0; i < particles_.size(); ++i) weights[i] = particles_[i].weight;
  std::vector<Particle> next;
  next.reserve(2 * half);
  for (std::size_t i : DrawByWeight(weights, half, rng_)) next.push_back({particles_[i].pose, 0});
  for (const Pose2d& p : PlaceByScan(half, returns)) next.push_back({p, 0});
  const double w = 1.0 / static_cast<double>(next.size());
  for (Particle& p : next) p.weight = w;
  particles_ = std::move(next);
  effective_ = static_cast<double>(particles_.size());
  w_fast_ = w_slow_;
  weighed_since_placing_ = 0;
  untrusted_m_ = options_.trust_after_m;
  Estimate(returns);
  last_.weighed = true;
  last_.resampled = true;
  last_.placed_anew = static_cast<int>(half);
}

void MonteCarloLocalizer::PlaceAllByScan(const std::vector<cv::Point2f>& returns) {
  // The scan is counted in the draw: the particles are weighed even.
  const std::vector<Pose2d> placed =
      PlaceByScan(static_cast<std::size_t>(options_.max_particles), returns);
  particles_.assign(placed.size(), {});
  const double w = 1.0 / static_cast<double>(placed.size());
  for (std::size_t i = 0; i < placed.size(); ++i) particles_[i] = {placed[i], w};
  effective_ = static_cast<double>(placed.size());
  // The fit's fast average starts again from the slow one, and the recent fit from nothing: the
  // new belief has to earn its trust.
  w_fast_ = w_slow_;
  recent_fit_ = -1;
  weighed_since_placing_ = 0;
  untrusted_m_ = options_.trust_after_m;
  Estimate(returns);
  last_.weighed = true;
  last_.resampled = true;
  last_.placed_anew = static_cast<int>(placed.size());
}

void MonteCarloLocalizer::Weigh(const std::vector<cv::Point2f>& returns) {
  std::vector<double> log_l(particles_.size());
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const Particle& p = particles_[i];
    double l = field_.ScanLogLikelihood(p.pose, returns);
    if (!plan_->FreeAt({p.pose.x_m, p.pose.y_m})) l -= kOffFloorLogPenalty / options_.return_weight;
    log_l[i] = l;
    best = std::max(best, l);
  }
  double total = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    particles_[i].weight *= std::exp(options_.return_weight * (log_l[i] - best));
    total += particles_[i].weight;
  }
  double sum_sq = 0;
  if (!(total > 0) || !std::isfinite(total)) {
    // Every particle was weighed to nothing: the belief starts again, even.
    const double w = 1.0 / static_cast<double>(particles_.size());
    for (Particle& p : particles_) p.weight = w;
    sum_sq = w;
  } else {
    for (Particle& p : particles_) {
      p.weight /= total;
      sum_sq += p.weight * p.weight;
    }
  }
  effective_ = 1.0 / sum_sq;
}

void MonteCarloLocalizer::Estimate(const std::vector<cv::Point2f>& returns) {
  // The heaviest 1 m square's particles, then everything within a metre and 30 degrees of their
  // mean: one place's mean, not the mean of two places.
  struct Acc {
    double w = 0, x = 0, y = 0, c = 0, s = 0;
    void Add(const Pose2d& p, double wt) {
      w += wt;
      x += wt * p.x_m;
      y += wt * p.y_m;
      c += wt * std::cos(p.yaw_rad);
      s += wt * std::sin(p.yaw_rad);
    }
  };
  std::unordered_map<std::int64_t, Acc> squares;
  for (const Particle& p : particles_) {
    const auto gx = static_cast<std::int64_t>(std::floor(p.pose.x_m));
    const auto gy = static_cast<std::int64_t>(std::floor(p.pose.y_m));
    squares[gx * 1000003 + gy].Add(p.pose, p.weight);
  }
  const Acc* heaviest = nullptr;
  for (const auto& [key, acc] : squares) {
    if (heaviest == nullptr || acc.w > heaviest->w) heaviest = &acc;
  }
  const double cx = heaviest->x / heaviest->w, cy = heaviest->y / heaviest->w;
  const double cyaw = std::atan2(heaviest->s, heaviest->c);
  constexpr double kReachM = 1.0, kReachRad = 30 * std::numbers::pi / 180;
  Acc cluster;
  for (const Particle& p : particles_) {
    if (std::hypot(p.pose.x_m - cx, p.pose.y_m - cy) > kReachM) continue;
    if (std::abs(WrapAngle(p.pose.yaw_rad - cyaw)) > kReachRad) continue;
    cluster.Add(p.pose, p.weight);
  }
  LocalizationReport& r = last_;
  r.started = true;
  if (cluster.w <= 0) cluster = *heaviest;
  r.pose = {cluster.x / cluster.w, cluster.y / cluster.w, std::atan2(cluster.s, cluster.c)};
  double var_xy = 0, var_yaw = 0;
  for (const Particle& p : particles_) {
    const double dx = p.pose.x_m - r.pose.x_m, dy = p.pose.y_m - r.pose.y_m;
    const double dyaw = WrapAngle(p.pose.yaw_rad - r.pose.yaw_rad);
    if (std::hypot(dx, dy) > kReachM || std::abs(dyaw) > kReachRad) continue;
    var_xy += p.weight * (dx * dx + dy * dy);
    var_yaw += p.weight * dyaw * dyaw;
  }
  r.std_xy_m = std::sqrt(var_xy / cluster.w);
  r.std_yaw_rad = std::sqrt(var_yaw / cluster.w);
  r.cluster_share = std::min(1.0, cluster.w);
  double fit = 0;
  const double best = field_.best_log_likelihood();
  const double c = std::cos(r.pose.yaw_rad), s = std::sin(r.pose.yaw_rad);
  for (const cv::Point2f& p : returns) {
    const cv::Point2d w{r.pose.x_m + c * p.x - s * p.y, r.pose.y_m + s * p.x + c * p.y};
    fit += std::exp(field_.LogLikelihood(w) - best);
  }
  r.fit = returns.empty() ? 0 : fit / static_cast<double>(returns.size());
  recent_fit_ = recent_fit_ < 0 ? r.fit : recent_fit_ + kRecentFitWeight * (r.fit - recent_fit_);
  r.recent_fit = recent_fit_;
  r.converged = r.cluster_share >= options_.converged_share &&
                r.std_xy_m <= options_.converged_std_m &&
                r.std_yaw_rad <= DegToRad(options_.converged_std_deg) &&
                r.recent_fit >= options_.converged_fit && untrusted_m_ <= 0;
  r.particles = static_cast<int>(particles_.size());
  r.effective_particles = effective_;
}

std::int64_t MonteCarloLocalizer::BinOf(const Pose2d& p) const {
  const auto bx = static_cast<std::int64_t>(std::floor(p.x_m / options_.bin_m));
  const auto by = static_cast<std::int64_t>(std::floor(p.y_m / options_.bin_m));
  const auto ba = static_cast<std::int64_t>(
      std::floor((p.yaw_rad + std::numbers::pi) / DegToRad(options_.bin_deg)));
  return (bx * 100003 + by) * 1009 + ba;
}

void MonteCarloLocalizer::Resample() {
  std::vector<double> weights(particles_.size());
  for (std::size_t i = 0; i < particles_.size(); ++i) weights[i] = particles_[i].weight;
  // KLD-sampling: draw until there are as many as the bins drawn into so far need. The draws
  // are made in batches of the least count, so that the bound is met without drawing one at a
  // time.
  std::vector<Particle> drawn;
  std::unordered_set<std::int64_t> bins;
  auto target = static_cast<std::size_t>(options_.min_particles);
  const auto most = static_cast<std::size_t>(options_.max_particles);
  const auto batch = static_cast<std::size_t>(options_.min_particles);
  while (drawn.size() < target) {
    for (std::size_t i : DrawByWeight(weights, std::min(batch, most - drawn.size()), rng_)) {
      drawn.push_back({particles_[i].pose, 0});
      if (bins.insert(BinOf(particles_[i].pose)).second) {
        const double bound =
            KldSampleSize(static_cast<int>(bins.size()), options_.kld_error, options_.kld_z);
        target =
            std::max(target, static_cast<std::size_t>(std::min(bound, static_cast<double>(most))));
      }
    }
  }
  const double w = 1.0 / static_cast<double>(drawn.size());
  for (Particle& p : drawn) p.weight = w;
  particles_ = std::move(drawn);
  last_.resampled = true;
}

}  // namespace idog::nav
