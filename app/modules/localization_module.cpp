// Localization (issue 45) as a module: the floor plan from the config, the localizer on the
// laser's returns and the base's odometry, its estimate on the bus and, when it changes, in
// words.
#include "app/modules/localization_module.hpp"

#include <numbers>

namespace idog::app {
namespace {

// An estimate untrusted this long after it was trusted is said to be lost; a start anywhere
// that has not found itself after kNotFoundS says so once.
constexpr double kLostAfterS = 10.0;
constexpr double kNotFoundS = 30.0;
// A start at a pose or a place is known this well: the robot set down by hand.
constexpr double kStartStdM = 0.3;
constexpr double kStartStdRad = 10 * std::numbers::pi / 180;

}  // namespace

LocalizationModule::LocalizationModule(ModuleContext& context)
    : Module(context), messages_(Catalogue(context.config)) {}

LocalizationModule::~LocalizationModule() { LocalizationModule::Stop(); }

Status LocalizationModule::Start() {
  const MapConfig& m = ctx_.config.map;
  if (m.file.empty()) return Status::Ok();
  std::string why;
  std::shared_ptr<const nav::FloorPlan> plan = LoadFloorPlan(m.file, &why);
  if (!plan) return Status::Error(why);
  nav::LocalizerOptions options;
  if (const Status s = options.Validate(); !s.ok()) return s;
  localizer_ = std::make_unique<nav::MonteCarloLocalizer>(std::move(plan), options);
  if (m.start == "pose") {
    localizer_->StartAt({m.start_x_m, m.start_y_m, nav::DegToRad(m.start_heading_deg)}, kStartStdM,
                        kStartStdRad);
  } else if (m.start.rfind("place:", 0) == 0) {
    const PlacesLoad places = LoadPlaces(m.places);
    const Place* p = FindPlace(places.places, m.start.substr(6));
    if (!p)
      return Status::Error("the start place \"" + m.start.substr(6) + "\" is not in " + m.places);
    // A place without a heading: any heading, found from the scans.
    localizer_->StartAt({p->x_m, p->y_m, p->heading_deg ? nav::DegToRad(*p->heading_deg) : 0.0},
                        kStartStdM, p->heading_deg ? kStartStdRad : std::numbers::pi);
  } else {
    localizer_->StartAnywhere();
  }
  untrusted_since_s_ = ctx_.Now();
  ctx_.bus.Subscribe<msg::Base>([this](const msg::Base& b) {
    odometry_ = nav::Pose2d{b.x_m, b.y_m, b.yaw_rad};
  });
  ctx_.bus.Subscribe<msg::Obstacles>([this](const msg::Obstacles& o) {
    if (!odometry_) return;  // No odometry yet: the scan cannot be placed.
    Job job{*odometry_, o.points};
    if (AppClock::is_virtual()) {
      Weigh(job);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      pending_ = std::move(job);
    }
    cv_.notify_one();
  });
  if (!AppClock::is_virtual()) worker_ = std::thread([this] { Loop(); });
  ctx_.Log("localization", "on the floor plan " + m.file + ", starting " + m.start);
  return Status::Ok();
}

void LocalizationModule::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void LocalizationModule::Loop() {
  while (true) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [this] { return stop_ || pending_.has_value(); });
      if (stop_) return;
      job = std::move(*pending_);
      pending_.reset();
    }
    Weigh(job);
  }
}

void LocalizationModule::Weigh(const Job& job) {
  const nav::LocalizationReport r = localizer_->Update(job.odometry, job.returns);
  if (!r.weighed) return;
  msg::Localization l;
  l.t_us = msg::NowMicros();
  l.converged = r.converged;
  l.x_m = r.pose.x_m;
  l.y_m = r.pose.y_m;
  l.yaw_rad = r.pose.yaw_rad;
  l.std_xy_m = r.std_xy_m;
  l.std_yaw_rad = r.std_yaw_rad;
  l.fit = r.recent_fit;
  l.particles = r.particles;
  ctx_.bus.Publish(l);
  Speak(r, ctx_.Now());
}

void LocalizationModule::Speak(const nav::LocalizationReport& r, double now) {
  if (r.converged) {
    untrusted_since_s_ = now;
    if (!said_localized_) {
      said_localized_ = true;
      said_not_localized_ = false;
      ctx_.Say({messages_.Text(access::MessageId::kLocalized),
                access::Priority::kNormal,
                "localization",
                "",
                {}});
      ctx_.Log("localization", "localized");
    }
    return;
  }
  const double untrusted_s = now - untrusted_since_s_;
  if (said_localized_ ? untrusted_s >= kLostAfterS
                      : (!said_not_localized_ && untrusted_s >= kNotFoundS)) {
    said_localized_ = false;
    said_not_localized_ = true;
    ctx_.Say({messages_.Text(access::MessageId::kNotLocalized),
              access::Priority::kNormal,
              "localization",
              "",
              {}});
    ctx_.Notice("localization", "not localized: the scans do not fit the floor plan");
  }
}

}  // namespace idog::app
