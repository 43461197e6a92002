// Resuming the embedded punch-through demo (freeze bonds, buoyancy, stick-slip
// friction, settling, an indentor ramp, snapshots, interval checkpoints)
// after stops in every phase: the resumed run's history.csv, history.h5 and
// VTK series must equal the uninterrupted run's to the last bit, whatever
// the step of the stop and the thread count of either part. Bit for bit is
// the right tolerance: the explicit step is deterministic, and any state
// the checkpoint missed (a record schedule, a running mean, a friction
// history, a pending phase change) shows as a difference at some bit.
#include "rubble/io/checkpoint.h"
#include "rubble/io/history.h"
#include "rubble/scene/Scene.h"
#include "rubble/solve/run.h"
#include "tests/support/support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <sstream>

using namespace rubble;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> demo_keys(const fs::path& dir) {
  return {"output.dir=\"" + dir.string() + "\"", "settle.max_duration=0.3", "settle.ramp=0.1",
          // A fast indentor: bonds soften and fail within the short test.
          "boundaries.indentor.velocity=[0.0, -2.0]", "indentor.ramp=0.01", "indentor.stroke=0.06",
          "indentor.snapshots=[0.01, 0.03]", "output.interval=0.005",
          "output.history_interval=0.001", "output.checkpoint_interval=0.01"};
}

struct Outputs {
  std::string csv, pvd, bonds_pvd;
  io::HistoryTable h5;
  solve::RunResult result;
};

Outputs outputs_of(const fs::path& dir, const solve::RunResult& r) {
  return {test::read_text(dir / "history.csv"), test::read_text(dir / "rubble.pvd"),
          test::read_text(dir / "bonds.pvd"), io::read_history_h5(dir / "history.h5"), r};
}

solve::RunResult run(const fs::path& dir, int threads, std::int64_t stop_at = -1,
                     const fs::path& resume = {}) {
  solve::RunOptions o;
  o.quiet = true;
  o.threads = threads;
  o.stop_at_step = stop_at;
  o.resume = resume;
  std::ostringstream log;
  return solve::run_scene(scene::default_scene(demo_keys(dir)), o, log);
}

void expect_same(const Outputs& a, const Outputs& b, const std::string& what) {
  EXPECT_EQ(a.h5.columns, b.h5.columns) << what;
  ASSERT_EQ(a.h5.num_rows(), b.h5.num_rows()) << what;
  std::size_t differ = 0, first = a.h5.values.size();
  for (std::size_t i = 0; i < a.h5.values.size(); ++i)
    if (std::memcmp(&a.h5.values[i], &b.h5.values[i], sizeof(double)) != 0) {
      ++differ;
      first = std::min(first, i);
    }
  EXPECT_EQ(differ, 0u) << what << ": first difference in row " << first / a.h5.columns.size()
                        << ", column " << a.h5.columns[first % a.h5.columns.size()];
  EXPECT_TRUE(a.csv == b.csv) << what << ": history.csv differs";
  EXPECT_EQ(a.pvd, b.pvd) << what;
  EXPECT_EQ(a.bonds_pvd, b.bonds_pvd) << what;
  EXPECT_EQ(a.result.steps, b.result.steps) << what;
}

std::int64_t checkpoint_steps(const fs::path& file) {
  return io::read_checkpoint(file).integers.at("steps").at(0);
}

// The uninterrupted run, once for every test below.
class DemoResume : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    root = new test::TempDir("DemoResume");
    const auto dir = *root / "whole";
    whole = new Outputs(outputs_of(dir, run(dir, 1)));
    settle_steps = checkpoint_steps(dir / "settled.h5");
  }
  static void TearDownTestSuite() {
    delete whole;
    delete root;
  }
  // Stops at `stops` steps in turn (each part on its own thread count),
  // then runs to the end, and compares with the uninterrupted run.
  static void stop_and_resume(const std::string& name, const std::vector<std::int64_t>& stops,
                              const std::vector<int>& threads) {
    const auto dir = *root / name;
    solve::RunResult r = run(dir, threads[0], stops[0]);
    ASSERT_TRUE(r.stopped) << name;
    ASSERT_EQ(r.steps, stops[0]) << name;
    for (std::size_t k = 1; k <= stops.size(); ++k) {
      const std::int64_t stop = k < stops.size() ? stops[k] : -1;
      r = run(dir, threads[k % threads.size()], stop, dir / "checkpoint.h5");
      ASSERT_EQ(r.stopped, stop >= 0) << name;
    }
    expect_same(*whole, outputs_of(dir, r), name);
  }
  // The suite's runs (each test of it runs in a process of its own under
  // ctest, with the uninterrupted run of SetUpTestSuite).
  static test::TempDir* root;
  static Outputs* whole;
  static std::int64_t settle_steps;
};
test::TempDir* DemoResume::root = nullptr;
Outputs* DemoResume::whole = nullptr;
std::int64_t DemoResume::settle_steps = 0;

} // namespace

TEST_F(DemoResume, TheScenePassesEveryPhase) {
  // The stops below land in settling, the ramp and the test only if the
  // phases are long enough, and bonds soften in the test.
  ASSERT_GT(settle_steps, 5000);
  const double dt = whole->result.time / static_cast<double>(whole->result.steps);
  EXPECT_GT(whole->result.steps - settle_steps, static_cast<std::int64_t>(0.02 / dt));
  const auto& cols = whole->h5.columns;
  const auto col = std::find(cols.begin(), cols.end(), "bonds_softening [-]") - cols.begin();
  double softening = 0;
  for (std::size_t r = 0; r < whole->h5.num_rows(); ++r)
    softening = std::max(softening, whole->h5.values[r * cols.size() + col]);
  EXPECT_GT(softening, 0) << "no bond softens in the test";
}

TEST_F(DemoResume, StopsWhileSettlingResumeBitForBit) {
  stop_and_resume("settle_early", {1500}, {1, 2});
  stop_and_resume("settle_late", {settle_steps - 1}, {2, 1});
}

TEST_F(DemoResume, StopsAtTheSettledStateAndInTheRampResumeBitForBit) {
  // At the step settling ends the test begins first: the stop lands on the
  // settled state (the checkpoint settled.h5 also holds).
  stop_and_resume("settled", {settle_steps}, {1});
  stop_and_resume("ramp", {settle_steps + 700}, {1, 2});
}

TEST_F(DemoResume, StopsInTheTestWithBondsSofteningResumeBitForBit) {
  const std::int64_t stop = settle_steps + 3000;
  const auto dir = *root / "test_phase";
  ASSERT_TRUE(run(dir, 2, stop).stopped);
  // Bonds are softening at the stop (the cohesive history must carry over).
  const auto c = io::read_checkpoint(dir / "checkpoint.h5");
  const auto& state = c.integers.at("bond_state");
  EXPECT_GT(std::count(state.begin(), state.end(), 1), 0) << "no bond is softening at the stop";
  const auto r = run(dir, 1, -1, dir / "checkpoint.h5");
  EXPECT_FALSE(r.stopped);
  expect_same(*whole, outputs_of(dir, r), "test phase");
}

TEST_F(DemoResume, StopsInEveryPhaseOfOneRunResumeBitForBit) {
  stop_and_resume("chain", {800, settle_steps + 100, settle_steps + 2500}, {1, 2, 1, 2});
}

TEST_F(DemoResume, ACheckpointRestoredAndWrittenAgainIsTheSame) {
  const auto dir = *root / "again";
  const std::int64_t stop = settle_steps + 1200;
  ASSERT_TRUE(run(dir, 1, stop).stopped);
  const auto before = io::read_checkpoint(dir / "checkpoint.h5");
  // Resumed and stopped at once: the checkpoint is written from the restored state.
  ASSERT_TRUE(run(dir, 2, stop, dir / "checkpoint.h5").stopped);
  const auto after = io::read_checkpoint(dir / "checkpoint.h5");
  EXPECT_EQ(before.strings, after.strings);
  EXPECT_EQ(before.integers, after.integers);
  ASSERT_EQ(before.reals.size(), after.reals.size());
  for (const auto& [name, values] : before.reals) {
    const auto& other = after.reals.at(name);
    ASSERT_EQ(values.size(), other.size()) << name;
    EXPECT_EQ(std::memcmp(values.data(), other.data(), values.size() * sizeof(double)), 0) << name;
  }
}

TEST_F(DemoResume, ResumingFromTheSettledCheckpointRepeatsTheTest) {
  // settled.h5 of a complete run: the test phase again, into the same
  // directory (its rows and frames cut to those written while settling).
  const auto dir = *root / "from_settled";
  run(dir, 1);
  const auto r = run(dir, 2, -1, dir / "settled.h5");
  expect_same(*whole, outputs_of(dir, r), "from settled.h5");
}
