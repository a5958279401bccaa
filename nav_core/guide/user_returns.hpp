// The laser's returns from the user's own body. The URG-04LX at the robot's front sees 120
// degrees to each side: the front of the person holding the handle, 0.3-0.5 m away at 100-120
// degrees on their side, is in every scan. Taken for an obstacle, the user would stand in their
// own way: their room always too little (single file for ever), a "person" tracked beside the
// robot, a wall fitted through them. A group of neighbouring returns that lies wholly where the
// handle lets the user be is the user; a group that runs on beyond (a wall, the side of a
// corridor) is not, even where part of it passes there. The safety envelope is not filtered:
// anything ahead of the robot, the user too, brakes it.
#pragma once

#include <vector>

#include <opencv2/core/types.hpp>

#include "nav_core/guide/passing.hpp"

namespace idog::nav {

struct UserZone {
  // The user's centre beside the robot (robot frame: x forward, y left) and how far from it
  // they may be: half their width and the play of a person at a handle, across (turned about
  // their hand) and along (a step behind, a moment late in a turn: `back_m`); never further
  // forward than their front and a short step (`front_m` ahead of their centre), so that
  // nothing beside the robot's own way is taken for them.
  cv::Point2d beside_m{-0.25, -0.45};
  double radius_m = 0.25 + 0.10;
  double back_m = 0.30;
  double front_m = 0.25 + 0.10;
  // Walking behind (single file), on their way there or back beside: anywhere behind the
  // robot (x at most `behind_x_m`) within `behind_radius_m` of its centre; following where it
  // went, they are up to 60 degrees to either side of straight behind after a turn. Only
  // then: beside the robot, a pillar at its back corner is a pillar.
  bool behind = false;
  double behind_x_m = -0.05;
  double behind_radius_m = 1.0;
};

// The zone for the user of `o` (user_side, user_width_m, user_beside_m, user_behind_m) at a
// robot of `robot_radius_m`; with `behind`, behind the robot too.
UserZone ZoneOfUser(const PassingOptions& o, double robot_radius_m, bool behind);

// Whether p (robot frame) is where the user may be.
bool InUserZone(const UserZone& zone, cv::Point2d p);

// For each return (robot frame, in the scan's order), whether it is the user's: a run of returns
// each within `gap_m` of the next, every one of them in the zone.
std::vector<bool> UserReturns(const std::vector<cv::Point2d>& points, const UserZone& zone,
                              double gap_m = 0.12);

// The returns that are not the user's.
std::vector<cv::Point2d> WithoutTheUser(const std::vector<cv::Point2d>& points,
                                        const UserZone& zone);

}  // namespace idog::nav
