// The run loops' schedule (solve/run_schedule.h): events at intervals of
// simulated time, checkpoints at intervals of wall-clock time, and the
// progress line's parts, against hand-made cases.
#include "rubble/solve/run_schedule.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <thread>

using rubble::solve::detail::Periodic;
using rubble::solve::detail::Progress;
using rubble::solve::detail::WallInterval;

TEST(RunSchedule, PeriodicEventsAreDueFromTheirInstantLessTheTolerance) {
  Periodic p{0.1, 0.1};
  EXPECT_FALSE(p.due(0.09));
  EXPECT_TRUE(p.due(0.095, 0.5 * 0.02)); // within half a step of 0.02 s
  EXPECT_TRUE(p.due(0.1));
  p.advance();
  EXPECT_DOUBLE_EQ(p.next, 0.2);
  // After a jump in time (a phase change, a resume), the first instant
  // past it: 0.2 -> 0.6 for t = 0.55, and t on an instant goes past it.
  p.skip_past(0.55);
  EXPECT_NEAR(p.next, 0.6, 1e-12);
  p.skip_past(p.next);
  EXPECT_NEAR(p.next, 0.7, 1e-12);
  // Without an interval the instant stays (checkpoints off: infinity).
  Periodic never{INFINITY, 0};
  never.skip_past(1e9);
  EXPECT_FALSE(never.due(1e9));
}

TEST(RunSchedule, WallClockCheckpointsAtEvery64thStepOnceTheIntervalHasPassed) {
  WallInterval off(0);
  EXPECT_FALSE(off.due(64));
  WallInterval w(0.2); // 200 ms: far longer than two calls take on a loaded machine
  EXPECT_FALSE(w.due(64)) << "the interval has not passed";
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  EXPECT_FALSE(w.due(65)) << "not a 64th step";
  EXPECT_TRUE(w.due(128));
  w.reset();
  EXPECT_FALSE(w.due(192));
}

TEST(RunSchedule, ProgressLinesAreRateLimitedAndSayWhatIsLeft) {
  Progress quiet(0, 0, true);
  EXPECT_FALSE(quiet.due());
  Progress p(0.2, 100, false);
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  ASSERT_TRUE(p.due());
  EXPECT_FALSE(p.due()) << "a second line within the interval";
  EXPECT_GT(p.rate(1100), 0);
  std::ostringstream settling, test;
  Progress::head(settling, 1234, 0.5, true, 3.0, 0, 2.0);
  Progress::tail(settling, 2.5, "block-steps/s", 100, 10, true);
  EXPECT_EQ(settling.str(),
            "step 1234  t = 0.5 s  (settling, at most 3 s)  2.5 block-steps/s  left at most "
            "~10s");
  Progress::head(test, 5000, 1.5, false, 3.0, 1.0, 2.0);
  Progress::tail(test, 12.5, "M element-steps/s", 3600, 1, false);
  EXPECT_EQ(test.str(),
            "step 5000  t = 1.5 s  (25% of the test)  12.5 M element-steps/s  left ~1h0m");
}
