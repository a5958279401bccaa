// The building's named places and the config's [map] (issue 45): the places file read and
// checked with its lines, and the config check refusing a floor plan it could not use.
#include "app/places.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "app/config.hpp"
#include "tests/support/test_dir.hpp"

namespace idog::app {
namespace {

std::string Write(const std::filesystem::path& dir, const std::string& name,
                  const std::string& text) {
  const std::filesystem::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

TEST(Places, AreReadWithTheirOptionalPartsAndFoundInAnyCase) {
  const PlacesLoad load = ParsePlaces(
      "[[places]]\nname = \"Room 204\"\nx_m = 12.5\ny_m = -3.0\nheading_deg = 90\n"
      "says = \"The lift is on your left.\"\n"
      "[[places]]\nname = \"Kitchen\"\nx_m = 1\ny_m = 2\nradius_m = 0.5\n",
      "p.toml");
  ASSERT_TRUE(load.errors.empty()) << load.errors[0];
  ASSERT_EQ(load.places.size(), 2u);
  const Place* room = FindPlace(load.places, "room 204");
  ASSERT_TRUE(room);
  EXPECT_EQ(room->x_m, 12.5);
  EXPECT_EQ(room->heading_deg, 90);
  EXPECT_EQ(room->radius_m, 1.0);  // The default.
  EXPECT_EQ(room->says, "The lift is on your left.");
  EXPECT_FALSE(FindPlace(load.places, "Kitchen")->heading_deg);
  EXPECT_EQ(FindPlace(load.places, "KITCHEN")->radius_m, 0.5);
  EXPECT_FALSE(FindPlace(load.places, "Room 205"));
}

TEST(Places, EveryProblemIsSaidWithItsLineAndNoPlaceIsKeptFromABadFile) {
  const PlacesLoad load = ParsePlaces(
      "[[places]]\nname = \"Kitchen\"\nx_m = 1\ny_m = 2\n"           // 1-4
      "[[places]]\nname = \"kitchen\"\nx_m = 3\ny_m = 2\n"           // 5-8: the same name
      "[[places]]\nname = \"  \"\nx_m = 3\ny_m = 2\n"                // 9-12: empty
      "[[places]]\nname = \"Hall\"\nx_m = 3\nradius_m = 9\n"         // 13-16: no y, radius too big
      "[[places]]\nname = \"Lift\"\nx_m = 3\ny_m = 1\nfloor = 2\n",  // 17-21: unknown key
      "p.toml");
  EXPECT_TRUE(load.places.empty());
  ASSERT_EQ(load.errors.size(), 5u);
  EXPECT_NE(load.errors[0].find("p.toml:6:"), std::string::npos) << load.errors[0];
  EXPECT_NE(load.errors[0].find("already the name of the place at line 1"), std::string::npos);
  EXPECT_NE(load.errors[1].find("is empty"), std::string::npos) << load.errors[1];
  std::string all;
  for (const auto& e : load.errors) all += e + "\n";
  EXPECT_NE(all.find("needs 'y_m'"), std::string::npos) << all;
  EXPECT_NE(all.find("'places[4].radius_m'"), std::string::npos) << all;
  EXPECT_NE(all.find("'places[5].floor' is not a known key"), std::string::npos) << all;
  EXPECT_FALSE(ParsePlaces("", "e.toml").errors.empty());  // No place at all.
  EXPECT_FALSE(ParsePlaces("places = 3\n", "n.toml").errors.empty());
  EXPECT_FALSE(LoadPlaces("/nonexistent/places.toml").errors.empty());
}

#if defined(IDOG_MAPS_DIR)

TEST(MapConfig, TheShippedPlacesLieOnTheirFloorPlansFreeFloor) {
  for (const char* plan : {"intel", "csail", "freiburg-079"}) {
    const std::string text = std::string("[map]\nfile = \"") + IDOG_MAPS_DIR + "/" + plan +
                             ".yaml\"\nplaces = \"" + IDOG_CONFIG_DIR + "/places/" + plan +
                             ".toml\"\nstart = \"unknown\"\n";
    const ConfigLoad load = ParseConfig(text, "c.toml");
    EXPECT_TRUE(load.config) << plan << ": " << (load.errors.empty() ? "" : load.errors[0]);
    EXPECT_GE(LoadPlaces(std::string(IDOG_CONFIG_DIR) + "/places/" + plan + ".toml").places.size(),
              6u);
  }
}

TEST(MapConfig, APlaceInAWallAnUnknownStartAndPlacesWithoutAPlanAreRefused) {
  const std::filesystem::path dir = test::FreshTestDir("map_config");
  const std::string places = Write(dir, "places.toml",
                                   "[[places]]\nname = \"In a wall\"\nx_m = 0\ny_m = 30\n"
                                   "[[places]]\nname = \"Corridor\"\nx_m = -7.0\ny_m = -0.3\n");
  const std::string plan = std::string(IDOG_MAPS_DIR) + "/intel.yaml";
  const ConfigLoad wall = ParseConfig(
      "[map]\nfile = \"" + plan + "\"\nplaces = \"" + places + "\"\nstart = \"place:Kitchen\"\n",
      "c.toml");
  ASSERT_FALSE(wall.config);
  ASSERT_EQ(wall.errors.size(), 2u);
  EXPECT_NE(wall.errors[0].find("\"In a wall\" at (0, 30) is not on the floor plan's free floor"),
            std::string::npos)
      << wall.errors[0];
  EXPECT_NE(wall.errors[1].find("c.toml:4:9: 'map.start': there is no place \"Kitchen\""),
            std::string::npos)
      << wall.errors[1];
  EXPECT_NE(wall.errors[1].find("In a wall, Corridor"), std::string::npos);
  // A start at a place that is there, any case.
  const std::string good = Write(dir, "good.toml",
                                 "[[places]]\nname = \"Corridor\"\nx_m = -7.0\n"
                                 "y_m = -0.3\n");
  EXPECT_TRUE(ParseConfig("[map]\nfile = \"" + plan + "\"\nplaces = \"" + good +
                              "\"\nstart = \"place:corridor\"\n",
                          "c.toml")
                  .config);
  // A pose off the floor.
  const ConfigLoad pose = ParseConfig(
      "[map]\nfile = \"" + plan + "\"\nstart = \"pose\"\nstart_x_m = 0\nstart_y_m = 30\n",
      "c.toml");
  ASSERT_FALSE(pose.config);
  EXPECT_NE(pose.errors[0].find("not on the floor plan's free floor"), std::string::npos);
  // Places, or a start, with no floor plan; a start that is no start; a plan that is not one.
  const ConfigLoad none =
      ParseConfig("[map]\nplaces = \"p.toml\"\nstart = \"somewhere\"\n", "c.toml");
  ASSERT_FALSE(none.config);
  ASSERT_EQ(none.errors.size(), 2u);
  EXPECT_NE(none.errors[0].find("c.toml:2:10: 'map.places' and 'map.start' need the floor plan"),
            std::string::npos)
      << none.errors[0];
  EXPECT_NE(none.errors[1].find("'map.start' is \"somewhere\""), std::string::npos)
      << none.errors[1];
  EXPECT_FALSE(ParseConfig("[map]\nfile = \"" + places + "\"\n", "c.toml").config);
}

#endif

}  // namespace
}  // namespace idog::app
