// Sleeping through a scene (scenes/rubble_push.toml, [sleep]): the blocks
// ahead of the pushing wall sleep, the run says so in its history and
// summary, and a run resumed from the settled checkpoint (which holds
// sleeping blocks) repeats the test phase bit for bit.
#include "rubble/io/history.h"
#include "rubble/io/json.h"
#include "rubble/scene/Scene.h"
#include "rubble/solve/run.h"
#include "tests/support/support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

using namespace rubble;
namespace fs = std::filesystem;

namespace {

// Settling ends once the blocks are still; the wall (at 2 m/s here) then
// travels 0.5 m: it closes its 0.3 m gap and pushes the first block into
// the next, which has slept since settling and must wake.
const std::vector<std::string> shortened = {
    "sleep.enabled=true",      "sleep.time=0.1",
    "settle.max_duration=0.5", "materials.wall.velocity=[2.0, 0.0]",
    "indentor.stroke=0.5",     "indentor.ramp=0.02",
    "output.vtk=false",        "output.history_interval=0.005"};

test::History run(const fs::path& dir, const fs::path& resume = {},
                  std::string* progress = nullptr) {
  auto sets = shortened;
  if (progress) sets.push_back("output.progress_interval=0.5");
  auto s = scene::load_scene(fs::path(RUBBLE_SOURCE_DIR) / "scenes/rubble_push.toml", sets);
  s.output.dir = dir;
  solve::RunOptions o;
  o.quiet = progress == nullptr;
  o.resume = resume;
  std::ostringstream log;
  solve::run_scene(s, o, log);
  if (progress) *progress = log.str();
  return io::read_history_h5(dir / "history.h5");
}

} // namespace

TEST(SleepScene, BlocksAheadOfTheWallSleepAndAResumedRunRepeatsTheTest) {
  const test::TempDir tmp;
  const fs::path a = tmp / "a", b = tmp / "b";
  std::string log;
  const auto h = run(a, {}, &log);
  // The progress lines say how many blocks sleep.
  EXPECT_NE(log.find(" blocks asleep)"), std::string::npos) << log;
  const std::size_t nc = h.columns.size(), asleep = h.index("bodies_asleep [-]");
  const std::size_t phase = h.index("phase [-]");
  double most = 0;
  for (std::size_t i = 0; i < h.num_rows(); ++i) most = std::max(most, h.values[i * nc + asleep]);
  // 72 blocks rest on the floor before the wall moves: most fall asleep.
  EXPECT_GT(most, 36.0);
  const auto summary = io::read_json(a / "summary.json");
  ASSERT_TRUE(summary.contains("sleep"));
  const io::Json& sleep = summary.at("sleep");
  EXPECT_GT(sleep.value("cell_steps_skipped", 0.0), 0.0);
  EXPECT_GT(sleep.value("wakes", 0.0), 0.0); // the wall wakes its neighbours

  // Resume a copy of the run from the end of settling: the test phase
  // again, bit for bit.
  fs::copy(a, b, fs::copy_options::recursive);
  const auto r = run(b, b / "settled.h5");
  ASSERT_EQ(r.columns, h.columns);
  std::size_t first_test = 0;
  while (first_test < h.num_rows() && h.values[first_test * nc + phase] == 0) ++first_test;
  ASSERT_LT(first_test, h.num_rows());
  const std::int64_t offset =
      static_cast<std::int64_t>(r.num_rows()) - static_cast<std::int64_t>(h.num_rows());
  int compared = 0;
  for (std::size_t i = first_test + 1; i < h.num_rows(); ++i) {
    const std::int64_t j = static_cast<std::int64_t>(i) + offset;
    if (j < 0) continue;
    for (std::size_t c = 0; c < nc; ++c)
      ASSERT_EQ(r.values[static_cast<std::size_t>(j) * nc + c], h.values[i * nc + c])
          << h.columns[c] << " row " << i;
    ++compared;
  }
  EXPECT_GT(compared, 5);
}
