// The controller module (paper 3.4).
#pragma once

#include <utility>

#include <array>
#include <cstdint>
#include <optional>

#include "accessibility/device_voice.hpp"
#include "app/modules/module.hpp"
#include "nav_core/guide/guide_controller.hpp"
#include "nav_core/safety/supervisor.hpp"

namespace idog::app {

// Controller (paper 3.4): the guide state machine and the arbitration every control period,
// from the latest vision, obstacles and base messages; the user's commands; every stream's
// deadline. Publishes the drive command, the status, what to say and what to vibrate.
class ControllerModule : public Module {
 public:
  explicit ControllerModule(ModuleContext& context);
  const char* name() const override { return "controller"; }
  Status Start() override;
  void Stop() override;

 private:
  void Tick();
  void OnUser(const msg::User& u);
  void OnTune(const msg::Tune& t);
  void OnBase(const msg::Base& b);
  void Send(const nav::DriveCommand& c, bool manual = false);
  void Say(const access::Announcement& a);
  std::optional<nav::DriveCommand> ManualCommand(double now) const;
  // Re-arms a stream's deadline; when it passes, the supervisor hears of it at once and what
  // it forbids is stopped (the next control period then enters the fault and says so).
  void Arm(Timer& deadline, double seconds);
  // Passes the command in force through the supervisor's gate again (new facts: a scan, a
  // hazard, a deadline) and sends the stop it asks for; says which rule, if one did.
  nav::Veto Enforce();
  // Logs and says what the supervisor reports (streams lost and back, the battery).
  void Report(const nav::SupervisorReport& report);
  void LogStaleStop(nav::Stream stream);
  // Says which devices are not answering, and which are back (accessibility/device_voice.hpp).
  void SayDevices(double now, const nav::SupervisorReport& report);
  access::DeviceVoice device_voice_;
  access::DeviceVoice::Seen devices_seen_;  // At the last control period.
  bool handle_connected_ = false;
  std::array<bool, 4> stale_logged_{};
  bool Moving() const;
  std::optional<nav::WayEvent> WaitingFor() const;
  std::uint64_t scans_ = 0;               // Scans received, to tell a new one from the last.
  std::optional<nav::Pose2d> scan_pose_;  // The base's odometry when the last scan came.
  nav::GuideController controller_;
  nav::Supervisor supervisor_;
  nav::SupervisorInputs facts_;
  access::MessageCatalogue messages_ = access::MessageCatalogue::English();
  Timer timer_, camera_deadline_, lidar_deadline_, base_deadline_, handle_deadline_;
  nav::DriveCommand last_sent_;
  bool last_manual_ = false;
  std::optional<access::SpeedSetting> speed_;
  std::optional<int> deviation_;
  msg::Base base_;
  bool stopped_ = false;
  nav::UserCommand pending_ = nav::UserCommand::kNone;
  // The arrow-key override (paper 3.5): the last direction and until when it holds.
  std::optional<msg::User::Direction> manual_;
  double manual_until_s_ = -1;
  bool manual_refused_said_ = false;
};

}  // namespace idog::app
