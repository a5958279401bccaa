// The handle as a module: the input device (libevdev) or the keyboard at a terminal, gestures
// (debounce, clicks, holds), the caregiver's command map with its stop-on-press rule, and the
// vibration patterns. The arrow keys are the override of paper 3.5, sent to the controller.
#include <termios.h>
#include <unistd.h>

#include "app/modules/handle_module.hpp"

namespace idog::app {

access::ButtonMap ConfiguredButtons(const HandleConfig& config) {
  if (config.keys.empty()) return access::ButtonMap::Default();
  access::ButtonMap buttons;
  for (const auto& [b, key] : config.keys) {
    std::string ignored;
    buttons.Add(key, *access::ParseButton(b), &ignored);  // Validated with the config.
  }
  return buttons;
}

HandleModule::HandleModule(ModuleContext& context)
    : Module(context),
      stdin_(context.io),
      gesture_timer_(context.io),
      alive_timer_(context.io) {}

HandleModule::~HandleModule() {
  if (terminal_raw_) {
    termios t{};
    tcgetattr(0, &t);
    t.c_lflag |= ICANON | ECHO;
    tcsetattr(0, TCSANOW, &t);
  }
}

Status HandleModule::Start() {
  const HandleConfig& config = ctx_.config.handle;
  access::CommandMap map = access::CommandMap::Default();
  for (const auto& [gesture, action] : config.gestures) {
    std::string ignored;
    map.Bind(*access::ParseBinding(gesture, &ignored),
             *access::ParseUserAction(action));  // Validated with the config.
  }
  commands_ = std::make_unique<access::HandleCommands>(map, config.deadman);
  buttons_ = ConfiguredButtons(config);
  ctx_.bus.Subscribe<msg::Status>([this](const msg::Status& s) {
    moving_ = s.state == nav::GuideState::kGuiding || s.state == nav::GuideState::kAvoiding;
  });
  ctx_.bus.Subscribe<msg::Haptic>([this](const msg::Haptic& h) {
    if (handle_) handle_->Vibrate(access::ToRumble(access::Pattern(h.cue)));
  });
  gesture_timer_.expires_after(std::chrono::milliseconds(50));
  GestureTick();
  alive_timer_.expires_after(std::chrono::milliseconds(0));
  AliveTick();
  if (config.device == "none") return Status::Ok();
  if (config.device == "keyboard") {
    source_ = "keyboard";
    if (!isatty(0)) return Status::Ok();  // A service or a test: no terminal to read.
    termios t{};
    tcgetattr(0, &t);
    t.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
    tcsetattr(0, TCSANOW, &t);
    terminal_raw_ = true;
    connected_ = true;
    stdin_.assign(dup(0));
    ctx_.Log("handle",
             "keyboard: space = main button (click: start, press: stop), + / - = faster / "
             "slower, w = why, s = status, c = check the devices, m = mute, x = stop, arrows = "
             "drive by hand when "
             "stopped");
    ReadKeyboard();
    return Status::Ok();
  }
  devices::handle::HandleOptions h;
  h.device = config.device;
  h.keys = buttons_.codes();
  h.grab = config.grab;
  handle_ = std::make_unique<devices::handle::HandleDevice>(
      ctx_.io.get_executor(), h,
      [this](const devices::handle::KeyChange& k) {
        const auto b = buttons_.Lookup(k.code);
        if (!b || k.repeat) return;
        // The kernel's event times share no clock with ours: the gesture timing uses arrival.
        OnGestures(gestures_.Event(*b, k.pressed, ctx_.Elapsed()));
      },
      [this](const devices::handle::HandleDevice::Event& e) {
        using K = devices::handle::HandleDevice::EventKind;
        if (e.kind == K::kConnected) {
          ctx_.Log("handle", "handle: " + e.message);
        } else {
          ctx_.LogDevice("handle", "handle: " + e.message);
        }
        connected_ = e.kind == K::kConnected;
        // Lost and back are said by the controller's device voice, from this module's
        // heartbeat (msg::Handle's connected).
        if (e.kind == K::kLost) {
          // Without its handle the user cannot stop it.
          ctx_.bus.Publish(msg::User{msg::NowMicros(),
                                     msg::User::Kind::kAction,
                                     access::UserAction::kStop,
                                     {},
                                     "handle lost"});
        }
      });
  handle_->Start();
  return Status::Ok();
}

void HandleModule::ButtonChange(access::Button button, bool pressed) {
  OnGestures(gestures_.Event(button, pressed, ctx_.Elapsed()));
}

void HandleModule::ReadKeyboard() {
  stdin_.async_read_some(
      boost::asio::buffer(key_buffer_), [this](const boost::system::error_code& e, std::size_t n) {
        if (e) return;
        const auto now = ctx_.Elapsed();
        for (const access::KeyboardCommand& k :
             keyboard_.Feed(std::string(key_buffer_.data(), n))) {
          using K = access::KeyboardCommand;
          if (k.kind == K::Kind::kButton) {
            // A key is a press and a release at once: a click.
            OnGestures(gestures_.Event(k.button, true, now));
            OnGestures(gestures_.Event(k.button, false, now + std::chrono::milliseconds(60)));
          } else if (k.kind == K::Kind::kAction) {
            Act(k.action);
          } else {
            using D = msg::User::Direction;
            const D d = k.direction == K::Direction::kForward ? D::kForward
                        : k.direction == K::Direction::kBack  ? D::kBack
                        : k.direction == K::Direction::kLeft  ? D::kLeft
                                                              : D::kRight;
            ctx_.bus.Publish(msg::User{msg::NowMicros(), msg::User::Kind::kManual,
                                       access::UserAction::kStop, d, source_});
          }
        }
        ReadKeyboard();
      });
}

void HandleModule::AliveTick() {
  alive_timer_.async_wait([this](const boost::system::error_code& e) {
    if (e) return;
    alive_timer_.expires_at(alive_timer_.expiry() + std::chrono::milliseconds(200));
    ctx_.bus.Publish(msg::Handle{msg::NowMicros(), connected_, ctx_.config.handle.device});
    AliveTick();
  });
}

void HandleModule::GestureTick() {
  gesture_timer_.async_wait([this](const boost::system::error_code& e) {
    if (e) return;
    gesture_timer_.expires_at(gesture_timer_.expiry() + std::chrono::milliseconds(50));
    OnGestures(gestures_.Tick(ctx_.Elapsed()));
    GestureTick();
  });
}

void HandleModule::OnGestures(const std::vector<access::Gesture>& gestures) {
  for (const access::Gesture& g : gestures) {
    if (const auto a = commands_->OnGesture(g, moving_)) Act(*a);
  }
}

void HandleModule::Act(access::UserAction action) {
  if (action != access::UserAction::kStop) {
    ctx_.bus.Publish(msg::Speech{msg::NowMicros(), msg::Speech::Kind::kEarcon, {}, "button"});
  }
  ctx_.bus.Publish(msg::User{msg::NowMicros(), msg::User::Kind::kAction, action, {}, source_});
}

}  // namespace idog::app
