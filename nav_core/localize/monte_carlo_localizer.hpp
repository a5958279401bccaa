// Where iDog is on the building's floor plan: Monte Carlo localization (Thrun, Burgard and Fox,
// Probabilistic Robotics, chapter 8; the design of ROS's AMCL). A set of particles, each a pose
// the robot may have in the map frame, is moved by the odometry's motion with its error
// (motion_model.hpp), weighed by how well the laser's returns seen from it lie on the plan's
// walls (likelihood_field.hpp), and drawn again in proportion to the weights, as many as
// KLD-sampling says the belief needs (Fox 2003: many while it is spread out, few once it is
// one place). When the returns fit far worse than they have lately, particles are placed anew
// where the scan fits on the whole plan (augmented MCL, table 8.3, with Lenser and Veloso's
// sensor resetting): a robot carried elsewhere, or started from the wrong place, is found
// again.
//
// It starts from a pose (the caregiver's, or a named place's) or, when the start is unknown,
// from particles over the whole free space. Pure: odometry and scans in, a report out; no
// clock (the odometry's motion, not time, says when a scan is weighed); the random engine is
// seeded from the options, so that a run is repeatable.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include <opencv2/core/types.hpp>

#include "nav_core/common/geometry.hpp"
#include "nav_core/common/status.hpp"
#include "nav_core/localize/floor_plan.hpp"
#include "nav_core/localize/likelihood_field.hpp"
#include "nav_core/localize/motion_model.hpp"

namespace idog::nav {

struct LocalizerOptions {
  // KLD-sampling's bounds on the particles: the least kept once the belief is one place, and
  // the most (a start anywhere, a robot lost). 50 to 200000, min_particles <= max_particles.
  int min_particles = 500;
  int max_particles = 20000;
  // KLD-sampling: the largest error (Kullback-Leibler distance) between the particles and the
  // belief they stand for, and the normal quantile of the bound's confidence (2.33: 99 %).
  double kld_error = 0.05;  // 0.001 to 0.5.
  double kld_z = 2.33;      // 0.5 to 5.
  // The histogram's bins for KLD-sampling: metres a side and degrees of heading (0.05 to 5,
  // 1 to 90).
  double bin_m = 0.5;
  double bin_deg = 10;
  // A scan is weighed once the odometry has moved this far or turned this much since the last
  // one weighed (metres 0 to 2, degrees 0 to 90): a robot standing still learns nothing new.
  double update_min_m = 0.15;
  double update_min_deg = 10;
  // Returns weighed of each scan, spaced evenly across it (10 to 1000).
  int max_returns = 60;
  // The power each return's likelihood is taken to (0.01 to 1): neighbouring returns are not
  // independent, and taken at full weight a scan would make the belief surer than it is (on
  // the three real buildings, 0.5 let a start anywhere settle on the wrong corridor in 3 of 10
  // starts; 0.1 in none, tracking as close).
  double return_weight = 0.1;
  // Augmented MCL's test for being lost: averages of how well the scans fit from the estimate
  // (`fit` below), slow and fast (per weighed scan, 0 < slow < fast <= 1). When the fast one falls
  // under lost_ratio (0.1 to 1) of the slow one, the belief no longer explains what is seen: half
  // of it is placed anew where the scan fits on the whole plan, half kept (at most once every few
  // scans).
  double alpha_slow = 0.001;
  double alpha_fast = 0.2;
  double lost_ratio = 0.7;
  // The estimate is trusted (converged) when this share of the belief lies within
  // converged_std_m (metres, spread of position) and converged_std_deg (heading) of it, and the
  // recent scans fit the plan from it at least converged_fit (0 to 1; see `fit`).
  double converged_share = 0.8;  // 0.1 to 1.
  double converged_fit = 0.5;
  // After a start anywhere, or a belief placed anew, the estimate is not trusted before the
  // robot has gone this far (metres, 0 to 50): in a hall, or a corridor like others, the first
  // scans can fit somewhere else as well, and the way on tells the places apart.
  double trust_after_m = 5.0;
  double converged_std_m = 0.25;
  double converged_std_deg = 6;
  std::uint64_t seed = 1;
  MotionModelOptions motion;
  LikelihoodFieldOptions field;
  Status Validate() const;
};

struct Particle {
  Pose2d pose;  // Map frame.
  double weight = 0;
};

// What the localizer believes after a scan.
struct LocalizationReport {
  bool started = false;    // It has a start (a pose or anywhere).
  bool weighed = false;    // This scan was weighed (else the estimate was only moved on).
  bool converged = false;  // The belief is one place, tight: the pose can be used.
  Pose2d pose;             // The best estimate, map frame: the heaviest cluster's mean.
  double std_xy_m = 0;     // The cluster's spread: position (root of the trace) and heading.
  double std_yaw_rad = 0;
  double cluster_share = 0;  // Of the belief, 0 to 1, within the cluster.
  // How well the scan fits the plan from the estimate: the returns' mean likelihood over that of
  // a return exactly on a wall, 0 to 1 (0.5 and above is a good fit in a building as mapped);
  // and its average over the last few scans weighed.
  double fit = 0;
  double recent_fit = 0;
  int particles = 0;
  double effective_particles = 0;  // 1 / sum of squared weights, before resampling.
  bool resampled = false;
  int placed_anew = 0;  // Particles placed anew where this scan fits (a start anywhere, lost).
};

// KLD-sampling's bound (Fox 2003, eq. 9): the particles needed so that, with the confidence
// the normal quantile z gives, the Kullback-Leibler distance between the particles and the
// belief they stand for stays under `error`, when the belief covers `bins` bins (1 for one).
double KldSampleSize(int bins, double error, double z);

// `count` indices drawn in proportion to `weights` (not all zero), each draw independent.
std::vector<std::size_t> DrawByWeight(const std::vector<double>& weights, std::size_t count,
                                      std::mt19937_64& rng);

class MonteCarloLocalizer {
 public:
  // The plan is shared, held for the localizer's life. Options must have passed Validate().
  MonteCarloLocalizer(std::shared_ptr<const FloorPlan> plan, const LocalizerOptions& options);

  // A known start: min_particles spread normally about `pose` (map frame).
  void StartAt(const Pose2d& pose, double std_xy_m, double std_yaw_rad);
  // An unknown start: anywhere on the free space, any heading. The first scan places
  // max_particles where it fits (sensor resetting: many poses drawn over the free space, kept
  // in proportion to how well the scan fits from each).
  void StartAnywhere();

  // One scan: the odometry's pose when it was taken (odometry frame), its returns in the robot
  // frame (ScanToPoints). Before a start, the report says not started.
  LocalizationReport Update(const Pose2d& odometry,
                            const std::vector<cv::Point2d>& returns_robot_frame);

  const std::vector<Particle>& particles() const { return particles_; }
  const LocalizationReport& last() const { return last_; }
  const FloorPlan& plan() const { return *plan_; }
  const LikelihoodField& field() const { return field_; }

 private:
  Pose2d RandomFreePose();
  // `count` poses drawn over the free space in proportion to how well `returns` fit from them.
  std::vector<Pose2d> PlaceByScan(std::size_t count, const std::vector<cv::Point2f>& returns);
  std::vector<cv::Point2f> PickReturns(const std::vector<cv::Point2d>& returns) const;
  void Weigh(const std::vector<cv::Point2f>& returns);
  void Estimate(const std::vector<cv::Point2f>& returns);
  void Resample();
  // Every particle placed anew where the scan fits; the estimate from them.
  void PlaceAllByScan(const std::vector<cv::Point2f>& returns);
  // Half of max_particles drawn from the belief, half placed where the scan fits.
  void PlaceHalfByScan(const std::vector<cv::Point2f>& returns);
  std::int64_t BinOf(const Pose2d& pose) const;

  std::shared_ptr<const FloorPlan> plan_;
  LocalizerOptions options_;
  LikelihoodField field_;
  std::mt19937_64 rng_;
  std::vector<Particle> particles_;
  LocalizationReport last_;
  bool have_odometry_ = false;
  bool weigh_next_ = false;     // The first scan after a start is weighed whatever the motion.
  bool place_by_scan_ = false;  // A start anywhere waits for its first scan.
  Pose2d odometry_at_weighing_;
  double w_slow_ = 0, w_fast_ = 0;
  double recent_fit_ = -1;  // Below 0: no scan weighed since the start.
  int weighed_since_placing_ = 0;
  double untrusted_m_ = 0;  // Still to go before the estimate can be trusted.
  double effective_ = 0;
};

}  // namespace idog::nav
