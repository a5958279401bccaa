// Random worlds for the simulator (issue 15): from a seed, a corridor or a sidewalk with boxes
// and bins against the walls and in the way, people standing, people walking toward the robot,
// walking ahead of it, and stepping out to cross in front of it. The same seed gives the same
// scenario on every machine (the generator draws from its own mt19937_64, no library
// distribution).
//
// What is drawn is a fair test, not a trap: every static obstacle leaves a way past at least
// kWayPastM wide, obstacles are at least 2.5 m apart along the way, nobody stands within 3.5 m
// of the start, walkers keep to lanes clear of the static obstacles with room beside them, a
// crossing person steps out while the robot, at its top speed, is still at least 3 m short of
// where they cross, and walkers stop for a robot in their way, as people do (Obstacle::yields).
// A collision in such a world is the guide's fault.
#pragma once

#include <cstdint>
#include <optional>

#include "devices/sim/scenario.hpp"

namespace idog::devices::sim {

// The free width left beside any static obstacle: the robot (0.34 m) with the pass clearance
// (0.3 m) on each side and a little over.
inline constexpr double kWayPastM = 1.05;

Scenario RandomScenario(std::uint64_t seed);

// A random world on a floor plan (issue 15): `floor_plan`, a map scenario (its map, start, goal
// and the user's presses are kept), with boxes, bins and people standing along the route its
// user takes (start, each press's place, the goal, by the shortest free ways between them), and
// people walking toward the robot and stepping out across its way, drawn from `seed` with the
// same rules of fairness as RandomScenario: a way past every static thing at least kWayPastM
// wide (measured across the route in the map at the thing's ends and middle), nothing within
// 3.5 m of the start or 2.5 m of a press's place (the user's turns), nothing on a bend of the
// route, walkers only on straight stretches of it. nullopt when `floor_plan` has no map or no
// free way from its start to its goal.
std::optional<Scenario> RandomFloorPlanScenario(std::uint64_t seed, const Scenario& floor_plan);

}  // namespace idog::devices::sim
