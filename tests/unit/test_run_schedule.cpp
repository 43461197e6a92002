// The run loops' schedule (solve/run_schedule.h): events at intervals of
// simulated time, checkpoints at intervals of wall-clock time, and the
// progress line's parts, and the adaptive step (solve/step_control.h),
// against hand-made cases.
#include "rubble/solve/run_schedule.h"
#include "rubble/solve/step_control.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <thread>

using rubble::solve::StepControl;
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

// The step against a sequence of live bounds, for a scene step of 1e-4 s:
// a bound below the step lowers it to 0.8 of the bound; a bound between the
// step and 1.25 / 0.8 of it leaves it; a larger one raises it, never above
// the scene's; no contact (an infinite bound) returns it to the scene's.
TEST(StepControl, TheStepFollowsTheLiveBoundWithinItsBand) {
  using C = StepControl::Change;
  StepControl s(1e-4, true);
  EXPECT_EQ(s.update(2e-4), C::none); // at the scene's step already
  EXPECT_EQ(s.dt(), 1e-4);
  EXPECT_EQ(s.update(0.9e-4), C::lowered);
  EXPECT_DOUBLE_EQ(s.dt(), 0.72e-4);
  EXPECT_EQ(s.update(0.8e-4), C::none); // above the step: no cut
  EXPECT_EQ(s.update(1.1e-4), C::none); // 0.88e-4 < 1.25 x 0.72e-4 = 0.9e-4
  EXPECT_EQ(s.update(1.2e-4), C::raised);
  EXPECT_DOUBLE_EQ(s.dt(), 0.96e-4);
  // Near the scene's step: up to it once 0.8 of the bound reaches it.
  EXPECT_EQ(s.update(1.24e-4), C::none); // 0.992e-4
  EXPECT_EQ(s.update(1.25e-4), C::raised);
  EXPECT_EQ(s.dt(), 1e-4);
  EXPECT_EQ(s.update(0.5e-4), C::lowered);
  EXPECT_EQ(s.update(INFINITY), C::raised);
  EXPECT_EQ(s.dt(), 1e-4);
  EXPECT_DOUBLE_EQ(s.dt_min(), 0.4e-4);
  EXPECT_EQ(s.changes(), 5);
}

// Below the floor (1e-2 of the scene's step) the step is refused and
// stays; a step that may not adapt reports the bound's fall and stays.
TEST(StepControl, AFallBelowTheFloorOrWithoutAdaptingIsReported) {
  using C = StepControl::Change;
  StepControl s(1e-4, true);
  EXPECT_EQ(s.update(1e-6), C::too_small); // 0.8e-6 < 1e-6
  EXPECT_EQ(s.dt(), 1e-4);
  EXPECT_EQ(s.update(1.3e-6), C::lowered); // 1.04e-6
  StepControl fixed(1e-4, false);
  EXPECT_EQ(fixed.update(0.99e-4), C::violated);
  EXPECT_EQ(fixed.dt(), 1e-4);
  EXPECT_EQ(fixed.update(1e-4), C::none); // at the bound: allowed
  EXPECT_EQ(fixed.changes(), 0);
  // A checkpoint's state restored.
  StepControl r(1e-4, true);
  r.restore(0.5e-4, 0.3e-4, 7);
  EXPECT_EQ(r.dt(), 0.5e-4);
  EXPECT_EQ(r.dt_min(), 0.3e-4);
  EXPECT_EQ(r.update(0.7e-4), C::none);   // 0.56e-4 < 1.25 x 0.5e-4
  EXPECT_EQ(r.update(0.8e-4), C::raised); // 0.64e-4
  EXPECT_EQ(r.changes(), 8);
}
