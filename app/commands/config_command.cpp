#include "app/commands/config_command.hpp"

#include <filesystem>
#include <ostream>

#include "app/config.hpp"
#include "app/places.hpp"

namespace idog::app {
namespace {

std::string Building(const MapConfig& m) {
  if (m.file.empty()) return ", no floor plan";
  std::string s = ", floor plan " + std::filesystem::path(m.file).filename().string();
  if (!m.places.empty()) {
    s += " with " + std::to_string(LoadPlaces(m.places).places.size()) + " places";
  }
  return s + ", starting " + (m.start == "pose" ? "at the pose given" : m.start);
}

}  // namespace

int RunConfigCheck(const std::string& path, std::ostream& out, std::ostream& err) {
  const ConfigLoad load = LoadConfig(path);
  if (!load.config) {
    err << "idog: the config " << path << " has " << load.errors.size()
        << (load.errors.size() == 1 ? " error" : " errors")
        << "; nothing will start until it is fixed:\n";
    for (const auto& e : load.errors) err << "  " << e << "\n";
    return 2;
  }
  const Config& c = *load.config;
  out << path << ": valid. camera " << c.camera.source << ", lidar " << c.lidar.port << ", robot "
      << c.robot.port << ", handle " << c.handle.device << ", audio " << c.audio.sink
      << ", guiding at " << c.control.set_speed_mps << " m/s"
      << (c.guide.autostart ? ", starts by itself" : "")
      << (c.view.listen.empty() ? ", no live view"
                                : ", live view on " + c.view.listen +
                                      (c.view.token_file.empty() ? " (Stop only)" : ""))
      << Building(c.map) << ", speaking " << c.audio.language << "\n";
  for (const auto& n : load.notes) out << "  note: " << n << "\n";
  return 0;
}

}  // namespace idog::app
