// The localization module (issue 45): where iDog is on the building's floor plan.
#pragma once

#include <utility>

#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "app/modules/module.hpp"
#include "app/places.hpp"
#include "nav_core/localize/monte_carlo_localizer.hpp"

namespace idog::app {

// With a floor plan in the config ([map] file), Monte Carlo localization on it
// (nav_core/localize) from each scan's returns (msg::Obstacles) and the base's odometry at
// that scan (msg::Base), starting as [map] start says; publishes msg::Localization after each
// scan weighed, and says when iDog knows where it is and when it no longer does (the user then
// knows the turns are theirs to choose). Without a floor plan it does nothing.
//
// Threads: in real time the scans are weighed on the module's own thread (a start anywhere
// weighs 200000 poses at its first scan, a tenth of a second, which must not hold up the
// control loop on the io_context); a scan that comes while one is weighed replaces any that
// waits. In virtual time (`idog sim`) time stands still while a scan is weighed, and it is
// weighed at once, on the io_context's thread, so that a run is the same every time.
class LocalizationModule : public Module {
 public:
  explicit LocalizationModule(ModuleContext& context);
  ~LocalizationModule() override;
  const char* name() const override { return "localization"; }
  Status Start() override;
  void Stop() override;

 private:
  struct Job {
    nav::Pose2d odometry;
    std::vector<cv::Point2d> returns;
  };
  void Weigh(const Job& job);
  void Loop();
  void Speak(const nav::LocalizationReport& r, double now);

  access::MessageCatalogue messages_;
  std::unique_ptr<nav::MonteCarloLocalizer> localizer_;
  std::optional<nav::Pose2d> odometry_;
  std::thread worker_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::optional<Job> pending_;
  bool stop_ = false;
  // What the user has been told, on the weighing thread: localized or not, and since when the
  // estimate has not been trusted.
  bool said_localized_ = false, said_not_localized_ = false;
  double untrusted_since_s_ = 0;
};

}  // namespace idog::app
