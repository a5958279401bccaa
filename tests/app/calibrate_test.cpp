// idog calibrate in the simulated world: the laser's turn and the camera's tilt and field of
// view found from a straight corridor, and a thing in the way never driven into.
#include "app/commands/calibrate.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace idog::app {
namespace {

std::string Bench(double yaw_deg, double tilt_deg, double hfov_deg, double heading_deg,
                  const std::string& more = "") {
  std::ostringstream s;
  s << "name = \"calibration bench\"\nduration_s = 60\n"
    << "[world]\nkind = \"corridor\"\nwidth_m = 2.0\nlength_m = 30\n"
    << "[start]\nx_m = 2\ny_m = 0.1\nheading_deg = " << heading_deg << "\n"
    << "[camera]\ntilt_deg = " << tilt_deg << "\nhfov_deg = " << hfov_deg << "\n"
    << "[lidar]\nmount_yaw_deg = " << yaw_deg << "\n"
    << more;
  return s.str();
}

nlohmann::json Calibrate(const std::string& scenario_text, int* status = nullptr) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("idog_calibrate_" + std::to_string(getpid()) + ".toml");
  std::ofstream(path) << scenario_text;
  CalibrateArgs args;
  args.scenario_path = path.string();
  args.json = true;
  std::ostringstream out, log;
  const int rc = RunCalibrate(args, out, log);
  std::filesystem::remove(path);
  if (status) *status = rc;
  return nlohmann::json::parse(out.str());
}

// The case: a laser turned 3 degrees and a camera tilted 5, with the robot standing 2
// degrees off the corridor's line (the caregiver's placing is never exact): within 0.5 degree.
TEST(Calibrate, FindsALaserTurnedThreeDegreesAndACameraTiltedFive) {
  int rc = -1;
  const auto j = Calibrate(Bench(3, 5, 60, 2), &rc);
  ASSERT_EQ(rc, 0) << j.dump();
  EXPECT_NEAR(j["lidar_mount_yaw_deg"].get<double>(), 3, 0.5) << j.dump();
  EXPECT_NEAR(j["camera_tilt_deg"].get<double>(), 5, 0.5) << j.dump();
  EXPECT_NEAR(j["camera_hfov_deg"].get<double>(), 60, 1.0) << j.dump();
  EXPECT_NEAR(j["robot_heading_deg"].get<double>(), 2, 0.5) << j.dump();
}

// Other mountings, turned the other way, and a wider lens: the method, not one answer.
TEST(Calibrate, FindsOtherMountingsAndLenses) {
  for (const auto& [yaw, tilt, hfov, heading] :
       {std::tuple{-5.0, -3.0, 70.0, -3.0}, std::tuple{8.0, 2.0, 50.0, 4.0},
        std::tuple{0.0, 0.0, 60.0, 0.0}}) {
    int rc = -1;
    const auto j = Calibrate(Bench(yaw, tilt, hfov, heading), &rc);
    ASSERT_EQ(rc, 0) << j.dump();
    EXPECT_NEAR(j["lidar_mount_yaw_deg"].get<double>(), yaw, 0.5) << j.dump();
    EXPECT_NEAR(j["camera_tilt_deg"].get<double>(), tilt, 0.5) << j.dump();
    EXPECT_NEAR(j["camera_hfov_deg"].get<double>(), hfov, 1.0) << j.dump();
  }
}

// A box 0.9 m ahead: the drive stops short of it (the supervisor's envelope) and stays
// stopped; the calibration says why instead of measuring.
TEST(Calibrate, AThingAheadIsNeverDrivenIntoAndTheReasonIsSaid) {
  int rc = -1;
  const auto j =
      Calibrate(Bench(3, 5, 60, 0, "[[obstacles]]\nx_m = 2.9\ny_m = 0.1\nsize_m = [0.4, 0.6]\n"),
                &rc);
  EXPECT_EQ(rc, 1) << j.dump();
  EXPECT_FALSE(j["ok"].get<bool>());
  EXPECT_NE(j["problem"].get<std::string>().find("something is in the way ahead"),
            std::string::npos)
      << j.dump();
  // The box's near side is 0.7 m from the robot's centre; its radius 0.17 m, the envelope's
  // front clearance at 0.15 m/s more.
  EXPECT_LT(j["driven_m"].get<double>(), 0.35) << j.dump();
}

// Calibrating needs a robot: the shipped simulated config without a scenario is refused.
TEST(Calibrate, TheSimulatedConfigWithoutAScenarioIsRefused) {
  CalibrateArgs args;
  args.config_path = IDOG_CONFIG_DIR "/idog.toml";
  std::ostringstream out, log;
  EXPECT_EQ(RunCalibrate(args, out, log), 2);
  EXPECT_NE(log.str().find("give a scenario (--scenario)"), std::string::npos) << log.str();
}

}  // namespace
}  // namespace idog::app
