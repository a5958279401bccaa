// `idog run`: the whole program on one Boost.Asio io_context thread (DESIGN.md, "Run time").
// Device I/O, timers, the control period and the guide state machine run on that thread and
// need no locks; camera capture and vision run on a worker and post their results back; speech
// runs on the speech worker. With "sim" for the camera, laser and base the devices are the
// simulated world's, stepped in real time; otherwise the real drivers (URG-04LX, Create,
// camera) are used. Every stop is logged, spoken and (where a handle vibrates) felt; every exit
// path stops the base.
#pragma once

#include <utility>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <ostream>
#include <string>
#include <thread>

#include <boost/asio.hpp>

#include "accessibility/button_map.hpp"
#include "accessibility/command_map.hpp"
#include "accessibility/guide_voice.hpp"
#include "accessibility/keyboard.hpp"
#include "accessibility/speech_worker.hpp"
#include "app/config.hpp"
#include "devices/create/create_driver.hpp"
#include "devices/handle/handle_device.hpp"
#include "devices/hokuyo/urg_driver.hpp"
#include "devices/sim/scenario.hpp"
#include "devices/sim/sim_base.hpp"
#include "devices/sim/sim_camera.hpp"
#include "devices/sim/sim_lidar.hpp"
#include "nav_core/guide_controller.hpp"

namespace idog::app {

struct RunOptions {
  std::optional<double> duration_s;  // Stop after this long; none = until a signal.
};

class GuideApp {
 public:
  GuideApp(boost::asio::io_context& io, Config config, RunOptions options, std::ostream& log);
  ~GuideApp();

  // Sets everything up and starts the loops; an error (e.g. a missing scenario) means nothing
  // started and the base never moved.
  Status Start();
  // Stops the base, says why, and ends the loop once speech has finished (at most 3 s).
  void Shutdown(const std::string& why);
  // The last drive command sent (tests).
  const nav::DriveCommand& last_command() const { return last_command_; }
  nav::GuideState state() const { return controller_.state(); }

 private:
  void Log(const std::string& line);
  void StartSim();
  void StartReal();
  void ControlTick();
  void PhysicsTick();
  void SimScanTick();
  void SimFrameTick();
  void VisionLoop();
  void Drive(const nav::DriveCommand& c);
  void Announce(const access::Announcement& a);
  void StartHandle();
  void ReadKeyboard();
  void GestureTick();
  void OnGestures(const std::vector<access::Gesture>& gestures);
  void Act(access::UserAction action);
  double Now() const;

  boost::asio::io_context& io_;
  Config config_;
  RunOptions options_;
  std::ostream& log_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  nav::GuideController controller_;
  access::MessageCatalogue messages_ = access::MessageCatalogue::English();
  access::EarconBank earcons_;
  std::unique_ptr<access::SpeechWorker> speech_;
  boost::asio::steady_timer control_timer_, physics_timer_, scan_timer_, frame_timer_,
      duration_timer_, exit_timer_;
  boost::asio::signal_set signals_;

  // The user's side: handle (or keyboard), gestures, commands, speed.
  std::unique_ptr<devices::handle::HandleDevice> handle_;
  access::ButtonMap buttons_ = access::ButtonMap::Default();
  access::GestureRecognizer gestures_;
  std::unique_ptr<access::HandleCommands> commands_;
  access::KeyboardDecoder keyboard_;
  boost::asio::posix::stream_descriptor stdin_;
  std::array<char, 64> key_buffer_{};
  bool terminal_raw_ = false;
  boost::asio::steady_timer gesture_timer_;
  std::optional<access::SpeedSetting> speed_;
  nav::UserCommand pending_command_ = nav::UserCommand::kNone;
  bool muted_ = false;
  std::optional<int> battery_percent_;

  // Latest sensor data, on the io thread.
  std::optional<int> deviation_;
  double last_vision_s_ = -1, last_scan_s_ = -1;
  std::vector<cv::Point2d> points_;
  bool bumper_ = false, cliff_ = false, wheel_drop_ = false, base_ready_ = false;
  nav::DriveCommand last_command_;
  bool started_command_sent_ = false, shutting_down_ = false;

  // Simulated devices.
  bool sim_ = false;
  std::optional<devices::sim::Scenario> scenario_;
  std::unique_ptr<devices::sim::SimBase> sim_base_;
  std::unique_ptr<devices::sim::SimLidar> sim_lidar_;
  std::unique_ptr<devices::sim::SimCamera> sim_camera_;
  double sim_t_ = 0;

  // Real devices.
  std::unique_ptr<devices::hokuyo::UrgDriver> urg_;
  std::unique_ptr<devices::create::CreateDriver> create_;

  // The vision worker: one frame at a time; a new request while busy is dropped.
  std::thread vision_thread_;
  std::mutex vision_mu_;
  std::condition_variable vision_cv_;
  std::function<cv::Mat()> vision_job_;  // Produces the frame (render or capture).
  bool vision_stop_ = false, vision_busy_ = false;
  std::atomic<long> frames_{0};
};

int RunGuide(const std::string& config_path, const RunOptions& options, std::ostream& out,
             std::ostream& log);

}  // namespace idog::app
