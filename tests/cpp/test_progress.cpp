// The progress line and the summary line of a run (progress.hpp): the time left at the pace so far.
#include "chute/progress.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace chute;

TEST(Progress, DurationsReadAsSecondsMinutesOrHours) {
  EXPECT_EQ(duration_text(8.34), "8.3 s");
  EXPECT_EQ(duration_text(59.94), "59.9 s");
  EXPECT_EQ(duration_text(59.96), "1 min 00 s");
  EXPECT_EQ(duration_text(245.0), "4 min 05 s");
  EXPECT_EQ(duration_text(7620.0), "2 h 07 min");
  EXPECT_EQ(duration_text(-1e-9), "0.0 s");
}

TEST(Progress, TimeLeftIsThePaceSoFar) {
  EXPECT_DOUBLE_EQ(time_left(2.5, 0.0, 10.0, 4.0), 12.0);    // a quarter in 4 s: 12 s to go
  EXPECT_DOUBLE_EQ(time_left(6.0, 4.0, 12.0, 1.0), 3.0);     // continued from a checkpoint at 4 s
  EXPECT_TRUE(std::isnan(time_left(0.05, 0.0, 10.0, 4.0)));  // under 1 % done: no pace yet
  EXPECT_TRUE(std::isnan(time_left(5.0, 0.0, 10.0, 0.2)));   // under half a second
}

TEST(Progress, LineNamesTimeShareStepsAndTimeLeft) {
  EXPECT_EQ(progress_text(2.5, 10.0, 41234, 4.0),
            "t = 2.5000 / 10 s    25%   41234 steps   4.0 s elapsed, about 12.0 s left");
  EXPECT_EQ(progress_text(0.01, 10.0, 3, 0.1), "t = 0.0100 / 10 s     0%   3 steps   0.1 s elapsed");
}

TEST(Progress, SummaryGivesTheThroughput) {
  EXPECT_EQ(run_summary("s.toml", 82993, 2000, 1.12, "out.h5"),
            "s.toml: 82993 steps x 2000 cells in 1.12 s (148.2 M cell-steps/s) -> out.h5");
  EXPECT_EQ(run_summary("s.toml", 10, 20, 0.0, "o.h5"),
            "s.toml: 10 steps x 20 cells in 0.00 s (0.0 M cell-steps/s) -> o.h5");
}
