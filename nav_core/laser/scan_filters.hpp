// The paper's laser filters (section 3.3): moving average and moving median with adjustable
// windows. Both run over neighbouring beams of one scan, not over successive scans: at 10 Hz
// and 0.5 m/s the robot moves 5 cm between scans and a walking person more, so a filter over
// time would smear and delay exactly the obstacles that matter, while a spike on one beam (dust,
// a glossy edge) is removed by its neighbours. Error-code beams (no return) are left out of
// every window; a beam whose window holds no valid value stays an error code.
#pragma once

#include "nav_core/laser/laser_scan.hpp"

namespace idog::nav {

// `window` is the number of beams, odd, >= 1 (1 = unchanged).
LaserScan MovingAverage(const LaserScan& scan, int window);
LaserScan MovingMedian(const LaserScan& scan, int window);

}  // namespace idog::nav
