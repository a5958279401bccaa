// The modules of paper 3.1 (vision, laser, controller, robot) and of iDog (handle, speech), each
// talking to the others only through the bus (app/bus). `idog run` starts them all in one
// process; `idog daemon MODULE` starts one of them on the LCM bus. A module's code is the same
// either way.
//
// Simulation is per device: a "sim" camera renders, and a "sim" laser scans, the scenario's
// world from the pose the robot module reports (the truth for a simulated base, odometry for a
// real one), so a simulated camera and laser can run against a real Create or its emulator.
#pragma once

#include <utility>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <boost/asio.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>

#include "accessibility/button_map.hpp"
#include "accessibility/command_map.hpp"
#include "accessibility/guide_voice.hpp"
#include "accessibility/keyboard.hpp"
#include "accessibility/messages.hpp"
#include "accessibility/speech_worker.hpp"
#include "app/bus/bus.hpp"
#include "app/bus/messages.hpp"
#include "app/clock.hpp"
#include "app/config.hpp"
#include "devices/create/create_driver.hpp"
#include "devices/handle/handle_device.hpp"
#include "devices/hokuyo/urg_driver.hpp"
#include "devices/sim/scenario.hpp"
#include "devices/sim/sim_base.hpp"
#include "devices/sim/sim_camera.hpp"
#include "devices/sim/sim_lidar.hpp"
#include "nav_core/guide_controller.hpp"
#include "nav_core/status.hpp"
#include "nav_core/supervisor.hpp"
#include "nav_core/vanishing_point.hpp"

namespace idog::app {

namespace view {
struct Request;
struct Outcome;
}  // namespace view

// What every module is given.
struct ModuleContext {
  boost::asio::io_context& io;
  Bus& bus;
  const Config& config;
  // The scenario when anything is simulated (loaded once by whoever starts the modules).
  const devices::sim::Scenario* scenario = nullptr;
  // The modules' clock: time since the start. Modules take time from here, never from the
  // system directly, so that one place decides what "now" is.
  AppClock::time_point start = AppClock::now();
  std::chrono::nanoseconds Elapsed() const {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(AppClock::now() - start);
  }
  double Now() const { return std::chrono::duration<double>(Elapsed()).count(); }
  // The bus link's counts (accepted, dropped, forged, ...) when the bus goes over LCM; unset in
  // one process.
  std::function<std::vector<std::pair<std::string, long>>()> link_counts = nullptr;
  void Log(const std::string& module, const std::string& text) const {
    bus.Publish(msg::Event{msg::NowMicros(), module, text});
  }
  // Asks the speech module (here or elsewhere) to say it.
  void Say(access::Announcement a) const {
    bus.Publish(msg::Speech{msg::NowMicros(), msg::Speech::Kind::kSay, std::move(a), ""});
  }
};

class Module {
 public:
  explicit Module(ModuleContext& context) : ctx_(context) {}
  virtual ~Module() = default;
  Module(const Module&) = delete;
  Module& operator=(const Module&) = delete;

  virtual const char* name() const = 0;
  // Opens the module's devices and starts its loops; an error means nothing started.
  virtual Status Start() = 0;
  // For the shutdown path: stop whatever moves or streams, at once (synchronously).
  virtual void Stop() {}

 protected:
  ModuleContext& ctx_;
};

// The message catalogue with the caregiver's replacements (config [audio] messages).
access::MessageCatalogue Catalogue(const Config& config);

// Names accepted by `idog daemon`, in the order `idog run` starts them.
const std::vector<std::string>& ModuleNames();
// Makes the module called `name` (one of ModuleNames()).
std::unique_ptr<Module> MakeModule(const std::string& name, ModuleContext& context);
// True when `name`'s devices are simulated in this config (it then needs the scenario).
bool ModuleSimulated(const std::string& name, const Config& config);

// Vision (paper 3.2): frames from the camera (or rendered) on a worker thread, one at a time
// (a frame due while the last is still being processed is skipped), the VP estimator, and a
// msg::Vision per frame.
class VisionModule : public Module {
 public:
  using FrameTap = std::function<void(std::int64_t frame, std::int64_t t_us, const cv::Mat&)>;
  explicit VisionModule(ModuleContext& context);
  ~VisionModule() override;
  const char* name() const override { return "vision"; }
  Status Start() override;
  void Stop() override;
  // Called on the vision thread with every frame processed (the recorder).
  void SetFrameTap(FrameTap tap) { tap_ = std::move(tap); }
  // Called on the vision thread with every frame and its report (the simulator's --video);
  // `keep_edges` asks the estimator for the edge image the overlay draws. Set before Start().
  using ReportTap = std::function<void(const cv::Mat&, const nav::VpReport&)>;
  void SetReportTap(ReportTap tap, bool keep_edges) {
    report_tap_ = std::move(tap);
    keep_edges_ = keep_edges;
  }
  // A frame is being rendered or processed (virtual time waits for it: the simulator is
  // deterministic only if each frame is done before the clock moves on).
  bool Busy();
  // Waits until no frame is in hand. In virtual time a frame is rendered and processed only
  // here, while the io_context's thread waits: its result is then posted at the same point of
  // every run, never in the middle of a poll (where it would land before or after other
  // handlers as the machine's load decides, and the same scenario would not run the same).
  void WaitIdle();

 private:
  void FrameTick();
  void Loop();
  // A picture with the overlay for the live view, when one is wanted and due (vision thread).
  void MaybePicture(const cv::Mat& frame, const nav::VpReport& report, std::int64_t n,
                    std::int64_t t_us);
  std::atomic<double> pictures_until_s_{-1e9};
  std::atomic<double> picture_every_s_{0.25};
  double last_picture_s_ = -1e9;  // Vision thread only.

  bool sim_ = false;
  std::unique_ptr<devices::sim::SimCamera> camera_;
  devices::sim::RobotPose pose_;
  double sim_t_ = 0;
  Timer frame_timer_;
  std::thread thread_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::function<cv::Mat()> job_;
  bool stop_ = false, busy_ = false;
  bool released_ = false;  // Virtual time: the job may run (WaitIdle is waiting for it).
  std::int64_t frames_ = 0;
  long errors_ = 0;
  FrameTap tap_;
  ReportTap report_tap_;
  bool keep_edges_ = false;
};

// Laser (paper 3.3): the URG-04LX (or the simulated scanner) at 10 Hz, the spatial median
// filter, and per scan a msg::Scan (raw) and a msg::Obstacles (filtered, robot frame).
class LaserModule : public Module {
 public:
  explicit LaserModule(ModuleContext& context);
  const char* name() const override { return "laser"; }
  Status Start() override;
  void Stop() override;

 private:
  void SimTick();
  void Publish(const nav::LaserScan& scan, const nav::LaserMount& mount);

  std::unique_ptr<devices::sim::SimLidar> sim_;
  devices::sim::RobotPose pose_;
  double sim_t_ = 0;
  Timer timer_;
  std::unique_ptr<devices::hokuyo::UrgDriver> urg_;
  std::int64_t seq_ = 0;
};

// Robot (paper 3.5): drive commands to the Create (or the simulated base), its sensors and
// pose out. Its own safety layer: no drive command for the watchdog time stops the base; while
// a bumper, cliff or wheel-drop sensor is active, commands that move the base are refused.
class RobotModule : public Module {
 public:
  explicit RobotModule(ModuleContext& context);
  const char* name() const override { return "robot"; }
  Status Start() override;
  void Stop() override;

 private:
  void OnDrive(const msg::Drive& d);
  void PhysicsTick();
  void WatchdogTick();
  void PublishState();
  void Apply(const nav::DriveCommand& c);

  access::MessageCatalogue messages_;
  std::unique_ptr<devices::sim::SimBase> sim_;
  double sim_t_ = 0;
  nav::BaseGuard guard_;
  Timer physics_timer_, watchdog_timer_;
  std::unique_ptr<devices::create::CreateDriver> create_;
  msg::Base state_;
  bool hazard_ = false, moving_ = false, announced_silence_ = false;
  long refused_ = 0;
};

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

  access::MessageCatalogue messages_ = access::MessageCatalogue::English();
  std::unique_ptr<devices::handle::HandleDevice> handle_;
  access::ButtonMap buttons_ = access::ButtonMap::Default();
  access::GestureRecognizer gestures_;
  std::unique_ptr<access::HandleCommands> commands_;
  access::KeyboardDecoder keyboard_;
  boost::asio::posix::stream_descriptor stdin_;
  std::array<char, 64> key_buffer_{};
  bool terminal_raw_ = false, moving_ = false, connected_before_ = false;
  Timer gesture_timer_, alive_timer_;
  std::string source_ = "handle";
  bool connected_ = false;
  void AliveTick();
};

// Speech: espeak-ng on its worker, earcons, the announcement policy; mute is the user's.
class SpeechModule : public Module {
 public:
  explicit SpeechModule(ModuleContext& context);
  ~SpeechModule() override;
  const char* name() const override { return "speech"; }
  Status Start() override;
  void Stop() override;
  // Says `text` urgently and waits (at most `wait`) until it has been played: the shutdown path.
  void SayFinal(const std::string& text, std::chrono::milliseconds wait);

 private:
  access::MessageCatalogue messages_ = access::MessageCatalogue::English();
  access::EarconBank earcons_;
  std::unique_ptr<access::SpeechWorker> speech_;
  bool muted_ = false;
};

// The live view (issue 16; the paper's control window): a local web page for the caregiver and
// the engineer, served from [view] listen. It reads the bus like any module; Stop from the page
// is for anyone, start, speed and tuning need the token; every command from it goes on the bus
// as the handle's do, is logged and is said.
class ViewModule : public Module {
 public:
  explicit ViewModule(ModuleContext& context);
  ~ViewModule() override;
  const char* name() const override { return "view"; }
  Status Start() override;
  void Stop() override;
  // The port it listens on (0: not listening).
  unsigned short port() const;

 private:
  struct State;
  void Tick();
  void Send(const nlohmann::json& j);
  static void Keep(std::deque<nlohmann::json>& list, const nlohmann::json& item, std::size_t most);
  nlohmann::json StateJson();
  nlohmann::json ScanJson();
  nlohmann::json Hello();
  view::Outcome OnRequest(const view::Request& r);
  void SayLater(access::MessageId id);

  std::unique_ptr<State> s_;
  access::MessageCatalogue messages_;
};

}  // namespace idog::app
