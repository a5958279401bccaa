// The handle module: buttons in, vibration out (paper 3.5; DESIGN.md, accessibility).
#pragma once

#include <utility>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "accessibility/button_map.hpp"
#include "accessibility/command_map.hpp"
#include "accessibility/keyboard.hpp"
#include "app/modules/module.hpp"
#include "devices/handle/handle_device.hpp"

namespace idog::app {

// The handle's buttons as the config names them ([handle.keys]), else the default keys.
access::ButtonMap ConfiguredButtons(const HandleConfig& config);

// The handle (or the keyboard at a terminal): buttons to gestures to user commands, and the
// vibration patterns the controller asks for.
class HandleModule : public Module {
 public:
  explicit HandleModule(ModuleContext& context);
  ~HandleModule() override;
  const char* name() const override { return "handle"; }
  Status Start() override;
  // A raw button change from a source other than the input device: the simulator's scripted
  // hand. It goes through the same gestures and command map as the device's.
  void ButtonChange(access::Button button, bool pressed);

 private:
  void ReadKeyboard();
  void GestureTick();
  void OnGestures(const std::vector<access::Gesture>& gestures);
  void Act(access::UserAction action);

  std::unique_ptr<devices::handle::HandleDevice> handle_;
  access::ButtonMap buttons_ = access::ButtonMap::Default();
  access::GestureRecognizer gestures_;
  std::unique_ptr<access::HandleCommands> commands_;
  access::KeyboardDecoder keyboard_;
  boost::asio::posix::stream_descriptor stdin_;
  std::array<char, 64> key_buffer_{};
  bool terminal_raw_ = false, moving_ = false;
  Timer gesture_timer_, alive_timer_;
  std::string source_ = "handle";
  bool connected_ = false;
  void AliveTick();
};

}  // namespace idog::app
