// Monte Carlo localization: the motion model, the likelihood field against drawn plans, the
// draw by weight and KLD-sampling's bound, then the localizer on the three real buildings: the
// SLAM-corrected laser logs in ../shared/data/lidar are the truth, the floor plans in
// ../shared/data/maps were made from them, and iDog's sensors are stood in for: the returns as
// the URG-04LX would have them (within its 5.6 m), and odometry drawn from the true motion with
// a Create's errors (a scale off by a few per cent, slip on every move).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "devices/sim/occupancy_map.hpp"
#include "nav_core/localize/floor_plan.hpp"
#include "nav_core/localize/likelihood_field.hpp"
#include "nav_core/localize/monte_carlo_localizer.hpp"
#include "nav_core/localize/motion_model.hpp"
#include "tests/support/carmen_log.hpp"

namespace idog::nav {
namespace {

constexpr double kPi = std::numbers::pi;

// A plan drawn in the test: a room of w x h metres at 5 cm, walls a cell thick (occupied), the
// inside free, the outside unknown; `extra` draws occupied boxes (image coordinates).
FloorPlan DrawnRoom(double w_m, double h_m, const std::vector<cv::Rect>& extra = {}) {
  const double res = 0.05;
  const int cols = static_cast<int>(std::lround(w_m / res)) + 4;
  const int rows = static_cast<int>(std::lround(h_m / res)) + 4;
  cv::Mat free_mask(rows, cols, CV_8UC1, cv::Scalar(0)),
      occupied(rows, cols, CV_8UC1, cv::Scalar(0));
  cv::rectangle(occupied, cv::Rect(1, 1, cols - 2, rows - 2), cv::Scalar(255), 1);
  free_mask(cv::Rect(2, 2, cols - 4, rows - 4)).setTo(255);
  for (const cv::Rect& r : extra) {
    occupied(r).setTo(255);
    free_mask(r).setTo(0);
  }
  return FloorPlan(free_mask, occupied, res, {-0.1, -0.1});
}

// ---- The motion model ----

TEST(MotionModel, WithoutErrorAMoveIsTheOdometrysMoveTakenInTheRobotsOwnFrame) {
  // The odometry turned 90 degrees left and went 1 m ahead: from a particle facing west that is
  // a metre south (its left), whatever frame the odometry counts in.
  const Pose2d before{5, 5, 0}, after{5 + 1, 5, kPi / 2};
  const Pose2d moved = ApplyOdometry({0, 0, kPi}, before, after);
  EXPECT_NEAR(moved.x_m, -1, 1e-9);
  EXPECT_NEAR(moved.y_m, 0, 1e-9);
  EXPECT_NEAR(std::abs(moved.yaw_rad), kPi / 2, 1e-9);
  EXPECT_LT(moved.yaw_rad, 0);

  MotionModelOptions none{
      .rot_per_rot = 0, .rot_per_trans = 0, .trans_per_trans = 0, .trans_per_rot = 0};
  std::mt19937_64 rng(3);
  const Pose2d drawn = SampleOdometryMotion({0, 0, kPi}, before, after, none, rng);
  EXPECT_NEAR(drawn.x_m, moved.x_m, 1e-12);
  EXPECT_NEAR(drawn.y_m, moved.y_m, 1e-12);
}

TEST(MotionModel, DrawnMovesCentreOnTheOdometryAndSpreadAsTheModelSays) {
  // Each part of the model alone: a 2 m run with trans_per_trans 0.08 is 2 m +- 0.16 m, and
  // with rot_per_trans 0.1 each of its two turns is out by 0.2 rad a standard deviation.
  const Pose2d before{0, 0, 0}, after{2, 0, 0};
  const int n = 20000;
  std::mt19937_64 rng(7);
  const MotionModelOptions run_only{
      .rot_per_rot = 0, .rot_per_trans = 0, .trans_per_trans = 0.08, .trans_per_rot = 0};
  double sum = 0, sum_sq = 0, worst_y = 0;
  for (int i = 0; i < n; ++i) {
    const Pose2d p = SampleOdometryMotion({0, 0, 0}, before, after, run_only, rng);
    sum += p.x_m;
    sum_sq += p.x_m * p.x_m;
    worst_y = std::max(worst_y, std::abs(p.y_m));
  }
  const double mean = sum / n, sd = std::sqrt(sum_sq / n - mean * mean);
  EXPECT_NEAR(mean, 2.0, 0.005);
  EXPECT_NEAR(sd, 0.16, 0.005);
  EXPECT_LT(worst_y, 1e-9);

  const MotionModelOptions turns_only{
      .rot_per_rot = 0, .rot_per_trans = 0.1, .trans_per_trans = 0, .trans_per_rot = 0};
  double sum_yaw = 0, sum_yaw_sq = 0, sum_y = 0;
  for (int i = 0; i < n; ++i) {
    const Pose2d p = SampleOdometryMotion({0, 0, 0}, before, after, turns_only, rng);
    sum_yaw += p.yaw_rad;
    sum_yaw_sq += p.yaw_rad * p.yaw_rad;
    sum_y += p.y_m;
  }
  EXPECT_NEAR(sum_yaw / n, 0.0, 0.005);
  EXPECT_NEAR(sum_y / n, 0.0, 0.01);
  // The heading's error is the two turns' errors added: in quadrature, sqrt(2) * 0.2 rad.
  EXPECT_NEAR(std::sqrt(sum_yaw_sq / n), std::sqrt(2.0) * 0.2, 0.01);
}

TEST(MotionModel, AStepBackwardsIsAShortRunBackNotAHalfTurn) {
  const MotionModelOptions o;
  std::mt19937_64 rng(11);
  const Pose2d before{0, 0, 0}, after{-0.3, 0, 0};
  double worst_yaw = 0, sum_x = 0;
  for (int i = 0; i < 2000; ++i) {
    const Pose2d p = SampleOdometryMotion({0, 0, 0}, before, after, o, rng);
    worst_yaw = std::max(worst_yaw, std::abs(p.yaw_rad));
    sum_x += p.x_m;
  }
  EXPECT_NEAR(sum_x / 2000, -0.3, 0.01);
  // Read as a half turn and a run, the half turn's error would spread the heading by
  // rot_per_rot * pi (0.47 rad a standard deviation).
  EXPECT_LT(worst_yaw, 0.25);
}

// ---- The likelihood field ----

TEST(LikelihoodField, AReturnIsLikelyAsItIsNearAWallOfThePlan) {
  const FloorPlan plan = DrawnRoom(4, 3);
  const LikelihoodFieldOptions o;
  const LikelihoodField field(plan, o);
  // The west wall's cells are at x -0.05..0 (cell column 1): a point 0.5 m inside is ~0.5 m away.
  const cv::Point2d on_wall = plan.CentreOf({1, 30});
  EXPECT_NEAR(field.DistanceToWall(on_wall), 0, 1e-6);
  EXPECT_NEAR(field.LogLikelihood(on_wall), field.best_log_likelihood(), 1e-5);
  EXPECT_NEAR(field.DistanceToWall(on_wall + cv::Point2d(0.5, 0)), 0.5, 0.026);
  EXPECT_NEAR(field.DistanceToWall(on_wall + cv::Point2d(0.2, 0)), 0.2, 0.026);
  // Far from every wall, only the random share explains a return; outside the map too.
  EXPECT_NEAR(field.LogLikelihood({2.0, 1.5}), std::log(o.z_rand / o.max_range_m), 1e-3);
  EXPECT_FLOAT_EQ(field.LogLikelihood({-50, 0}), field.worst_log_likelihood());
  EXPECT_GT(field.LogLikelihood(on_wall + cv::Point2d(0.05, 0)),
            field.LogLikelihood(on_wall + cv::Point2d(0.2, 0)));
}

TEST(LikelihoodField, DistancesAreTheNearestOccupiedCellsAsCountedOneByOne) {
  const FloorPlan plan = DrawnRoom(5, 4, {cv::Rect(30, 40, 6, 10), cv::Rect(70, 20, 3, 3)});
  LikelihoodFieldOptions o;
  o.max_distance_m = 10;
  const LikelihoodField field(plan, o);
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> col(0, plan.cols() - 1), row(0, plan.rows() - 1);
  for (int k = 0; k < 300; ++k) {
    const cv::Point2i c{col(rng), row(rng)};
    double best = 1e9;
    for (int y = 0; y < plan.rows(); ++y) {
      for (int x = 0; x < plan.cols(); ++x) {
        if (plan.Occupied({x, y})) best = std::min(best, std::hypot(x - c.x, y - c.y));
      }
    }
    EXPECT_NEAR(field.DistanceToWall(plan.CentreOf(c)), best * 0.05, 1e-4) << c;
  }
}

TEST(LikelihoodField, AScanFitsBestFromWhereItWasTaken) {
  // A room with a box in it, returns drawn by casting from a pose; the same scan from 0.3 m
  // away or 10 degrees turned fits worse.
  const FloorPlan plan = DrawnRoom(6, 4, {cv::Rect(40, 20, 10, 6)});
  const LikelihoodField field(plan, {});
  const Pose2d truth{1.5, 1.2, 0.3};
  std::vector<cv::Point2f> returns;
  for (int i = 0; i < 120; ++i) {
    const double a = -2.0 + 4.0 * i / 119;
    for (double r = 0.05; r < 5.6; r += 0.01) {
      const cv::Point2d w = truth.ToWorld({r * std::cos(a), r * std::sin(a)});
      if (plan.Occupied(plan.CellOf(w))) {
        returns.emplace_back(static_cast<float>(r * std::cos(a)),
                             static_cast<float>(r * std::sin(a)));
        break;
      }
    }
  }
  ASSERT_GT(returns.size(), 100u);
  const double at_truth = field.ScanLogLikelihood(truth, returns);
  EXPECT_GT(at_truth, field.ScanLogLikelihood({1.8, 1.2, 0.3}, returns));
  EXPECT_GT(at_truth, field.ScanLogLikelihood({1.5, 1.2, 0.3 + 10 * kPi / 180}, returns));
  EXPECT_GT(at_truth, field.ScanLogLikelihood({1.5, 0.9, 0.3}, returns));
}

// ---- Drawing by weight, KLD-sampling ----

TEST(Resampling, IndicesAreDrawnInProportionToTheWeightsAndAZeroWeightNever) {
  std::mt19937_64 rng(13);
  const std::vector<double> w = {0.1, 0.0, 0.6, 0.3};
  const auto drawn = DrawByWeight(w, 100000, rng);
  std::vector<int> count(4, 0);
  for (std::size_t i : drawn) ++count[i];
  EXPECT_EQ(count[1], 0);
  EXPECT_NEAR(count[0] / 1e5, 0.1, 0.005);
  EXPECT_NEAR(count[2] / 1e5, 0.6, 0.005);
  EXPECT_NEAR(count[3] / 1e5, 0.3, 0.005);
}

TEST(Resampling, KldBoundIsTheChiSquareQuantileOverTwiceTheError) {
  // chi-square 0.99 quantiles: 6.635 with 1 degree of freedom, 135.807 with 100.
  EXPECT_NEAR(KldSampleSize(2, 0.05, 2.326), 66.35, 0.7);
  EXPECT_NEAR(KldSampleSize(101, 0.05, 2.326), 1358.07, 3);
  EXPECT_EQ(KldSampleSize(1, 0.05, 2.326), 1);
  EXPECT_GT(KldSampleSize(500, 0.05, 2.326), KldSampleSize(100, 0.05, 2.326));
}

// ---- The real buildings ----

#if defined(IDOG_LIDAR_DIR) && defined(IDOG_MAPS_DIR)

struct Building {
  const char* name;
  const char* log;
  const char* map;
};

const Building kBuildings[] = {
    {"intel", "intel-lab/intel-corrected.log", "intel.yaml"},
    {"csail", "mit-csail/csail-corrected.log", "csail.yaml"},
    {"freiburg", "freiburg-079/freiburg-079-corrected.log", "freiburg-079.yaml"},
};

std::shared_ptr<const FloorPlan> LoadPlan(const Building& b) {
  const auto load = devices::sim::LoadOccupancyMap(std::string(IDOG_MAPS_DIR) + "/" + b.map);
  if (!load.map) return nullptr;
  return std::make_shared<FloorPlan>(load.free_mask, load.occupied_mask, load.resolution_m,
                                     load.origin_m);
}

const std::vector<testing::CarmenScan>& Scans(const Building& b) {
  static std::map<std::string, std::vector<testing::CarmenScan>> cache;
  auto& s = cache[b.name];
  if (s.empty()) s = testing::LoadAllCarmenScans(std::string(IDOG_LIDAR_DIR) + "/" + b.log);
  return s;
}

Pose2d TruthOf(const testing::CarmenScan& s) { return {s.x_m, s.y_m, s.theta_rad}; }

// The move from a to b in a's own frame.
Pose2d Between(const Pose2d& a, const Pose2d& b) {
  const cv::Point2d d = a.VectorToRobot({b.x_m - a.x_m, b.y_m - a.y_m});
  return {d.x, d.y, WrapAngle(b.yaw_rad - a.yaw_rad)};
}
Pose2d Compose(const Pose2d& a, const Pose2d& move) {
  const cv::Point2d p = a.ToWorld({move.x_m, move.y_m});
  return {p.x, p.y, WrapAngle(a.yaw_rad + move.yaw_rad)};
}

// A Create's wheel odometry from the true motion: distances 3 % long, turns 2 % short, and on
// every move a slip of 2 % of the run (5 mm at least) and of 1 degree plus 3 % of the turn.
class Odometry {
 public:
  explicit Odometry(std::uint64_t seed) : rng_(seed) {}
  Pose2d Step(const Pose2d& true_move) {
    std::normal_distribution<double> unit(0, 1);
    const double run = std::hypot(true_move.x_m, true_move.y_m);
    const double slip = std::max(0.005, 0.02 * run);
    const Pose2d m{
        1.03 * true_move.x_m + slip * unit(rng_), 1.03 * true_move.y_m + slip * unit(rng_),
        0.98 * true_move.yaw_rad + (kPi / 180 + 0.03 * std::abs(true_move.yaw_rad)) * unit(rng_)};
    pose_ = Compose(pose_, m);
    return pose_;
  }
  const Pose2d& pose() const { return pose_; }

 private:
  std::mt19937_64 rng_;
  Pose2d pose_{};
};

struct Errors {
  std::vector<double> xy_m, yaw_rad;
  double Rms(const std::vector<double>& v) const {
    double s = 0;
    for (double e : v) s += e * e;
    return v.empty() ? 0 : std::sqrt(s / static_cast<double>(v.size()));
  }
  double Max(const std::vector<double>& v) const {
    return v.empty() ? 0 : *std::max_element(v.begin(), v.end());
  }
};

double XyError(const Pose2d& a, const Pose2d& b) {
  return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m);
}
double YawError(const Pose2d& a, const Pose2d& b) {
  return std::abs(WrapAngle(a.yaw_rad - b.yaw_rad));
}

class RealBuilding : public ::testing::TestWithParam<Building> {};

TEST_P(RealBuilding, FromAKnownStartItFollowsTheWholeLogWithinTenCentimetres) {
  const Building b = GetParam();
  const auto plan = LoadPlan(b);
  ASSERT_TRUE(plan);
  const auto& scans = Scans(b);
  ASSERT_GT(scans.size(), 300u);
  LocalizerOptions o;
  MonteCarloLocalizer mcl(plan, o);
  mcl.StartAt(TruthOf(scans[0]), 0.1, 3 * kPi / 180);
  Odometry odo(1);
  Errors e;
  int not_converged = 0;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    if (k > 0) odo.Step(Between(TruthOf(scans[k - 1]), TruthOf(scans[k])));
    const LocalizationReport r = mcl.Update(odo.pose(), scans[k].Points(5.6));
    if (!r.weighed) continue;
    e.xy_m.push_back(XyError(r.pose, TruthOf(scans[k])));
    e.yaw_rad.push_back(YawError(r.pose, TruthOf(scans[k])));
    not_converged += r.converged ? 0 : 1;
  }
  std::printf(
      "%s: %zu weighed, error rms %.3f m max %.3f m, heading rms %.2f deg max %.2f, "
      "%d not converged\n",
      b.name, e.xy_m.size(), e.Rms(e.xy_m), e.Max(e.xy_m), e.Rms(e.yaw_rad) * 180 / kPi,
      e.Max(e.yaw_rad) * 180 / kPi, not_converged);
  EXPECT_LE(e.Rms(e.xy_m), 0.10);
  EXPECT_LE(e.Max(e.xy_m), 0.30);
  EXPECT_LE(e.Rms(e.yaw_rad) * 180 / kPi, 2.0);
}

// Travel from `first` until the estimate is within 0.3 m of the truth, says it is converged,
// and stays within 0.3 m for the next 20 m (or to the log's end): the metres travelled, or -1.
double MetresToConverge(MonteCarloLocalizer& mcl, const std::vector<testing::CarmenScan>& scans,
                        std::size_t first, std::size_t last, Odometry& odo, int* wrong_but_sure,
                        int* weighed) {
  double travelled = 0, found_at = -1;
  *wrong_but_sure = 0;
  *weighed = 0;
  for (std::size_t k = first; k < last; ++k) {
    if (k > first) {
      odo.Step(Between(TruthOf(scans[k - 1]), TruthOf(scans[k])));
      travelled += XyError(TruthOf(scans[k - 1]), TruthOf(scans[k]));
    }
    const LocalizationReport r = mcl.Update(odo.pose(), scans[k].Points(5.6));
    if (!r.weighed) continue;
    ++*weighed;
    const bool right = XyError(r.pose, TruthOf(scans[k])) < 0.3;
    if (r.converged && !right) ++*wrong_but_sure;
    if (right && r.converged && found_at < 0) found_at = travelled;
    if (!right && found_at >= 0) {
      if (travelled - found_at > 20) break;
      found_at = -1;
    }
    if (found_at >= 0 && travelled - found_at > 20) break;
  }
  return found_at;
}

// The scan `metres` of travel after scan `from` (or the last).
std::size_t ScanAfter(const std::vector<testing::CarmenScan>& scans, std::size_t from,
                      double metres) {
  double d = 0;
  for (std::size_t k = from + 1; k < scans.size(); ++k) {
    d += XyError(TruthOf(scans[k - 1]), TruthOf(scans[k]));
    if (d >= metres) return k;
  }
  return scans.size() - 1;
}

TEST_P(RealBuilding, FromAnUnknownStartItFindsItselfWithinFifteenMetres) {
  const Building b = GetParam();
  const auto plan = LoadPlan(b);
  ASSERT_TRUE(plan);
  const auto& scans = Scans(b);
  int found = 0, sure_and_wrong = 0, weighed = 0;
  std::string figures;
  for (int trial = 0; trial < 10; ++trial) {
    // Ten starts spread over the log, each with 40 m of travel after it.
    std::size_t start = scans.size() * static_cast<std::size_t>(trial) / 10;
    while (start > 0 && ScanAfter(scans, start, 40) == scans.size() - 1) --start;
    LocalizerOptions o;
    o.seed = 100 + static_cast<std::uint64_t>(trial);
    MonteCarloLocalizer mcl(plan, o);
    mcl.StartAnywhere();
    Odometry odo(200 + static_cast<std::uint64_t>(trial));
    int wrong = 0, n = 0;
    const double m =
        MetresToConverge(mcl, scans, start, ScanAfter(scans, start, 40), odo, &wrong, &n);
    found += (m >= 0 && m <= 15) ? 1 : 0;
    sure_and_wrong += wrong;
    weighed += n;
    char line[96];
    std::snprintf(line, sizeof line, " %.1f", m);
    figures += line;
  }
  std::printf(
      "%s: found within 15 m in %d of 10 starts; metres:%s; sure and more than 0.3 m "
      "wrong after %d of %d scans weighed\n",
      b.name, found, figures.c_str(), sure_and_wrong, weighed);
  EXPECT_GE(found, 9);
  // Sure of a wrong place is what a route cannot be planned from: rare, and only briefly.
  EXPECT_LE(sure_and_wrong, weighed * 3 / 100);
}

TEST_P(RealBuilding, CarriedElsewhereItFindsItselfAgainWithinFifteenMetres) {
  const Building b = GetParam();
  const auto plan = LoadPlan(b);
  ASSERT_TRUE(plan);
  const auto& scans = Scans(b);
  int recovered = 0;
  std::string figures;
  const int kTrials = 3;
  for (int trial = 0; trial < kTrials; ++trial) {
    // Tracked for 20 m from a known start, then carried to a place a third of the log away
    // (the odometry sees no motion), and walked on from there.
    const std::size_t a = scans.size() * static_cast<std::size_t>(trial) / 6;
    const std::size_t carried_from = ScanAfter(scans, a, 20);
    std::size_t to = (carried_from + scans.size() / 3) % scans.size();
    while (to > 0 && ScanAfter(scans, to, 40) == scans.size() - 1) --to;
    while (XyError(TruthOf(scans[to]), TruthOf(scans[carried_from])) < 5.0)
      to = ScanAfter(scans, to, 1);
    LocalizerOptions o;
    o.seed = 300 + static_cast<std::uint64_t>(trial);
    MonteCarloLocalizer mcl(plan, o);
    mcl.StartAt(TruthOf(scans[a]), 0.1, 3 * kPi / 180);
    Odometry odo(400 + static_cast<std::uint64_t>(trial));
    for (std::size_t k = a; k <= carried_from; ++k) {
      if (k > a) odo.Step(Between(TruthOf(scans[k - 1]), TruthOf(scans[k])));
      mcl.Update(odo.pose(), scans[k].Points(5.6));
    }
    ASSERT_LT(XyError(mcl.last().pose, TruthOf(scans[carried_from])), 0.3) << b.name;
    ASSERT_GT(XyError(TruthOf(scans[to]), TruthOf(scans[carried_from])), 5.0);
    int wrong = 0, n = 0;
    const double m = MetresToConverge(mcl, scans, to, ScanAfter(scans, to, 40), odo, &wrong, &n);
    recovered += (m >= 0 && m <= 15) ? 1 : 0;
    char line[96];
    std::snprintf(line, sizeof line, " %.1f", m);
    figures += line;
  }
  std::printf("%s: recovered within 15 m in %d of %d; metres:%s\n", b.name, recovered, kTrials,
              figures.c_str());
  EXPECT_EQ(recovered, kTrials);
}

INSTANTIATE_TEST_SUITE_P(ThreeFloorPlans, RealBuilding, ::testing::ValuesIn(kBuildings),
                         [](const ::testing::TestParamInfo<Building>& param_info) {
                           return std::string(param_info.param.name);
                         });

#endif

}  // namespace
}  // namespace idog::nav
