// The building's named places: a TOML file the caregiver writes beside the floor plan (config
// [map] places), one table a place:
//
//   [[places]]
//   name = "Room 204"      # as the user hears it and chooses it
//   x_m = 12.5             # on the floor plan: its map frame, metres (x east, y north)
//   y_m = -3.0
//   heading_deg = 90       # optional: the way the robot faces there (0 = east, 90 = north)
//   radius_m = 1.0         # arrived within this, metres (0.3 to 5; 1 when left out)
//   says = "The lift is on your left."   # optional: said on arrival
//
// Every problem is listed with its line; names are unique (in any case).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace idog::nav {
class FloorPlan;
}

namespace idog::app {

struct Place {
  std::string name;
  double x_m = 0, y_m = 0;
  std::optional<double> heading_deg;
  double radius_m = 1.0;
  std::string says;
  int line = 0;  // Where the file names it (for errors found later: a place in a wall).
};

struct PlacesLoad {
  std::vector<Place> places;
  std::vector<std::string> errors;  // "FILE:LINE:COLUMN: ...", all of them.
};

// A places file is at most this large, and holds at most kMaxPlaces.
constexpr std::uintmax_t kMaxPlacesBytes = 256 * 1024;
constexpr std::size_t kMaxPlaces = 500;

PlacesLoad LoadPlaces(const std::string& path);
PlacesLoad ParsePlaces(const std::string& toml_text, const std::string& source);
// The building's floor plan (a map_server YAML file) as the localizer and the route planner
// see it; null, with the reason in *why, when it cannot be used.
std::shared_ptr<const nav::FloorPlan> LoadFloorPlan(const std::string& yaml_path, std::string* why);

// The place called `name`, in any case; null when there is none.
const Place* FindPlace(const std::vector<Place>& places, std::string_view name);

}  // namespace idog::app
