#include "app/places.hpp"

#include <algorithm>
#include <cctype>

#include "devices/common/small_file.hpp"
#include "devices/common/toml_reader.hpp"
#include "devices/sim/occupancy_map.hpp"
#include "nav_core/localize/floor_plan.hpp"

namespace idog::app {
namespace {

bool SameName(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

}  // namespace

const Place* FindPlace(const std::vector<Place>& places, std::string_view name) {
  for (const Place& p : places) {
    if (SameName(p.name, name)) return &p;
  }
  return nullptr;
}

PlacesLoad ParsePlaces(const std::string& text, const std::string& source) {
  PlacesLoad out;
  const std::optional<toml::table> parsed = devices::ParseToml(text, source, out.errors);
  if (!parsed) return out;
  devices::TableReader top(*parsed, "", source, out.errors);
  const toml::node* list = parsed->get("places");
  top.RejectUnknown({"places"});
  const toml::array* a = list ? list->as_array() : nullptr;
  if (list && (!a || !a->is_array_of_tables())) {
    top.Error(*list, "places", "must be a list of places, each written [[places]]");
    return out;
  }
  if (!a || a->empty()) {
    out.errors.push_back(source +
                         ":1:1: no place: write each one as [[places]] with its name, "
                         "x_m and y_m");
    return out;
  }
  if (a->size() > kMaxPlaces) {
    out.errors.push_back(source + ":1:1: " + std::to_string(a->size()) + " places; at most " +
                         std::to_string(kMaxPlaces));
    return out;
  }
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::table& t = *(*a)[i].as_table();
    devices::TableReader r(t, "places[" + std::to_string(i + 1) + "]", source, out.errors);
    Place p;
    p.line = static_cast<int>(t.source().begin.line);
    r.Require("name");
    r.Require("x_m");
    r.Require("y_m");
    r.String("name", p.name, {});
    r.Number("x_m", p.x_m, -1e5, 1e5);
    r.Number("y_m", p.y_m, -1e5, 1e5);
    r.OptionalNumber("heading_deg", p.heading_deg, -360, 360);
    r.Number("radius_m", p.radius_m, 0.3, 5);
    r.String("says", p.says, {});
    r.RejectUnknown();
    if (t.get("name") && p.name.find_first_not_of(" \t") == std::string::npos) {
      r.Error("name", "is empty: a place's name is what the user hears and chooses");
      continue;
    }
    if (t.get("name") && p.name.size() > 80) {
      r.Error("name", "is " + std::to_string(p.name.size()) + " characters; at most 80");
      continue;
    }
    if (!t.get("name")) continue;
    if (const Place* same = FindPlace(out.places, p.name)) {
      r.Error("name", "\"" + p.name + "\" is already the name of the place at line " +
                          std::to_string(same->line) + ": each place needs a name of its own");
      continue;
    }
    out.places.push_back(std::move(p));
  }
  if (!out.errors.empty()) out.places.clear();
  return out;
}

std::shared_ptr<const nav::FloorPlan> LoadFloorPlan(const std::string& yaml_path,
                                                    std::string* why) {
  const devices::sim::MapLoad plan = devices::sim::LoadOccupancyMap(yaml_path);
  if (!plan.map) {
    *why =
        "the floor plan cannot be used: " + (plan.errors.empty() ? yaml_path : plan.errors.front());
    return nullptr;
  }
  return std::make_shared<nav::FloorPlan>(plan.free_mask, plan.occupied_mask, plan.resolution_m,
                                          plan.origin_m);
}

PlacesLoad LoadPlaces(const std::string& path) {
  std::string why;
  const std::optional<std::string> text =
      devices::ReadSmallFile(path, kMaxPlacesBytes, "places file", &why);
  if (!text) {
    PlacesLoad out;
    out.errors.push_back(why);
    return out;
  }
  return ParsePlaces(*text, path);
}

}  // namespace idog::app
