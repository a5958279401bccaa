// Floor-plan worlds (issue 13): the map_server loader's errors, the grid's ray cast and
// distances, the laser and camera in a map, and the shortest free path; on small maps written
// here and on the real floor plans in ../shared/data/maps.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "devices/sim/occupancy_map.hpp"
#include "devices/sim/route.hpp"
#include "devices/sim/scenario.hpp"
#include "devices/sim/sim_camera.hpp"
#include "devices/sim/sim_lidar.hpp"
#include "nav_core/vision/vanishing_point.hpp"
#include "tests/support/test_dir.hpp"

namespace idog::devices::sim {
namespace {

namespace fs = std::filesystem;

class MapFiles : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::FreshTestDir("map_test"); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  // A straight corridor along +x: `width_m` wide, 30 m long, walls 0.2 m thick, at 0.05 m a
  // cell, with the map's origin at (-1, -2): free 254, walls 0, unknown 205 outside.
  std::string CorridorMap(double width_m = 2.4, const std::string& image = "corridor.png") {
    const double res = 0.05;
    const int cols = static_cast<int>(32 / res);
    // 2 m of unknown either side of the corridor: y from -2 - width/2 (the bottom row) up.
    cv::Mat img(static_cast<int>(std::lround((width_m + 4) / res)), cols, CV_8UC1, cv::Scalar(205));
    for (int r = 0; r < img.rows; ++r) {
      const double y = -2 - width_m / 2 + (img.rows - 1 - r + 0.5) * res;
      for (int c = 0; c < cols; ++c) {
        const double x = -1 + (c + 0.5) * res;
        const bool in_x = x > -0.5 && x < 30;
        if (in_x && std::abs(y) < width_m / 2) {
          img.at<std::uint8_t>(r, c) = 254;
        } else if (x > -0.7 && x < 30.2 && std::abs(y) < width_m / 2 + 0.2) {
          img.at<std::uint8_t>(r, c) = 0;
        }
      }
    }
    cv::imwrite((dir_ / image).string(), img);
    char origin[64];
    std::snprintf(origin, sizeof origin, "[-1.0, %.3f, 0.0]", -2 - width_m / 2);
    return Write("corridor.yaml", "image: " + image + "\nresolution: 0.05\norigin: " + origin +
                                      "\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n");
  }
  // The corridor map as a scenario's world, the robot at its west end facing along it.
  ScenarioLoad CorridorScenario() {
    CorridorMap();
    return ParseScenario(
        "name = \"m\"\nduration_s = 10\n[world]\nkind = \"map\"\nmap = \"corridor.yaml\"\n"
        "[start]\nx_m = 1.0\ny_m = 0.0\nheading_deg = 0\n[goal]\nx_m = 25\ny_m = 0\n",
        (dir_ / "m.toml").string());
  }
  fs::path dir_;
};

TEST_F(MapFiles, AWellFormedMapLoadsWithItsFrame) {
  const MapLoad m = LoadOccupancyMap(CorridorMap());
  ASSERT_TRUE(m.map) << (m.errors.empty() ? "" : m.errors[0]);
  EXPECT_EQ(m.map->cols(), 640);
  EXPECT_DOUBLE_EQ(m.map->resolution_m(), 0.05);
  EXPECT_NEAR(m.map->origin_m().y, -3.2, 1e-9);
  EXPECT_FALSE(m.map->SolidAt({5.0, 0.0}));
  EXPECT_FALSE(m.map->SolidAt({5.0, 1.15}));
  EXPECT_TRUE(m.map->SolidAt({5.0, 1.25}));   // Wall.
  EXPECT_TRUE(m.map->SolidAt({5.0, -1.5}));   // Unknown counts as solid.
  EXPECT_TRUE(m.map->SolidAt({-50.0, 0.0}));  // Outside the map too.
}

TEST_F(MapFiles, BadFilesAreRefusedWithTheLine) {
  auto first_error = [](const std::string& path) {
    const MapLoad m = LoadOccupancyMap(path);
    EXPECT_FALSE(m.map) << path;
    return m.errors.empty() ? std::string() : m.errors.front();
  };
  CorridorMap();  // The image, for the files below.
  const std::string base = "image: corridor.png\norigin: [0, 0, 0]\n";
  // yaml-cpp finds an unclosed list at the end of the file.
  EXPECT_NE(
      first_error(Write("a.yaml", base + "resolution: [0.05\n")).find("a.yaml:4: not valid YAML"),
      std::string::npos);
  EXPECT_NE(first_error(Write("a2.yaml", "image: corridor.png\n  origin: [0, 0, 0]\n"))
                .find("a2.yaml:2: not valid YAML"),
            std::string::npos);
  EXPECT_NE(first_error(Write("b.yaml", base + "resolution: 0\n")).find("b.yaml:3: 'resolution'"),
            std::string::npos);
  EXPECT_NE(first_error(Write("c.yaml", base + "resolution: fine\n")).find("must be a number"),
            std::string::npos);
  EXPECT_NE(
      first_error(Write("d.yaml", "image: nowhere.pgm\norigin: [0, 0, 0]\nresolution: 0.05\n"))
          .find("d.yaml:1: the map image"),
      std::string::npos);
  EXPECT_NE(first_error(Write("e.yaml", base)).find("'resolution' is required"), std::string::npos);
  EXPECT_NE(first_error(Write("f.yaml", base + "resolution: 0.05\ncolour: 3\n"))
                .find("f.yaml:4: unknown key 'colour'"),
            std::string::npos);
  EXPECT_NE(first_error(Write("g.yaml",
                              "image: corridor.png\norigin: [0, 0, 0.5]\nresolution: "
                              "0.05\n"))
                .find("g.yaml:2: 'origin' yaw must be 0"),
            std::string::npos);
  Write("notimage.png", "this is not a picture");
  EXPECT_NE(first_error(Write("h.yaml",
                              "image: notimage.png\norigin: [0, 0, 0]\nresolution: "
                              "0.05\n"))
                .find("cannot read"),
            std::string::npos);
  cv::imwrite((dir_ / "solid.png").string(), cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)));
  EXPECT_NE(first_error(Write("i.yaml", "image: solid.png\norigin: [0, 0, 0]\nresolution: 0.05\n"))
                .find("no free cell"),
            std::string::npos);
  EXPECT_NE(first_error(Write("j.yaml", base + "resolution: 0.05\nfree_thresh: 0.7\n"))
                .find("free_thresh must be below occupied_thresh"),
            std::string::npos);
  EXPECT_NE(first_error((dir_ / "missing.yaml").string()).find("cannot read the map file"),
            std::string::npos);
  EXPECT_NE(first_error(dir_.string()).find("not a file"), std::string::npos);
  EXPECT_NE(first_error(Write("big.yaml", std::string(70000, '#'))).find("at most 65536"),
            std::string::npos);
  // Negated, an image of the same corridor reads the other way round: its walls become floor.
  Write("neg.yaml", "image: corridor.png\norigin: [-1, -3.2, 0]\nresolution: 0.05\nnegate: 1\n");
  const MapLoad neg = LoadOccupancyMap((dir_ / "neg.yaml").string());
  ASSERT_TRUE(neg.map);
  EXPECT_TRUE(neg.map->SolidAt({5.0, 0.0}));
  EXPECT_FALSE(neg.map->SolidAt({5.0, 1.25}));
}

TEST_F(MapFiles, TheGridCastAndDistancesAreExact) {
  const MapLoad m = LoadOccupancyMap(CorridorMap());
  ASSERT_TRUE(m.map);
  const OccupancyGrid& g = *m.map;
  // The corridor's free cells end at |y| = 1.2 (cell edges), x = 30.
  const auto left = g.Cast({5.0, 0.01}, {0, 1}, 10);
  ASSERT_TRUE(left);
  EXPECT_NEAR(left->t, 1.2 - 0.01, 1e-6);
  EXPECT_FALSE(left->x_face);
  const auto ahead = g.Cast({5.0, 0.0}, {2.0, 0.0}, 100);  // Direction of length 2: t halves.
  ASSERT_TRUE(ahead);
  EXPECT_NEAR(ahead->t, 12.5, 1e-6);
  EXPECT_TRUE(ahead->x_face);
  EXPECT_FALSE(g.Cast({5.0, 0.0}, {1.0, 0.0}, 20));  // Out of range.
  // A slanted ray: 45 degrees to the left wall from y = 0.
  const auto slant = g.Cast({5.0, 0.0}, {std::sqrt(0.5), std::sqrt(0.5)}, 10);
  ASSERT_TRUE(slant);
  EXPECT_NEAR(slant->t, 1.2 * std::sqrt(2.0), 1e-6);
  // Distances to the walls' surfaces, against the geometry.
  EXPECT_NEAR(g.WallDistance({5.0, 0.0}), 1.2, 1e-9);
  EXPECT_NEAR(g.WallDistance({5.0, 0.9}), 0.3, 1e-9);
  EXPECT_NEAR(g.WallDistance({29.8, 1.0}), 0.2, 1e-9);  // The end wall.
  EXPECT_NEAR(g.WallDistance({29.9, 1.1}), 0.1, 1e-9);  // In the corner.
  EXPECT_EQ(g.WallDistance({5.0, 1.3}), 0.0);
  EXPECT_GE(g.WallDistance({5.0, 0.0}, 0.5), 0.5);  // Capped: a lower bound past the cap.
}

// The wall distance looks only at solid cells beside free ones and the ray cast steps through
// a copy of the grid inside a ring of solid cells: both give, to the bit, what a plain search of
// every cell and a plain traversal with bounds tests give, on a grid of random blocks with free
// cells on its edges (outside the map is solid), from points inside, on the edges and outside.
TEST(OccupancyGridSearch, DistancesAndCastsAreThoseOfAPlainSearch) {
  cv::Mat solid(60, 90, CV_8UC1, cv::Scalar(0));
  cv::RNG rng(11);
  for (int k = 0; k < 40; ++k) {
    const int x = rng.uniform(0, 90), y = rng.uniform(0, 60);
    cv::rectangle(solid, {x, y, rng.uniform(1, 9), rng.uniform(1, 9)}, cv::Scalar(1), cv::FILLED);
  }
  const OccupancyGrid g(solid, 0.05, {-1.3, 0.7});
  const double res = g.resolution_m();
  auto plain_distance = [&](cv::Point2d p, double cap_m) {
    const cv::Point2i c = g.CellOf(p);
    if (g.Solid(c)) return 0.0;
    const double centre_to_centre = g.CentreDistance(c);
    if (centre_to_centre - res > cap_m) return centre_to_centre - res;
    const int reach = static_cast<int>(std::ceil(centre_to_centre / res)) + 2;
    double best2 = std::numeric_limits<double>::infinity();
    for (int y = c.y - reach; y <= c.y + reach; ++y) {
      for (int x = c.x - reach; x <= c.x + reach; ++x) {
        if (!g.Solid({x, y})) continue;
        const double lx = g.origin_m().x + x * res, ly = g.origin_m().y + y * res;
        const double dx = std::max({lx - p.x, 0.0, p.x - (lx + res)});
        const double dy = std::max({ly - p.y, 0.0, p.y - (ly + res)});
        best2 = std::min(best2, dx * dx + dy * dy);
      }
    }
    return std::sqrt(best2);
  };
  auto plain_cast = [&](cv::Point2d o, cv::Point2d d, double max_t) -> std::optional<GridHit> {
    const double gx = (o.x - g.origin_m().x) / res, gy = (o.y - g.origin_m().y) / res;
    cv::Point2i cell = g.CellOf(o);
    if (g.Solid(cell)) return GridHit{0, cell, false};
    const double dx = d.x / res, dy = d.y / res;
    const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    double nx =
        std::abs(dx) < 1e-12 ? kInf : (sx > 0 ? cell.x + 1 - gx : gx - cell.x) / std::abs(dx);
    double ny =
        std::abs(dy) < 1e-12 ? kInf : (sy > 0 ? cell.y + 1 - gy : gy - cell.y) / std::abs(dy);
    const double step_x = std::abs(dx) < 1e-12 ? kInf : 1.0 / std::abs(dx);
    const double step_y = std::abs(dy) < 1e-12 ? kInf : 1.0 / std::abs(dy);
    for (;;) {
      double t;
      bool x_face = nx < ny;
      if (x_face) {
        t = nx;
        nx += step_x;
        cell.x += sx;
      } else {
        t = ny;
        ny += step_y;
        cell.y += sy;
      }
      if (t > max_t) return std::nullopt;
      if (g.Solid(cell)) return GridHit{t, cell, x_face};
    }
  };
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> ux(g.origin_m().x - 0.3, g.max_m().x + 0.3);
  std::uniform_real_distribution<double> uy(g.origin_m().y - 0.3, g.max_m().y + 0.3);
  std::uniform_real_distribution<double> angle(-3.2, 3.2);
  int free_points = 0, hits = 0;
  for (int i = 0; i < 20000; ++i) {
    const cv::Point2d p(ux(gen), uy(gen));
    free_points += g.SolidAt(p) ? 0 : 1;
    for (const double cap : {0.3, 1.5, 6.0}) {
      const double a = plain_distance(p, cap), b = g.WallDistance(p, cap);
      ASSERT_EQ(std::memcmp(&a, &b, sizeof a), 0) << p << " cap " << cap << ": " << a << " " << b;
    }
    const double yaw = angle(gen);
    const cv::Point2d d(std::cos(yaw), std::sin(yaw));
    const auto want = plain_cast(p, d, 3.0), got = g.Cast(p, d, 3.0);
    ASSERT_EQ(want.has_value(), got.has_value()) << p << " " << yaw;
    if (!want) continue;
    ++hits;
    ASSERT_EQ(std::memcmp(&want->t, &got->t, sizeof want->t), 0) << p << " " << yaw;
    ASSERT_EQ(want->cell, got->cell) << p << " " << yaw;
    ASSERT_EQ(want->x_face, got->x_face) << p << " " << yaw;
  }
  EXPECT_GT(free_points, 10000) << "the points should be mostly free";
  EXPECT_GT(hits, 10000);
}

TEST_F(MapFiles, TheLaserInAMapCorridorMatchesTheCorridorWorld) {
  const ScenarioLoad map_sc = CorridorScenario();
  ASSERT_TRUE(map_sc.scenario) << (map_sc.errors.empty() ? "" : map_sc.errors[0]);
  World corridor;
  corridor.width_m = 2.4;
  corridor.length_m = 30;
  corridor.Build();
  LidarModel model;
  model.noise_mm = 0;
  SimLidar a(model), b(model);
  const RobotPose pose{26.0, 0.3, 0.2};
  const nav::LaserScan in_map = a.Scan(map_sc.scenario->world, pose, 0);
  const nav::LaserScan in_corridor = b.Scan(corridor, pose, 0);
  int compared = 0;
  for (std::size_t i = 0; i < in_map.ranges_mm.size(); ++i) {
    if (!in_corridor.Valid(static_cast<int>(i))) continue;
    EXPECT_NEAR(in_map.ranges_mm[i], in_corridor.ranges_mm[i], 1.0) << i;
    ++compared;
  }
  EXPECT_GT(compared, 600);
  EXPECT_NEAR(map_sc.scenario->world.WallClearance({5, 0.5}, 0.17), 1.2 - 0.5 - 0.17, 1e-9);
}

TEST_F(MapFiles, TheCameraInAMapCorridorShowsItsVanishingPoint) {
  const ScenarioLoad l = CorridorScenario();
  ASSERT_TRUE(l.scenario);
  const CameraModel m;
  SimCamera cam(m);
  nav::VanishingPointEstimator est(nav::VpOptions::Default());
  const double f = m.FocalPx();
  for (double yaw_deg : {0.0, 10.0}) {
    const double yaw = yaw_deg * M_PI / 180;
    const nav::VpReport r = est.Estimate(cam.Render(l.scenario->world, {2.0, 0.0, yaw}, 0, 1));
    est.Reset();
    ASSERT_TRUE(r.found) << yaw_deg;
    const double expected_x = m.width / 2.0 + f * std::tan(yaw) / std::cos(m.tilt_deg * M_PI / 180);
    EXPECT_NEAR(r.vp_least_squares->x, expected_x, 8.0) << yaw_deg;
  }
}

TEST_F(MapFiles, AMapScenarioIsCheckedAndWrittenBack) {
  CorridorMap();
  const std::string head = "name = \"m\"\nduration_s = 10\n[world]\nkind = \"map\"\n";
  const ScenarioLoad no_map =
      ParseScenario(head + "[start]\nx_m = 1\n", (dir_ / "a.toml").string());
  ASSERT_FALSE(no_map.errors.empty());
  EXPECT_NE(no_map.errors[0].find("[world] needs 'map'"), std::string::npos) << no_map.errors[0];
  const ScenarioLoad wall = ParseScenario(
      head + "map = \"corridor.yaml\"\n[start]\nx_m = 1\ny_m = 1.1\n[goal]\nx_m = 5\ny_m = 3\n",
      (dir_ / "b.toml").string());
  ASSERT_EQ(wall.errors.size(), 2u);
  EXPECT_NE(wall.errors[0].find("puts the robot into a wall"), std::string::npos);
  EXPECT_NE(wall.errors[1].find("lies in a wall"), std::string::npos);
  const ScenarioLoad bad_map = ParseScenario(head + "map = \"nothere.yaml\"\n[start]\nx_m = 1\n",
                                             (dir_ / "c.toml").string());
  ASSERT_FALSE(bad_map.errors.empty());
  EXPECT_NE(bad_map.errors[0].find("c.toml:5: world.map: "), std::string::npos)
      << bad_map.errors[0];
  const ScenarioLoad ok = ParseScenario(
      head +
          "map = \"corridor.yaml\"\n[start]\nx_m = 1\ny_m = 0.2\nheading_deg = 90\n[goal]\nx_m "
          "= 20\ny_m = -0.5\nradius_m = 0.8\n[[obstacles]]\nx_m = 8\ny_m = 0.5\nradius_m = "
          "0.25\n",
      (dir_ / "d.toml").string());
  ASSERT_TRUE(ok.scenario) << (ok.errors.empty() ? "" : ok.errors[0]);
  const std::string text = ScenarioToml(*ok.scenario);
  const ScenarioLoad back = ParseScenario(text, (dir_ / "e.toml").string());
  ASSERT_TRUE(back.scenario) << text;
  EXPECT_EQ(ScenarioToml(*back.scenario), text);
  EXPECT_NEAR(back.scenario->goal_xy_m->y, -0.5, 1e-9);
  EXPECT_NEAR(back.scenario->goal_radius_m, 0.8, 1e-9);
  EXPECT_NEAR(back.scenario->start.yaw_rad, M_PI / 2, 1e-9);
}

TEST_F(MapFiles, TheShortestFreePathKeepsItsClearance) {
  const MapLoad m = LoadOccupancyMap(CorridorMap());
  ASSERT_TRUE(m.map);
  const auto p = ShortestFreePath(*m.map, {1.0, 0.0}, {21.0, 0.0}, 0.27);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->length_m, 20.0, 0.06);
  for (const cv::Point2d& q : p->points) EXPECT_GE(m.map->WallDistance(q), 0.27 - 1e-9);
  // Into a corridor narrower than the disc: no way.
  EXPECT_FALSE(ShortestFreePath(*m.map, {1.0, 0.0}, {21.0, 0.0}, 1.3));
}

#ifdef IDOG_MAPS_DIR
TEST(RealMaps, TheSharedFloorPlansLoadAndHaveCorridors) {
  for (const char* name : {"intel", "freiburg-079", "csail"}) {
    const MapLoad m = LoadOccupancyMap(std::string(IDOG_MAPS_DIR) + "/" + name + ".yaml");
    ASSERT_TRUE(m.map) << name << ": " << (m.errors.empty() ? "" : m.errors[0]);
    EXPECT_DOUBLE_EQ(m.map->resolution_m(), 0.05);
    // Some free floor 0.9 m or more from any wall: a corridor a guide can walk.
    int wide = 0;
    for (int r = 0; r < m.map->rows(); r += 4) {
      for (int c = 0; c < m.map->cols(); c += 4) wide += m.map->CentreDistance({c, r}) > 0.9;
    }
    EXPECT_GT(wide, 100) << name;
  }
}
#endif

}  // namespace
}  // namespace idog::devices::sim
