// Going to a place (issue 45) as a module: the way planned on the floor plan, and along it the
// turns asked of the guide as the user's clicks would ask them.
#include "app/modules/route_module.hpp"

#include <cmath>
#include <numbers>

namespace idog::app {
namespace {

double Distance(cv::Point2d a, cv::Point2d b) { return std::hypot(a.x - b.x, a.y - b.y); }

std::string Metres(double m) {
  return std::to_string(static_cast<long>(std::lround(std::max(m, 1.0))));
}

// The way's direction over its first metres, from where it starts.
double FirstHeading(const std::vector<cv::Point2d>& path) {
  if (path.size() < 2) return 0;
  const cv::Point2d a = path.front();
  cv::Point2d b = path.back();
  for (const cv::Point2d& p : path) {
    if (Distance(a, p) >= 1.5) {
      b = p;
      break;
    }
  }
  return std::atan2(b.y - a.y, b.x - a.x);
}

}  // namespace

RouteModule::RouteModule(ModuleContext& context)
    : Module(context), messages_(Catalogue(context.config)) {}

RouteModule::~RouteModule() { RouteModule::Stop(); }

Status RouteModule::Start() {
  const MapConfig& m = ctx_.config.map;
  if (m.file.empty()) return Status::Ok();
  std::string why;
  std::shared_ptr<const nav::FloorPlan> plan = LoadFloorPlan(m.file, &why);
  if (!plan) return Status::Error(why);
  if (!m.places.empty()) {
    PlacesLoad load = LoadPlaces(m.places);
    if (!load.errors.empty()) return Status::Error(load.errors.front());
    places_ = std::move(load.places);
  }
  nav::RouteOptions options;
  if (const Status s = options.Validate(); !s.ok()) return s;
  planner_ = std::make_shared<nav::RoutePlanner>(std::move(plan), options);
  ctx_.bus.Subscribe<msg::Destination>([this](const msg::Destination& d) { OnDestination(d); });
  ctx_.bus.Subscribe<msg::Localization>([this](const msg::Localization& l) { OnLocalization(l); });
  ctx_.bus.Subscribe<msg::Status>([this](const msg::Status& s) { OnStatus(s); });
  ctx_.bus.Subscribe<msg::User>([this](const msg::User& u) { OnUser(u); });
  return Status::Ok();
}

void RouteModule::Stop() {
  stopped_ = true;
  if (planning_.joinable()) planning_.join();
}

void RouteModule::Say(access::MessageId id, const std::map<std::string, std::string>& values) {
  ctx_.Say({messages_.Format(id, values), access::Priority::kNormal, "route", "", {}});
}

void RouteModule::Ask(access::UserAction action) {
  msg::User u;
  u.t_us = msg::NowMicros();
  u.kind = msg::User::Kind::kAction;
  u.action = action;
  u.source = "route";
  ctx_.bus.Publish(u);
}

void RouteModule::OnDestination(const msg::Destination& d) {
  ++generation_;
  route_.reset();
  destination_.reset();
  if (d.place.empty()) return;  // The way asked for is cancelled.
  const Place* p = FindPlace(places_, d.place);
  if (!p) {
    Say(access::MessageId::kPlaceUnknown, {{"place", d.place}});
    ctx_.Warn("route", "no place \"" + d.place + "\" in " + ctx_.config.map.places);
    return;
  }
  destination_ = *p;
  ctx_.Log("route", "to " + p->name + " (from " + d.source + ")");
  if (pose_) {
    Plan(*pose_);
  } else {
    Say(access::MessageId::kGoingToOnceLocalized, {{"place", p->name}});
  }
}

void RouteModule::Plan(const nav::Pose2d& from) {
  if (!destination_ || planning_now_) return;
  planning_now_ = true;
  const cv::Point2d to{destination_->x_m, destination_->y_m};
  const cv::Point2d start{from.x_m, from.y_m};
  const std::uint64_t generation = generation_;
  if (AppClock::is_virtual()) {
    OnRoute(planner_->Plan(start, to), generation);
    return;
  }
  if (planning_.joinable()) planning_.join();
  planning_ = std::thread([this, planner = planner_, start, to, generation] {
    nav::Route r = planner->Plan(start, to);
    boost::asio::post(ctx_.io, [this, r = std::move(r), generation]() mutable {
      if (!stopped_) OnRoute(std::move(r), generation);
    });
  });
}

void RouteModule::OnRoute(nav::Route route, std::uint64_t generation) {
  planning_now_ = false;
  if (generation != generation_ || !destination_) return;  // Asked for somewhere else since.
  const std::string place = destination_->name;
  if (!route.found) {
    Say(access::MessageId::kNoWayTo, {{"place", place}});
    ctx_.Warn("route", "no way to " + place + ": " + route.why);
    destination_.reset();
    return;
  }
  std::string turns;
  for (const nav::RouteTurn& t : route.turns) turns += t.left() ? "L" : "R";
  ctx_.Log("route", "to " + place + ": " + Metres(route.length_m) + " m, turns " +
                        (turns.empty() ? "none" : turns));
  Say(replanning_ ? access::MessageId::kAnotherWay : access::MessageId::kGoingTo,
      {{"place", place}, {"metres", Metres(route.length_m)}});
  replanning_ = false;
  // A way that begins behind iDog is first a turn around.
  if (pose_ && route.path_m.size() > 1 &&
      std::abs(nav::WrapAngle(FirstHeading(route.path_m) - pose_->yaw_rad)) > 2.0) {
    Say(access::MessageId::kTurnAroundFirst);
    Ask(access::UserAction::kTurnAround);
    // Turned round is facing back from where it faced (the way's first metres may cut a corner
    // the guide's turn round does not).
    turn_round_to_ = nav::WrapAngle(pose_->yaw_rad + std::numbers::pi);
    turn_round_from_ = {pose_->x_m, pose_->y_m};
  } else {
    turn_round_to_.reset();
  }
  route_ = std::move(route);
  next_turn_ = 0;
  said_next_ = asked_next_ = false;
  strayed_scans_ = 0;
}

void RouteModule::OnUser(const msg::User& u) {
  if (u.kind != msg::User::Kind::kAction || u.source == "route") return;
  switch (u.action) {
    case access::UserAction::kNextPlace:
      if (places_.empty()) {
        Say(access::MessageId::kNoPlaces);
        return;
      }
      offered_ = offered_ ? (*offered_ + 1) % places_.size() : 0;
      Say(access::MessageId::kPlaceOffered, {{"place", places_[*offered_].name},
                                             {"index", std::to_string(*offered_ + 1)},
                                             {"count", std::to_string(places_.size())}});
      return;
    case access::UserAction::kGoToPlace:
      if (!offered_) {
        Say(places_.empty() ? access::MessageId::kNoPlaces : access::MessageId::kNoPlaceOffered);
        return;
      }
      ctx_.bus.Publish(msg::Destination{msg::NowMicros(), places_[*offered_].name, u.source});
      return;
    case access::UserAction::kWhereAmI:
      WhereAmI();
      return;
    default:
      return;
  }
}

void RouteModule::WhereAmI() {
  if (!pose_) {
    Say(access::MessageId::kWhereUnknown);
    return;
  }
  if (places_.empty()) {
    Say(access::MessageId::kNoPlaces);
    return;
  }
  const cv::Point2d here{pose_->x_m, pose_->y_m};
  const Place* nearest = nullptr;
  for (const Place& p : places_) {
    if (!nearest || Distance(here, {p.x_m, p.y_m}) < Distance(here, {nearest->x_m, nearest->y_m})) {
      nearest = &p;
    }
  }
  const double d = Distance(here, {nearest->x_m, nearest->y_m});
  if (d <= nearest->radius_m) {
    Say(access::MessageId::kHere, {{"place", nearest->name}});
    return;
  }
  // Which way, from the way iDog faces: ahead and behind within 45 degrees, else a side.
  const double bearing =
      nav::WrapAngle(std::atan2(nearest->y_m - here.y, nearest->x_m - here.x) - pose_->yaw_rad);
  const double quarter = std::numbers::pi / 4;
  const access::MessageId id = std::abs(bearing) <= quarter ? access::MessageId::kPlaceIsAhead
                               : std::abs(bearing) >= 3 * quarter
                                   ? access::MessageId::kPlaceIsBehind
                               : bearing > 0 ? access::MessageId::kPlaceIsLeft
                                             : access::MessageId::kPlaceIsRight;
  Say(id, {{"place", nearest->name}, {"metres", Metres(d)}});
}

void RouteModule::OnStatus(const msg::Status& s) {
  const bool at_end = s.state == nav::GuideState::kPaused && s.reason &&
                      *s.reason == nav::GuideReason::kCorridorEnds;
  if (!at_end) {
    answered_end_ = false;
    return;
  }
  // Stopped at the corridor's end, asking the way on: the way's next turn is the answer when
  // it is near (the corner is at the junction's middle, ahead of where the guide stops).
  if (answered_end_ || !route_ || next_turn_ >= route_->turns.size() || !pose_) return;
  const nav::RouteTurn& t = route_->turns[next_turn_];
  if (Distance({pose_->x_m, pose_->y_m}, t.at_m) > kSayAheadM) return;
  answered_end_ = asked_next_ = said_next_ = true;
  ctx_.Log("route", std::string("the corridor ends: the way is ") + (t.left() ? "left" : "right"));
  Ask(t.left() ? access::UserAction::kTurnLeft : access::UserAction::kTurnRight);
}

void RouteModule::OnLocalization(const msg::Localization& l) {
  if (!l.converged) return;  // Not sure where iDog is: the turns are the user's.
  pose_ = nav::Pose2d{l.x_m, l.y_m, l.yaw_rad};
  if (!destination_) return;
  if (!route_) {
    Plan(*pose_);
    return;
  }
  Follow(*pose_);
}

void RouteModule::Follow(const nav::Pose2d& pose) {
  const nav::Route& r = *route_;
  const cv::Point2d here{pose.x_m, pose.y_m};
  // Arrived: within the place's radius.
  if (Distance(here, {destination_->x_m, destination_->y_m}) <= destination_->radius_m) {
    Ask(access::UserAction::kStop);
    Say(access::MessageId::kArrived, {{"place", destination_->name}});
    if (!destination_->says.empty()) {
      ctx_.Say({destination_->says, access::Priority::kNormal, "route", "", {}});
    }
    ctx_.Log("route", "arrived at " + destination_->name);
    destination_.reset();
    route_.reset();
    return;
  }
  if (turn_round_to_) {
    if (std::abs(nav::WrapAngle(*turn_round_to_ - pose.yaw_rad)) < kTurnedRoundRad) {
      turn_round_to_.reset();
    } else if (Distance(here, turn_round_from_) < kTurnRoundLooksM) {
      return;
    } else {
      turn_round_to_.reset();  // Gone on without turning: strayed, as any way off the route.
    }
  }
  // Where along the way iDog is: the nearest of its points.
  double nearest = 1e18, along = 0, run = 0;
  for (std::size_t i = 0; i < r.path_m.size(); ++i) {
    if (i > 0) run += Distance(r.path_m[i - 1], r.path_m[i]);
    const double d = Distance(here, r.path_m[i]);
    if (d < nearest) {
      nearest = d;
      along = run;
    }
  }
  if (nearest > kStrayM) {
    if (++strayed_scans_ >= kStrayScans) {
      ctx_.Log("route", "off the way by " + Metres(nearest) + " m: planning again");
      route_.reset();
      replanning_ = true;
      Plan(pose);
    }
    return;
  }
  strayed_scans_ = 0;
  while (next_turn_ < r.turns.size() && along > r.turns[next_turn_].along_m + 1.5) {
    ++next_turn_;  // Passed: the guide turned there (or iDog strays, and plans again).
    said_next_ = asked_next_ = false;
  }
  if (next_turn_ >= r.turns.size()) return;
  const nav::RouteTurn& t = r.turns[next_turn_];
  const double to_corner = t.along_m - along;
  if (!said_next_ && to_corner <= kSayAheadM && to_corner > kAskAheadM + 1.0) {
    said_next_ = true;
    Say(t.left() ? access::MessageId::kTurnLeftAhead : access::MessageId::kTurnRightAhead,
        {{"metres", Metres(to_corner)}});
  }
  if (!asked_next_ && to_corner <= kAskAheadM) {
    asked_next_ = said_next_ = true;
    Ask(t.left() ? access::UserAction::kTurnLeft : access::UserAction::kTurnRight);
  }
}

}  // namespace idog::app
