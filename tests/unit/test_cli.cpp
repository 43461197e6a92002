// The `rubble` command: exit codes (0 success, 2 bad input), messages, and
// the outputs of a short run read back with VTK's reader and as CSV/JSON.
#include "rubble/io/history.h"
#include "rubble/io/json.h"
#include "rubble/io/vtk.h"
#include "tests/support/support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

using rubble::test::read_text;
using rubble::test::run_cli;
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

namespace {

// A small, fast scene (four blocks on a floor) for the run tests.
const std::string stack = std::string(" ") + RUBBLE_SOURCE_DIR + "/tests/data/stack_demo.toml";

} // namespace

TEST(Cli, HelpAndUsageErrors) {
  EXPECT_EQ(run_cli("--help").code, 0);
  auto r = run_cli("run --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("--set"));
  EXPECT_EQ(run_cli("").code, 2); // a subcommand is required
  EXPECT_EQ(run_cli("frobnicate").code, 2);
  EXPECT_EQ(run_cli("mesh").code, 2); // missing arguments
  EXPECT_EQ(run_cli("mesh x.geo -o y.msh --order 3").code, 2);
}

TEST(Cli, NumericOptionsSayTheirRange) {
  // CLI11's PositiveNumber printed its bound, a 309-digit number.
  for (const char* t : {"0", "-2", "5000", "1.5", "x", "99999999999999999999"}) {
    const auto r = run_cli(std::string("run --threads ") + t);
    EXPECT_EQ(r.code, 2) << t;
    EXPECT_THAT(
        r.out,
        HasSubstr(std::string("--threads: must be an integer from 1 to 4096, not '") + t + "'"));
    EXPECT_THAT(r.out, Not(HasSubstr("00000000000000000000000")));
  }
  auto r = run_cli("sweep x.toml --jobs 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("--jobs: must be an integer from 1 to 1024, not '0'"));
  r = run_cli("sweep x.toml -j 2000");
  EXPECT_THAT(r.out, HasSubstr("--jobs: must be an integer from 1 to 1024, not '2000'"));
  r = run_cli("mesh x.geo -o y.msh --size -1");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out,
              HasSubstr("--size: must be a number >= 0 (0 keeps the script's sizes), not '-1'"));
  r = run_cli("mesh x.geo -o y.msh --size 1e-320");
  EXPECT_THAT(r.out, HasSubstr("not '1e-320' (not a normal floating-point number)"));
  r = run_cli("mesh x.geo -o y.msh --size inf");
  EXPECT_THAT(r.out, HasSubstr("not 'inf' (not a finite number)"));
}

TEST(Cli, BadInputExitsWithTwoAndSaysWhere) {
  const rubble::test::TempDir tmp;
  auto r = run_cli("run /nonexistent/scene.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("/nonexistent/scene.toml: no such scene file"));
  r = run_cli("run" + stack + " --set time.dtt=1 --out " + (tmp / "bad").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("--set time.dtt: unknown key 'time.dtt'"));
  r = run_cli("run" + stack + " --set time.dt=1.0 --set time.duration=2 --out " +
              (tmp / "bad").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("key 'time.dt' = 1 s is above the stable limit"));
  r = run_cli("info /nonexistent/keel.msh");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("no such file"));
  // A geometry script with a syntax error (in its own process: gmsh's parser
  // does not recover from one).
  std::ofstream(tmp / "broken.geo") << "Point(1) = {0, 0, 0;\n";
  r = run_cli("mesh " + (tmp / "broken.geo").string() + " -o " + (tmp / "broken.msh").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("broken.geo: gmsh could not read the script"));
}

TEST(Cli, MeshAndInfo) {
  const rubble::test::TempDir tmp;
  const auto msh = tmp / "stack.msh";
  auto r = run_cli("mesh builtin:stack2d.geo -o " + msh.string() + " --size 0.05");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(msh));
  r = run_cli("info " + msh.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("bodies           5"));
  EXPECT_THAT(r.out, HasSubstr("materials        ice, floor"));
  EXPECT_THAT(r.out, HasSubstr("boundary groups  floor"));
  r = run_cli("info builtin:bond_pair.geo");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("bond facets      10 (total length 1 m)"));
  EXPECT_THAT(run_cli("builtins").out, HasSubstr("bond_pair.geo, punch2d.geo, stack2d.geo"));
}

TEST(Cli, ShortRunWritesReadableOutputs) {
  const rubble::test::TempDir tmp;
  const auto dir = tmp / "run";
  auto r = run_cli("run" + stack + " -q --out " + dir.string() +
                   " --set time.duration=0.002 --set output.interval=0.001 --set "
                   "output.history_interval=0.0005");
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"scene.toml", "mesh.msh", "rubble.pvd", "history.csv", "history.h5",
                        "summary.json", "checkpoint.h5"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  // The series: a frame at t = 0, at each interval, and at the end.
  const std::string pvd = read_text(dir / "rubble.pvd");
  EXPECT_THAT(pvd, HasSubstr("vtk/state_000000.vtu"));
  EXPECT_THAT(pvd, HasSubstr("vtk/state_000003.vtu"));
  const auto grid = rubble::io::read_vtu(dir / "vtk/state_000003.vtu");
  EXPECT_EQ(grid.num_cells(), 304); // builtin stack2d.geo at element size 0.1
  ASSERT_NE(grid.cell_array("von_mises [Pa]"), nullptr);
  ASSERT_NE(grid.point_array("displacement [m]"), nullptr);
  ASSERT_NE(grid.cell_array("body_id"), nullptr);
  // The blocks have started to fall onto the floor: some stress, some motion.
  double vm = 0;
  for (double v : grid.cell_array("von_mises [Pa]")->values) vm = std::max(vm, v);
  EXPECT_GT(vm, 0.0);
  // History: named columns with units, one row per record.
  const auto h = rubble::io::read_history_h5(dir / "history.h5");
  ASSERT_GE(h.columns.size(), 13u);
  EXPECT_EQ(h.columns[0], "t [s]");
  EXPECT_EQ(h.columns.back(), "F_floor_y [N/m]");
  EXPECT_GE(h.num_rows(), 4);
  const std::string summary = read_text(dir / "summary.json");
  EXPECT_THAT(summary, HasSubstr("\"status\": \"complete\""));
  EXPECT_THAT(summary, HasSubstr("\"seed\": 1"));
  // Where the wall time went: setup, the steps' passes, output (the rest of
  // the wall time). The setup and the passes must not add up to more than
  // the wall time (laps counted twice would), the passes are the step
  // time, and a stack of deformable blocks on a floor spends time in the
  // element, contact, body-load and update passes but none in bonds.
  const auto js = rubble::io::read_json(dir / "summary.json");
  ASSERT_TRUE(js.contains("pass_time [s]"));
  const auto& pt = js.at("pass_time [s]");
  double passes = 0;
  for (const char* k : {"elements", "broad_phase", "contact", "bonds", "body_loads", "update",
                        "energies", "other", "setup", "output"}) {
    ASSERT_TRUE(pt.contains(k)) << k;
    const double t = pt.at(k).get<double>();
    EXPECT_GE(t, 0.0) << k;
    if (std::string(k) != "setup" && std::string(k) != "output") passes += t;
  }
  for (const char* k : {"elements", "contact", "body_loads", "update"})
    EXPECT_GT(pt.at(k).get<double>(), 0.0) << k;
  EXPECT_EQ(pt.at("bonds").get<double>(), 0.0);
  const double wall = js.at("wall_time [s]").get<double>();
  const double setup = pt.at("setup").get<double>();
  EXPECT_GT(setup, 0.0);
  EXPECT_LE(setup + passes, wall * (1 + 1e-9));
  EXPECT_NEAR(pt.at("output").get<double>(), wall - setup - passes, 1e-6 * wall);
  EXPECT_NEAR(js.at("step_time [s]").get<double>(), passes, 1e-9 * wall);
}

TEST(Cli, ResumeContinuesTheHistory) {
  const rubble::test::TempDir tmp;
  const auto dir = tmp / "resume";
  const std::string common =
      stack + " -q --out " + dir.string() + " --set output.history_interval=0.0005";
  ASSERT_EQ(run_cli("run" + common + " --set time.duration=0.001").code, 0);
  const auto first = rubble::io::read_history_h5(dir / "history.h5");
  auto r = run_cli("run" + common + " --set time.duration=0.002 --resume " +
                   (dir / "checkpoint.h5").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto second = rubble::io::read_history_h5(dir / "history.h5");
  EXPECT_GT(second.num_rows(), first.num_rows());
  // The rows before the checkpoint are kept as they were.
  const std::size_t nc = first.columns.size();
  for (std::size_t i = 0; i + 1 < static_cast<std::size_t>(first.num_rows()); ++i)
    EXPECT_EQ(second.values[i * nc], first.values[i * nc]) << i;
  EXPECT_EQ(run_cli("run" + common + " --resume " + (dir / "nothing.h5").string()).code, 2);
}

TEST(Cli, EstimateRunsNothing) {
  const rubble::test::TempDir tmp;
  const auto dir = tmp / "estimate";
  auto r = run_cli("run" + stack + " --estimate --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("time step"));
  EXPECT_THAT(r.out, HasSubstr("element-steps"));
  EXPECT_THAT(r.out, HasSubstr("estimated time"));
  EXPECT_FALSE(fs::exists(dir)) << "--estimate wrote a run directory";
  r = run_cli("run" + stack + " --estimate --set time.dt=1.0 --set time.duration=2");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("above the stable limit"));
}

// Threads that must share a processor (taskset, OMP_PROC_BIND) are
// warned about, in the log and in summary.json's omp_wait; threads that
// each may have a processor of their own are not.
TEST(Cli, ThreadsOnOneProcessorAreWarnedAbout) {
  if (std::system("taskset -c 0 true > /dev/null 2>&1") != 0) GTEST_SKIP() << "no taskset";
  const rubble::test::TempDir tmp;
  const auto dir = tmp / "affinity";
  const std::string args = "run" + stack + " --out " + dir.string() +
                           " --set time.duration=0.001 --threads 2 --wait passive";
  auto r = run_cli(args, "env -u OMP_PROC_BIND -u OMP_PLACES taskset -c 0");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("rubble: warning: the 2 threads may run on 1 processor only"));
  EXPECT_THAT(read_text(dir / "summary.json"), HasSubstr("may run on 1 processor only"));
  // --wait auto does not spin on a shared processor.
  fs::remove_all(dir);
  std::string auto_args = args;
  auto_args.replace(auto_args.find("--wait passive"), 14, "--wait auto");
  r = run_cli(auto_args, "env -u OMP_PROC_BIND -u OMP_PLACES -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT "
                         "-u RUBBLE_OMP_WAIT taskset -c 0");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("passive (--wait auto: 1 processor allowed for 2 threads)"));
  // Two threads on two processors: nothing said.
  if (std::thread::hardware_concurrency() >= 2 &&
      std::system("taskset -c 0,1 true > /dev/null 2>&1") == 0) {
    fs::remove_all(dir);
    r = run_cli(args, "env -u OMP_PROC_BIND -u OMP_PLACES taskset -c 0,1");
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_THAT(r.out, Not(HasSubstr("warning: the 2 threads")));
  }
}

// --wait: how the OpenMP threads wait (apps/threads_env.h). The program sets
// the policy and executes itself again; the log and summary.json say what
// it chose and why. A user's OMP_WAIT_POLICY is kept.
TEST(Cli, WaitPolicyIsChosenAndReported) {
  const rubble::test::TempDir tmp;
  const auto dir = tmp / "wait";
  const std::string clean = "env -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT -u RUBBLE_OMP_WAIT";
  const std::string run =
      "run" + stack + " --out " + dir.string() + " --set time.duration=0.001 --threads 2 --wait ";
  // The binary called through env, with the variables removed and `env` set.
  auto with_env = [&](const std::string& env, const std::string& args) {
    return run_cli(args, clean + (env.empty() ? "" : " " + env));
  };
  auto r = with_env("", run + "passive");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("threads: 2 (OpenMP waiting: passive (--wait passive))"));
  EXPECT_THAT(read_text(dir / "summary.json"),
              HasSubstr("\"omp_wait\": \"passive (--wait passive)\""));
  fs::remove_all(dir);
  r = with_env("", run + "spin");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("OpenMP waiting: spin (--wait spin), GOMP_SPINCOUNT=10000"));
  fs::remove_all(dir);
  r = with_env("", run + "auto");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("(--wait auto: "));
  EXPECT_THAT(r.out, HasSubstr("processors idle at start)"));
  fs::remove_all(dir);
  r = with_env("OMP_WAIT_POLICY=passive", run + "spin");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("as set in the environment (OMP_WAIT_POLICY=passive"));
  // One thread: nothing to choose, nothing said.
  fs::remove_all(dir);
  r = with_env("", "run" + stack + " --out " + dir.string() + " --set time.duration=0.001");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, Not(HasSubstr("OpenMP waiting")));
  EXPECT_EQ(with_env("", run + "sometimes").code, 2);
}
