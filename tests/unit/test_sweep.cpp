// Sweeps: the grid and list forms, bad sweep files named by line and key,
// and the runner (through the `rubble` binary): parallel runs, a failing run
// reported in the table without stopping the others, resumption that skips
// finished runs, run directories holding another scene refused (or rerun
// with --overwrite), bad scenes refused before any run, failed analyses
// reported and retried, and a stopped sweep stopping and resuming its runs.
#include "rubble/analysis/punch.h"
#include "rubble/analysis/sweep.h"
#include "rubble/common/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

using namespace rubble;
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

namespace {

const fs::path tmp = fs::temp_directory_path() / "rubble_test_sweep";
const std::string stack = std::string(RUBBLE_SOURCE_DIR) + "/tests/data/stack_demo.toml";

fs::path write(const std::string& name, const std::string& text) {
  fs::create_directories(tmp);
  const auto p = tmp / name;
  std::ofstream(p) << text;
  return p;
}

std::string error_of(const std::string& text) {
  try {
    analysis::load_sweep(write("bad.toml", text));
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string read(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int run(const std::string& args, std::string& out) {
  // One log per process and call: ctest runs the tests in parallel processes.
  static int calls = 0;
  fs::create_directories(tmp);
  const auto log =
      tmp / ("cli_" + std::to_string(::getpid()) + "_" + std::to_string(calls++) + ".txt");
  const int status = std::system(
      (std::string(RUBBLE_BINARY) + " " + args + " > " + log.string() + " 2>&1").c_str());
  std::ifstream in(log);
  std::stringstream s;
  s << in.rdbuf();
  out = s.str();
  fs::remove(log);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

} // namespace

TEST(Sweep, GridAndList) {
  const auto grid = analysis::load_sweep(write("grid.toml", R"([sweep]
name = "g"
scene = ")" + stack + R"("
repetitions = 2
[sweep.set]
"time.duration" = 0.01
[sweep.grid]
"interfaces.freeze.tau_cr" = [1.0e4, 3e4, 50000]
"ridge.seed" = [1, 2]
)"));
  // 3 x 2 grid points x 2 repetitions, the last key varying fastest.
  ASSERT_EQ(grid.runs.size(), 12u);
  EXPECT_EQ(grid.columns,
            (std::vector<std::string>{"interfaces.freeze.tau_cr", "ridge.seed", "scene.seed"}));
  EXPECT_EQ(grid.runs[0].name, "r001");
  EXPECT_EQ(grid.runs[11].name, "r012");
  // Values keep their TOML type: floats stay floats, integers integers.
  EXPECT_EQ(grid.runs[0].overrides,
            (std::vector<std::string>{"time.duration=0.01", "interfaces.freeze.tau_cr=10000.0",
                                      "ridge.seed=1", "scene.seed=1"}));
  EXPECT_EQ(grid.runs[11].values, (std::vector<std::string>{"50000", "2", "2"}));
  EXPECT_EQ(grid.dir, fs::path("runs/g"));

  const auto list = analysis::load_sweep(write("list.toml", R"([sweep]
[[sweep.runs]]
"contact.friction" = 0.05
[[sweep.runs]]
"contact.friction" = 0.3
"scene.name" = "x"
)"));
  ASSERT_EQ(list.runs.size(), 2u);
  EXPECT_EQ(list.columns, (std::vector<std::string>{"contact.friction", "scene.name"}));
  EXPECT_EQ(list.runs[0].overrides, (std::vector<std::string>{"contact.friction=0.05"}));
  EXPECT_EQ(list.runs[1].overrides,
            (std::vector<std::string>{"contact.friction=0.3", "scene.name=\"x\""}));
  EXPECT_TRUE(list.scene.empty()); // the embedded default scene
}

TEST(Sweep, BadFilesAreNamed) {
  EXPECT_THAT(error_of("[sweep]\nfrob = 1\n[sweep.grid]\n\"a.b\" = [1]\n"),
              HasSubstr("bad.toml:2:1: unknown key 'sweep.frob'"));
  EXPECT_THAT(error_of("[sweep.grid]\n\"a.b\" = 1\n"),
              HasSubstr("key 'sweep.grid.a.b': a grid key takes a non-empty array of values"));
  EXPECT_THAT(error_of("[sweep]\nname = \"x\"\n"), HasSubstr("neither a [sweep.grid] nor"));
  EXPECT_THAT(error_of("[sweep.grid]\n\"a\" = [1]\n[[sweep.runs]]\n\"a\" = 2\n"),
              HasSubstr("not both"));
  EXPECT_THAT(error_of("[sweep]\nscene = \"/no/such.toml\"\n[sweep.grid]\n\"a\" = [1]\n"),
              HasSubstr("no such scene file"));
  EXPECT_THAT(error_of("[sweep]\njobs = -1\n[sweep.grid]\n\"a\" = [1]\n"), HasSubstr("sweep.jobs"));
}

TEST(Sweep, FailingRunIsReportedAndFinishedRunsAreSkipped) {
  fs::remove_all(tmp / "out");
  const auto file = write("s.toml", R"([sweep]
name = "s"
scene = ")" + stack + R"("
dir = ")" + (tmp / "out").string() +
                                        R"("
jobs = 2
analyze = false
[sweep.set]
"time.duration" = 0.002
"output.vtk" = false
[sweep.grid]
"time.dt" = [0.0, 0.001, 1.0e-6]
)");
  std::string out;
  // One run fails (its time step is above the stable limit, which only the
  // run finds): the sweep finishes the others and exits with 3.
  EXPECT_EQ(run("sweep " + file.string(), out), 3) << out;
  EXPECT_THAT(out, HasSubstr("3 to run"));
  EXPECT_THAT(out, HasSubstr("r002: failed (exit code 2)"));
  EXPECT_THAT(out, HasSubstr("2 complete, 0 skipped (finished before), 0 stopped, 1 failed"));
  const std::string table = read(tmp / "out/sweep.csv");
  // A comment line, the header and one row per run.
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 5);
  EXPECT_THAT(table, HasSubstr("r001,0.0,complete"));
  EXPECT_THAT(table, HasSubstr("r002,0.001,failed"));
  EXPECT_THAT(table, HasSubstr("above the stable limit"));
  EXPECT_THAT(table, HasSubstr("time.dt"));
  EXPECT_THAT(table, HasSubstr("r003,1e-06,complete"));
  const auto stamp = fs::last_write_time(tmp / "out/r001/summary.json");
  // Again: the two finished runs are skipped, the failed one runs again.
  EXPECT_EQ(run("sweep " + file.string(), out), 3) << out;
  EXPECT_THAT(out, HasSubstr("2 already finished, 1 to run"));
  EXPECT_EQ(fs::last_write_time(tmp / "out/r001/summary.json"), stamp);
  // --table-only gathers without running.
  EXPECT_EQ(run("sweep --table-only " + file.string(), out), 0) << out;
  EXPECT_THAT(out, HasSubstr("sweep.csv"));
}

namespace {

// A sweep file tmp/FILE.toml (FILE: NAME by default) of stack_demo runs
// into tmp/NAME: [sweep.set] as given, the grid "contact.friction" =
// [FRICTIONS].
fs::path friction_sweep(const std::string& name, const std::string& frictions,
                        const std::string& set = "\"time.duration\" = 0.002\n",
                        bool analyze = false, const std::string& file = "") {
  return write((file.empty() ? name : file) + ".toml", R"([sweep]
name = ")" + name + R"("
scene = ")" + stack + R"("
dir = ")" + (tmp / name).string() + R"("
jobs = 2
analyze = )" + (analyze ? "true" : "false") +
                                                           R"(
[sweep.set]
"output.vtk" = false
)" + set + R"([sweep.grid]
"contact.friction" = [)" + frictions + "]\n");
}

} // namespace

TEST(Sweep, RerunWithOtherValuesRefusesToRelabelOldRuns) {
  fs::remove_all(tmp / "relabel");
  std::string out;
  ASSERT_EQ(run("sweep " + friction_sweep("relabel", "0.1, 0.2, 0.3").string(), out), 0) << out;
  const auto stamp = fs::last_write_time(tmp / "relabel/r001/summary.json");
  // The same sweep name over other values: refused before anything runs,
  // naming the run, its directory, the key with both values and the ways on.
  const auto other =
      friction_sweep("relabel", "0.4, 0.5, 0.6", "\"time.duration\" = 0.002\n", false, "other");
  EXPECT_EQ(run("sweep " + other.string(), out), 2) << out;
  EXPECT_THAT(out, HasSubstr(other.string() + ": run r001 (contact.friction = 0.4)"));
  EXPECT_THAT(out, HasSubstr((tmp / "relabel/r001").string() + " holds a run of another scene"));
  EXPECT_THAT(out, HasSubstr("contact.friction = 0.1 there, 0.4 in the sweep"));
  EXPECT_THAT(out, HasSubstr("so do 2 more run directories (r002, r003)"));
  EXPECT_THAT(out, HasSubstr("another sweep.name or sweep.dir"));
  EXPECT_THAT(out, HasSubstr("rubble sweep --overwrite"));
  EXPECT_THAT(out, Not(HasSubstr("skipped")));
  EXPECT_EQ(fs::last_write_time(tmp / "relabel/r001/summary.json"), stamp);
  // The first values again with another key fixed on the command line.
  const auto first = friction_sweep("relabel", "0.1, 0.2, 0.3");
  EXPECT_EQ(run("sweep --set time.duration=0.004 " + first.string(), out), 2) << out;
  EXPECT_THAT(out, HasSubstr("time.duration = 0.002 there, 0.004 in the sweep"));
  // The table does not label the old runs with the new values.
  EXPECT_EQ(run("sweep --table-only " + other.string(), out), 0) << out;
  const std::string table = read(tmp / "relabel/sweep.csv");
  EXPECT_THAT(table, HasSubstr("r001,0.4,other_scene,nan,"));
  EXPECT_THAT(table, HasSubstr("contact.friction = 0.1 there, 0.4 in the sweep"));
  EXPECT_THAT(table, Not(HasSubstr(",complete,")));
  // The sweep as it was still finds its runs finished.
  EXPECT_EQ(run("sweep " + first.string(), out), 0) << out;
  EXPECT_THAT(out, HasSubstr("0 complete, 3 skipped (finished before), 0 stopped, 0 failed"));
  EXPECT_THAT(read(tmp / "relabel/sweep.csv"), HasSubstr("r001,0.1,complete"));
}

// Needs `rubble run --overwrite`.
TEST(Sweep, OverwriteRerunsRunsOfAnotherSceneNeedsRunOverwrite) {
  fs::remove_all(tmp / "overwrite");
  std::string out;
  ASSERT_EQ(run("sweep " + friction_sweep("overwrite", "0.1, 0.2").string(), out), 0) << out;
  EXPECT_EQ(run("sweep --overwrite " + friction_sweep("overwrite", "0.4, 0.2").string(), out), 0)
      << out;
  EXPECT_THAT(out, HasSubstr("1 already finished, 1 to run (1 over a run of another scene)"));
  EXPECT_THAT(out, HasSubstr("1 complete, 1 skipped (finished before), 0 stopped, 0 failed"));
  EXPECT_THAT(read(tmp / "overwrite/r001/scene.toml"), HasSubstr("friction = 0.4"));
  const std::string table = read(tmp / "overwrite/sweep.csv");
  EXPECT_THAT(table, HasSubstr("r001,0.4,complete"));
  EXPECT_THAT(table, HasSubstr("r002,0.2,complete"));
}

TEST(Sweep, OverwriteStartsTheRunLogAfresh) {
  fs::remove_all(tmp / "log");
  std::string out;
  ASSERT_EQ(run("sweep " + friction_sweep("log", "0.1").string(), out), 0) << out;
  std::ofstream(tmp / "log/r001/log.txt", std::ios::app) << "the old run's log\n";
  run("sweep --overwrite " + friction_sweep("log", "0.4").string(), out);
  EXPECT_THAT(out, HasSubstr("r001: runs over the run of another scene"));
  EXPECT_THAT(read(tmp / "log/r001/log.txt"), Not(HasSubstr("the old run's log")));
}

TEST(Sweep, MisspelledKeyIsRefusedBeforeAnyRun) {
  fs::remove_all(tmp / "typo");
  std::string out;
  // In the grid: the sweep file, the run and the key are named.
  const auto grid = write("typo.toml", R"([sweep]
scene = ")" + stack + R"("
dir = ")" + (tmp / "typo").string() + R"("
analyze = false
[sweep.grid]
"contact.frictoin" = [0.1, 0.2]
)");
  EXPECT_EQ(run("sweep " + grid.string(), out), 2) << out;
  EXPECT_THAT(out, HasSubstr(grid.string() + ": run r001 (contact.frictoin = 0.1)"));
  EXPECT_THAT(out, HasSubstr("unknown key 'contact.frictoin'"));
  EXPECT_THAT(out, HasSubstr("2 of the 2 runs are not valid scenes"));
  EXPECT_THAT(out, HasSubstr("no run was started"));
  EXPECT_FALSE(fs::exists(tmp / "typo/r001"));
  // In [sweep.set], and in --set.
  const auto set = friction_sweep("typo", "0.1, 0.2", "\"time.duraton\" = 0.002\n");
  EXPECT_EQ(run("sweep " + set.string(), out), 2) << out;
  EXPECT_THAT(out, HasSubstr(set.string() + ": run r001"));
  EXPECT_THAT(out, HasSubstr("unknown key 'time.duraton'"));
  EXPECT_EQ(run("sweep --set outptu.vtk=false " + friction_sweep("typo", "0.1").string(), out), 2)
      << out;
  EXPECT_THAT(out, HasSubstr("outptu"));
  // A value out of range at one grid point only; --table-only checks too.
  const auto range = friction_sweep("typo", "0.1, -1.0");
  EXPECT_EQ(run("sweep " + range.string(), out), 2) << out;
  EXPECT_THAT(out, HasSubstr(range.string() + ": run r002 (contact.friction = -1.0)"));
  EXPECT_THAT(out, HasSubstr("contact.friction"));
  EXPECT_EQ(run("sweep --table-only " + range.string(), out), 2) << out;
  EXPECT_FALSE(fs::exists(tmp / "typo/r001"));
}

TEST(Sweep, FailedAnalysisIsReportedAndRetried) {
  fs::remove_all(tmp / "analysis");
  std::string out;
  // stack_demo has no indentor: its analysis fails.
  const auto file = friction_sweep("analysis", "0.3", "\"time.duration\" = 0.002\n", true);
  EXPECT_EQ(run("sweep " + file.string(), out), 3) << out;
  EXPECT_THAT(out, HasSubstr("r001: analysis failed: "));
  EXPECT_THAT(out, HasSubstr("0 complete, 0 skipped (finished before), 0 stopped, 1 failed"));
  std::string table = read(tmp / "analysis/sweep.csv");
  EXPECT_THAT(table, HasSubstr("r001,0.3,analysis_failed,"));
  EXPECT_THAT(table, HasSubstr("\"analysis: "));
  EXPECT_THAT(table, HasSubstr("no indentor"));
  // The analysis can succeed now (here: the run's record is replaced by a
  // punch-through record): the next sweep analyses the run and does not run
  // it again.
  const auto dir = tmp / "analysis/r001";
  std::ofstream(dir / "summary.json") << R"({"status": "complete", "wall_time [s]": 1.5,
  "indentor": {"width [m]": 1.0, "rubble_thickness [m]": 1.0}})";
  std::string history = "t [s],phase [-],y_I [m],F_I [N/m]\n";
  for (int k = 0; k <= 20; ++k)
    history += std::to_string(0.1 * k) + ",1," + std::to_string(0.01 * k) + "," +
               std::to_string(k <= 10 ? 100.0 * k : 200.0) + "\n";
  std::ofstream(dir / "history.csv") << history;
  EXPECT_EQ(run("sweep " + file.string(), out), 0) << out;
  EXPECT_THAT(out, HasSubstr("0 already finished, 1 to analyse again, 0 to run"));
  EXPECT_THAT(out, HasSubstr("r001: analysed (the run finished before)"));
  EXPECT_THAT(out, HasSubstr("1 complete, 0 skipped (finished before), 0 stopped, 0 failed"));
  EXPECT_EQ(read(dir / "history.csv"), history);
  EXPECT_FALSE(fs::exists(dir / "analysis_error.txt"));
  table = read(tmp / "analysis/sweep.csv");
  EXPECT_THAT(table, HasSubstr("r001,0.3,complete,1000,"));
  // Finished now.
  EXPECT_EQ(run("sweep " + file.string(), out), 0) << out;
  EXPECT_THAT(out, HasSubstr("1 already finished, 0 to run"));
}

namespace {

// Starts `rubble ARGS...` with its output in `log`; returns its process id.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all = {RUBBLE_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

// Data rows of a run's history.csv so far.
std::size_t history_rows(const fs::path& dir) {
  const std::string h = read(dir / "history.csv");
  std::size_t rows = 0;
  std::istringstream in(h);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#') ++rows;
  return rows > 0 ? rows - 1 : 0;
}

} // namespace

TEST(Sweep, StoppedSweepStopsItsRunsAndResumesThem) {
  fs::remove_all(tmp / "stop");
  // Two runs of about three seconds each (release build), both running at
  // once; they are stopped after their third record (t = 0.004 s).
  const auto file = friction_sweep("stop", "0.1, 0.2", "\"time.duration\" = 0.06\n");
  const auto log = tmp / "stop_log.txt";
  const pid_t sweep = spawn({"sweep", file.string()}, log);
  ASSERT_GT(sweep, 0);
  // Once both runs are stepping, SIGTERM to the sweep alone (as a batch
  // system sends it): the sweep passes it on and waits for its runs.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while ((history_rows(tmp / "stop/r001") < 3 || history_rows(tmp / "stop/r002") < 3) &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_EQ(::kill(sweep, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(sweep, &status, 0), sweep);
  const std::string out = read(log);
  ASSERT_TRUE(WIFEXITED(status)) << out;
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM) << out;
  EXPECT_THAT(out, HasSubstr("sweep: SIGTERM: stopping 2 running runs"));
  EXPECT_THAT(out, HasSubstr("0 complete, 0 skipped (finished before), 2 stopped, 0 failed"));
  for (const char* r : {"r001", "r002"}) {
    EXPECT_THAT(read(tmp / "stop" / r / "summary.json"), HasSubstr("\"stopped\"")) << r;
    EXPECT_TRUE(fs::exists(tmp / "stop" / r / "checkpoint.h5")) << r;
  }
  const std::string table = read(tmp / "stop/sweep.csv");
  EXPECT_THAT(table, HasSubstr("r001,0.1,stopped"));
  EXPECT_THAT(table, HasSubstr("r002,0.2,stopped"));
  // The next sweep resumes both from their checkpoints.
  std::string again;
  EXPECT_EQ(run("sweep " + file.string(), again), 0) << again;
  EXPECT_THAT(again, HasSubstr("2 to run (2 resumed from a checkpoint)"));
  EXPECT_THAT(again, HasSubstr("2 complete, 0 skipped (finished before), 0 stopped, 0 failed"));
  EXPECT_THAT(read(tmp / "stop/sweep.csv"), HasSubstr("r001,0.1,complete"));
}
