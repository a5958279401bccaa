// Which modules there are, by name, and which of their devices a config simulates.
#include "app/language.hpp"
#include "app/modules/controller_module.hpp"
#include "app/modules/handle_module.hpp"
#include "app/modules/laser_module.hpp"
#include "app/modules/localization_module.hpp"
#include "app/modules/module.hpp"
#include "app/modules/robot_module.hpp"
#include "app/modules/route_module.hpp"
#include "app/modules/speech_module.hpp"
#include "app/modules/vision_module.hpp"
#include "app/view/view_module.hpp"

namespace idog::app {

// The problems were said by `idog config check` and are logged by the speech module.
access::MessageCatalogue Catalogue(const Config& config) {
  return LoadCatalogue(config.audio.language, config.audio.messages).catalogue;
}

const std::vector<std::string>& ModuleNames() {
  static const std::vector<std::string> names = {"speech", "robot",      "laser",       "vision",
                                                 "handle", "controller", "localization", "route",
                                                 "view"};
  return names;
}

bool ModuleSimulated(const std::string& name, const Config& config) {
  if (name == "vision") return config.camera.source == "sim";
  if (name == "laser") return config.lidar.port == "sim";
  if (name == "robot") return config.robot.port == "sim";
  return false;
}

std::unique_ptr<Module> MakeModule(const std::string& name, ModuleContext& context) {
  if (name == "vision") return std::make_unique<VisionModule>(context);
  if (name == "laser") return std::make_unique<LaserModule>(context);
  if (name == "robot") return std::make_unique<RobotModule>(context);
  if (name == "controller") return std::make_unique<ControllerModule>(context);
  if (name == "handle") return std::make_unique<HandleModule>(context);
  if (name == "speech") return std::make_unique<SpeechModule>(context);
  if (name == "view") return std::make_unique<ViewModule>(context);
  if (name == "localization") return std::make_unique<LocalizationModule>(context);
  if (name == "route") return std::make_unique<RouteModule>(context);
  return nullptr;
}

}  // namespace idog::app
