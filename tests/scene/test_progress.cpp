// Progress lines of a long run (run.cpp): printed while the keel settles
// and during the test, each with the step, the simulated time, the phase,
// the element-step rate and the time left.
#include "rubble/scene/Scene.h"
#include "rubble/solve/run.h"
#include "tests/support/support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

using namespace rubble;

TEST(Progress, LinesDuringSettlingAndTestWithTimeLeft) {
  const test::TempDir tmp;
  const auto dir = tmp / "run";
  auto s = scene::default_scene({"settle.max_duration=0.05", "settle.ramp=0.05",
                                 "indentor.stroke=0.002", "indentor.ramp=0.01", "output.vtk=false",
                                 "output.progress_interval=0.02", "indentor.snapshots=[]"});
  s.output.dir = dir;
  solve::RunOptions opts;
  std::ostringstream log;
  solve::run_scene(s, opts, log);
  std::istringstream in(log.str());
  std::string line;
  int settling = 0, test = 0;
  long last_step = -1;
  while (std::getline(in, line)) {
    if (line.rfind("step ", 0) != 0) continue;
    const long step = std::stol(line.substr(5));
    EXPECT_GT(step, last_step) << line;
    last_step = step;
    EXPECT_NE(line.find(" M element-steps/s  left "), std::string::npos) << line;
    if (line.find("(settling, at most 0.05 s)") != std::string::npos) {
      EXPECT_NE(line.find("left at most ~"), std::string::npos) << line;
      EXPECT_EQ(test, 0) << "a settling line after the test began: " << line;
      ++settling;
    } else {
      EXPECT_NE(line.find("% of the test)"), std::string::npos) << line;
      ++test;
    }
  }
  // 0.05 s of settling and 0.025 s of test at a step of ~6.5e-6 s are about
  // 11,000 steps, a second or more of wall time: several lines of each at
  // 0.02 s intervals.
  EXPECT_GE(settling, 2) << log.str();
  EXPECT_GE(test, 1) << log.str();
}
