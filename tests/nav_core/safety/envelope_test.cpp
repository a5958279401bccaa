// The safety envelope (paper 3.3): its length lets the robot stop inside it at the speed asked.
#include <cmath>

#include <gtest/gtest.h>

#include "nav_core/safety/safety_envelope.hpp"

namespace idog::nav {
namespace {

TEST(SafetyEnvelope, LengthLetsTheRobotStopInside) {
  EnvelopeOptions o;
  const double v = 0.5;
  const double stop_distance = v * o.reaction_time_s + v * v / (2 * o.decel_mps2);
  EXPECT_NEAR(o.LengthM(v) - o.LengthM(0), stop_distance, 1e-12);
  EXPECT_GT(o.LengthM(0.5), o.LengthM(0.2));
  EXPECT_DOUBLE_EQ(o.LengthM(-1), o.LengthM(0));
}

TEST(SafetyEnvelope, CountsPointsInsideAndGivesTheirCentroid) {
  EnvelopeOptions o;
  o.threshold_points = 2;
  std::vector<cv::Point2d> pts = {{0.4, 0.1}, {0.45, 0.12}, {0.5, 0.14},  // Inside.
                                  {0.4, 0.5},                             // Beside it.
                                  {3.0, 0.0},                             // Beyond it.
                                  {-0.3, 0.0}};                           // Behind.
  const EnvelopeReport r = EvaluateEnvelope(pts, 0.0, o);
  EXPECT_EQ(r.points_inside, 3);
  EXPECT_TRUE(r.occupied);
  ASSERT_TRUE(r.centroid_in_robot_frame);
  EXPECT_NEAR(r.centroid_in_robot_frame->x, 0.45, 1e-9);
  EXPECT_NEAR(r.centroid_in_robot_frame->y, 0.12, 1e-9);
  EXPECT_NEAR(r.nearest_m, 0.4, 1e-9);
  pts.resize(2);
  EXPECT_FALSE(EvaluateEnvelope(pts, 0.0, o).occupied);  // 2 is not more than the threshold.
}

TEST(SafetyEnvelope, GrowsWithSpeed) {
  EnvelopeOptions o;
  const std::vector<cv::Point2d> pts(5, cv::Point2d(0.8, 0.0));
  EXPECT_FALSE(EvaluateEnvelope(pts, 0.0, o).occupied);
  EXPECT_TRUE(EvaluateEnvelope(pts, 0.5, o).occupied);
}

TEST(SafetyEnvelope, ValidateNamesTheField) {
  EnvelopeOptions o;
  o.decel_mps2 = 0;
  EXPECT_NE(o.Validate().message().find("decel_mps2"), std::string::npos);
}

}  // namespace
}  // namespace idog::nav
