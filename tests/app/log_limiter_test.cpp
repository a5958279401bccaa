// The device log's limiter: a failing device's line once, then once every 30 s with the count.
#include "app/bus/log_limiter.hpp"

#include <gtest/gtest.h>

namespace idog::app {
namespace {

TEST(LogLimiter, ARepeatedLineIsPrintedOnceThenEveryIntervalWithItsCount) {
  LogLimiter limiter;  // 30 s.
  std::vector<std::string> printed;
  for (int i = 0; i <= 650; ++i) {  // Every 100 ms for 65 s.
    const double t = i * 0.1;
    if (auto l = limiter.Pass(t, "vision", "camera: the camera device is not open"))
      printed.push_back(*l);
  }
  ASSERT_EQ(printed.size(), 3u);
  EXPECT_EQ(printed[0], "camera: the camera device is not open");
  EXPECT_EQ(printed[1], "camera: the camera device is not open (and 299 more like it in 30 s)");
  EXPECT_EQ(printed[2], "camera: the camera device is not open (and 299 more like it in 30 s)");
}

TEST(LogLimiter, LinesAlikeButForTheirNumbersAreOneKindAndOtherLinesPass) {
  LogLimiter limiter;
  EXPECT_TRUE(limiter.Pass(0, "robot", "open failed; trying again in 200 ms"));
  EXPECT_FALSE(limiter.Pass(0.2, "robot", "open failed; trying again in 400 ms"));
  EXPECT_FALSE(limiter.Pass(0.6, "robot", "open failed; trying again in 1600 ms"));
  // Another module's, or other words: their own kind.
  EXPECT_TRUE(limiter.Pass(0.6, "laser", "open failed; trying again in 1600 ms"));
  EXPECT_TRUE(limiter.Pass(0.7, "robot", "lost: the port vanished"));
  EXPECT_EQ(*limiter.Pass(31, "robot", "open failed; trying again in 5000 ms"),
            "open failed; trying again in 5000 ms (and 2 more like it in 31 s)");
  // Once past the interval with nothing held, the line is as it came.
  EXPECT_EQ(*limiter.Pass(70, "robot", "open failed; trying again in 5000 ms"),
            "open failed; trying again in 5000 ms");
}

TEST(LogLimiter, MemoryIsBoundedAndTheOldestKindIsForgotten) {
  LogLimiter limiter(30, 4);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(limiter.Pass(i, "m", std::string(1, char('a' + i))));
  EXPECT_FALSE(limiter.Pass(5, "m", "d"));
  EXPECT_TRUE(limiter.Pass(6, "m", "e"));  // Forgets "a", printed first.
  EXPECT_TRUE(limiter.Pass(7, "m", "a"));  // So "a" is new again.
  EXPECT_FALSE(limiter.Pass(8, "m", "e"));
}

}  // namespace
}  // namespace idog::app
