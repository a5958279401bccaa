// The route module (issue 45): taking the user to a place on the building's floor plan.
#pragma once

#include <utility>

#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/modules/module.hpp"
#include "app/places.hpp"
#include "nav_core/guide/turn_round.hpp"
#include "nav_core/route/route_planner.hpp"

namespace idog::app {

// With a floor plan and its places in the config ([map] file, places): on a msg::Destination
// (a place asked for by name), the way there from where the localizer says iDog is
// (nav_core/route), said ("Going to Room 204, 35 metres."); then along it, each turn said a few
// metres ahead ("In 8 metres, turning left.") and asked of the guide just before its corner as
// the user's click would ask it (msg::User, source "route": the guide's own turn machinery
// finds the opening and turns), a way behind asked as a turn around, the way planned again
// when iDog strays from it (a turn the user chose, a way blocked), and at the place the guide
// stopped and the arrival said (the place's own words too). While the localizer is not sure
// where iDog is, nothing is asked: the user chooses the turns, as without a floor plan.
//
// The user chooses with the handle (accessibility/command_map.hpp): "next place" (the right
// button held) says the places one by one, "go to place" (the right button clicked twice)
// asks for the one said; "where am I" (the left button clicked twice) says the nearest place
// and which way it is.
//
// Threads: a way across a building is an A* over a million cells (up to a few tenths of a
// second): in real time it is planned on a thread of its own and the result posted back to the
// io_context; in virtual time at once. Everything else on the io_context's thread.
class RouteModule : public Module {
 public:
  explicit RouteModule(ModuleContext& context);
  ~RouteModule() override;
  const char* name() const override { return "route"; }
  Status Start() override;
  void Stop() override;

  // How far ahead of a corner its turn is said and asked, metres along the way.
  static constexpr double kSayAheadM = 8.0;
  static constexpr double kAskAheadM = 2.5;
  // Farther than this from the way, for kStrayScans trusted estimates running, is off it.
  static constexpr double kStrayM = 2.0;
  static constexpr int kStrayScans = 3;
  // Asked to turn round first: turned once it faces within this of the way; until then it may go
  // on this far looking for room to turn round with the user (the guide's look_m, and kStrayM
  // off the way beyond).
  static constexpr double kTurnedRoundRad = 0.8;
  static constexpr double kTurnRoundLooksM = nav::kTurnRoundLookM + kStrayM;

 private:
  void OnDestination(const msg::Destination& d);
  void OnLocalization(const msg::Localization& l);
  void OnStatus(const msg::Status& s);
  void OnUser(const msg::User& u);
  void WhereAmI();
  void Plan(const nav::Pose2d& from);
  void OnRoute(nav::Route route, std::uint64_t generation);
  void Follow(const nav::Pose2d& pose);
  void Ask(access::UserAction action);
  void Say(access::MessageId id, const std::map<std::string, std::string>& values = {});

  access::MessageCatalogue messages_;
  std::vector<Place> places_;
  std::shared_ptr<const nav::RoutePlanner> planner_;
  std::thread planning_;
  std::optional<Place> destination_;
  std::optional<nav::Pose2d> pose_;  // The latest trusted estimate.
  std::uint64_t generation_ =
      0;  // Of the destination asked: a late way for an older one is dropped.
  bool planning_now_ = false;
  bool replanning_ = false;
  std::optional<nav::Route> route_;
  std::size_t next_turn_ = 0;
  bool said_next_ = false, asked_next_ = false;
  int strayed_scans_ = 0;
  // The way begins behind: asked to turn round, to face back (this heading), from there. Until
  // it faces it, the guide may go on a few metres looking for room to turn round with the user
  // (nav_core/guide/turn_round.hpp): not strayed, and no turn asked yet.
  std::optional<double> turn_round_to_;
  cv::Point2d turn_round_from_;
  bool answered_end_ = false;
  std::optional<std::size_t> offered_;  // The place last said by "next place".  // The corridor's
                                        // end asked "left or right?", and the way answered.
  bool stopped_ = false;
};

}  // namespace idog::app
