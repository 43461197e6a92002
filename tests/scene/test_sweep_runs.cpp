// The sweep runner through the `rubble` binary, on short runs of the
// four-block stack: parallel runs, a failing run reported in the table
// without stopping the others, resumption that skips finished runs, run
// directories holding another scene refused (or rerun with --overwrite),
// bad scenes refused before any run, failed analyses reported and retried,
// and a stopped sweep stopping and resuming its runs. The sweep files
// alone are tests/unit/test_sweep.cpp.
#include "rubble/io/json.h"
#include "tests/support/support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using namespace rubble;
using test::read_text;
using test::run_cli;
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

namespace {

const std::string stack = std::string(RUBBLE_SOURCE_DIR) + "/tests/data/stack_demo.toml";

} // namespace

// The sweep files and runs of a test in a directory of its own.
class Sweep : public ::testing::Test {
protected:
  fs::path write(const std::string& name, const std::string& text) const {
    return test::write_text(tmp / name, text);
  }

  // A sweep file tmp/FILE.toml (FILE: NAME by default) of stack_demo runs
  // into tmp/NAME: [sweep.set] as given, the grid "contact.friction" =
  // [FRICTIONS].
  fs::path friction_sweep(const std::string& name, const std::string& frictions,
                          const std::string& set = "\"time.duration\" = 0.002\n",
                          bool analyze = false, const std::string& file = "") const {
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

  const test::TempDir tmp;
};

TEST_F(Sweep, FailingRunIsReportedAndFinishedRunsAreSkipped) {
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
  test::CliResult r;
  // One run fails (its time step is above the stable limit, which only the
  // run finds): the sweep finishes the others and exits with 3.
  r = run_cli("sweep " + file.string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_THAT(r.out, HasSubstr("3 to run"));
  EXPECT_THAT(r.out, HasSubstr("r002: failed (exit code 2)"));
  EXPECT_THAT(r.out, HasSubstr("2 complete, 0 skipped (finished before), 0 stopped, 1 failed"));
  const std::string table = read_text(tmp / "out/sweep.csv");
  // A comment line, the header and one row per run.
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 5);
  EXPECT_THAT(table, HasSubstr("r001,0.0,complete"));
  EXPECT_THAT(table, HasSubstr("r002,0.001,failed"));
  EXPECT_THAT(table, HasSubstr("above the stable limit"));
  EXPECT_THAT(table, HasSubstr("time.dt"));
  EXPECT_THAT(table, HasSubstr("r003,1e-06,complete"));
  const auto stamp = fs::last_write_time(tmp / "out/r001/summary.json");
  // Again: the two finished runs are skipped, the failed one runs again.
  r = run_cli("sweep " + file.string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_THAT(r.out, HasSubstr("2 already finished, 1 to run"));
  EXPECT_EQ(fs::last_write_time(tmp / "out/r001/summary.json"), stamp);
  // --table-only gathers without running.
  r = run_cli("sweep --table-only " + file.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("sweep.csv"));
}

TEST_F(Sweep, RerunWithOtherValuesRefusesToRelabelOldRuns) {
  test::CliResult r;
  r = run_cli("sweep " + friction_sweep("relabel", "0.1, 0.2, 0.3").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto stamp = fs::last_write_time(tmp / "relabel/r001/summary.json");
  // The same sweep name over other values: refused before anything runs,
  // naming the run, its directory, the key with both values and the ways on.
  const auto other =
      friction_sweep("relabel", "0.4, 0.5, 0.6", "\"time.duration\" = 0.002\n", false, "other");
  r = run_cli("sweep " + other.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr(other.string() + ": run r001 (contact.friction = 0.4)"));
  EXPECT_THAT(r.out, HasSubstr((tmp / "relabel/r001").string() + " holds a run of another scene"));
  EXPECT_THAT(r.out, HasSubstr("contact.friction = 0.1 there, 0.4 in the sweep"));
  EXPECT_THAT(r.out, HasSubstr("so do 2 more run directories (r002, r003)"));
  EXPECT_THAT(r.out, HasSubstr("another sweep.name or sweep.dir"));
  EXPECT_THAT(r.out, HasSubstr("rubble sweep --overwrite"));
  EXPECT_THAT(r.out, Not(HasSubstr("skipped")));
  EXPECT_EQ(fs::last_write_time(tmp / "relabel/r001/summary.json"), stamp);
  // The first values again with another key fixed on the command line.
  const auto first = friction_sweep("relabel", "0.1, 0.2, 0.3");
  r = run_cli("sweep --set time.duration=0.004 " + first.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("time.duration = 0.002 there, 0.004 in the sweep"));
  // The table does not label the old runs with the new values.
  r = run_cli("sweep --table-only " + other.string());
  EXPECT_EQ(r.code, 0) << r.out;
  const std::string table = read_text(tmp / "relabel/sweep.csv");
  EXPECT_THAT(table, HasSubstr("r001,0.4,other_scene,nan,"));
  EXPECT_THAT(table, HasSubstr("contact.friction = 0.1 there, 0.4 in the sweep"));
  EXPECT_THAT(table, Not(HasSubstr(",complete,")));
  // The sweep as it was still finds its runs finished.
  r = run_cli("sweep " + first.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("0 complete, 3 skipped (finished before), 0 stopped, 0 failed"));
  EXPECT_THAT(read_text(tmp / "relabel/sweep.csv"), HasSubstr("r001,0.1,complete"));
}

// Needs `rubble run --overwrite`.
TEST_F(Sweep, OverwriteRerunsRunsOfAnotherSceneNeedsRunOverwrite) {
  test::CliResult r;
  r = run_cli("sweep " + friction_sweep("overwrite", "0.1, 0.2").string());
  ASSERT_EQ(r.code, 0) << r.out;
  r = run_cli("sweep --overwrite " + friction_sweep("overwrite", "0.4, 0.2").string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("1 already finished, 1 to run (1 over a run of another scene)"));
  EXPECT_THAT(r.out, HasSubstr("1 complete, 1 skipped (finished before), 0 stopped, 0 failed"));
  EXPECT_THAT(read_text(tmp / "overwrite/r001/scene.toml"), HasSubstr("friction = 0.4"));
  const std::string table = read_text(tmp / "overwrite/sweep.csv");
  EXPECT_THAT(table, HasSubstr("r001,0.4,complete"));
  EXPECT_THAT(table, HasSubstr("r002,0.2,complete"));
}

TEST_F(Sweep, OverwriteStartsTheRunLogAfresh) {
  test::CliResult r;
  r = run_cli("sweep " + friction_sweep("log", "0.1").string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ofstream(tmp / "log/r001/log.txt", std::ios::app) << "the old run's log\n";
  r = run_cli("sweep --overwrite " + friction_sweep("log", "0.4").string());
  EXPECT_THAT(r.out, HasSubstr("r001: runs over the run of another scene"));
  EXPECT_THAT(read_text(tmp / "log/r001/log.txt"), Not(HasSubstr("the old run's log")));
}

TEST_F(Sweep, MisspelledKeyIsRefusedBeforeAnyRun) {
  test::CliResult r;
  // In the grid: the sweep file, the run and the key are named.
  const auto grid = write("typo.toml", R"([sweep]
scene = ")" + stack + R"("
dir = ")" + (tmp / "typo").string() + R"("
analyze = false
[sweep.grid]
"contact.frictoin" = [0.1, 0.2]
)");
  r = run_cli("sweep " + grid.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr(grid.string() + ": run r001 (contact.frictoin = 0.1)"));
  EXPECT_THAT(r.out, HasSubstr("unknown key 'contact.frictoin'"));
  EXPECT_THAT(r.out, HasSubstr("2 of the 2 runs are not valid scenes"));
  EXPECT_THAT(r.out, HasSubstr("no run was started"));
  EXPECT_FALSE(fs::exists(tmp / "typo/r001"));
  // In [sweep.set], and in --set.
  const auto set = friction_sweep("typo", "0.1, 0.2", "\"time.duraton\" = 0.002\n");
  r = run_cli("sweep " + set.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr(set.string() + ": run r001"));
  EXPECT_THAT(r.out, HasSubstr("unknown key 'time.duraton'"));
  r = run_cli("sweep --set outptu.vtk=false " + friction_sweep("typo", "0.1").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("outptu"));
  // A value out of range at one grid point only; --table-only checks too.
  const auto range = friction_sweep("typo", "0.1, -1.0");
  r = run_cli("sweep " + range.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr(range.string() + ": run r002 (contact.friction = -1.0)"));
  EXPECT_THAT(r.out, HasSubstr("contact.friction"));
  r = run_cli("sweep --table-only " + range.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(fs::exists(tmp / "typo/r001"));
}

TEST_F(Sweep, FailedAnalysisIsReportedAndRetried) {
  test::CliResult r;
  // stack_demo has no indentor: its analysis fails.
  const auto file = friction_sweep("analysis", "0.3", "\"time.duration\" = 0.002\n", true);
  r = run_cli("sweep " + file.string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_THAT(r.out, HasSubstr("r001: analysis failed: "));
  EXPECT_THAT(r.out, HasSubstr("0 complete, 0 skipped (finished before), 0 stopped, 1 failed"));
  std::string table = read_text(tmp / "analysis/sweep.csv");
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
  r = run_cli("sweep " + file.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("0 already finished, 1 to analyse again, 0 to run"));
  EXPECT_THAT(r.out, HasSubstr("r001: analysed (the run finished before)"));
  EXPECT_THAT(r.out, HasSubstr("1 complete, 0 skipped (finished before), 0 stopped, 0 failed"));
  EXPECT_EQ(read_text(dir / "history.csv"), history);
  EXPECT_FALSE(fs::exists(dir / "analysis_error.txt"));
  table = read_text(tmp / "analysis/sweep.csv");
  EXPECT_THAT(table, HasSubstr("r001,0.3,complete,1000,"));
  // Finished now.
  r = run_cli("sweep " + file.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("1 already finished, 0 to run"));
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
  const std::string h = read_text(dir / "history.csv");
  std::size_t rows = 0;
  std::istringstream in(h);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#') ++rows;
  return rows > 0 ? rows - 1 : 0;
}

} // namespace

TEST_F(Sweep, StoppedSweepStopsItsRunsAndResumesThem) {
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
  const std::string out = read_text(log);
  ASSERT_TRUE(WIFEXITED(status)) << out;
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM) << out;
  EXPECT_THAT(out, HasSubstr("sweep: SIGTERM: stopping 2 running runs"));
  EXPECT_THAT(out, HasSubstr("0 complete, 0 skipped (finished before), 2 stopped, 0 failed"));
  for (const char* r : {"r001", "r002"}) {
    EXPECT_THAT(read_text(tmp / "stop" / r / "summary.json"), HasSubstr("\"stopped\"")) << r;
    EXPECT_TRUE(fs::exists(tmp / "stop" / r / "checkpoint.h5")) << r;
  }
  const std::string table = read_text(tmp / "stop/sweep.csv");
  EXPECT_THAT(table, HasSubstr("r001,0.1,stopped"));
  EXPECT_THAT(table, HasSubstr("r002,0.2,stopped"));
  // The next sweep resumes both from their checkpoints.
  const auto again = run_cli("sweep " + file.string());
  EXPECT_EQ(again.code, 0) << again.out;
  EXPECT_THAT(again.out, HasSubstr("2 to run (2 resumed from a checkpoint)"));
  EXPECT_THAT(again.out, HasSubstr("2 complete, 0 skipped (finished before), 0 stopped, 0 failed"));
  EXPECT_THAT(read_text(tmp / "stop/sweep.csv"), HasSubstr("r001,0.1,complete"));
}

// Every run records the commit of the binary that wrote it; a sweep that
// would add runs of this binary to runs of another refuses before it starts
// any, and its table names each run's commit.
TEST_F(Sweep, RunsOfAnotherBinaryAreNotMixed) {
  const auto file = friction_sweep("mix", "0.1, 0.2");
  test::CliResult r = run_cli("sweep " + file.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string commit = io::read_json(tmp / "mix/r001/summary.json")["rubble_commit"];
  EXPECT_FALSE(commit.empty());
  EXPECT_EQ(io::read_json(tmp / "mix/r001/manifest.json")["rubble_commit"], commit);
  EXPECT_THAT(read_text(tmp / "mix/sweep.csv"), HasSubstr("," + commit + ","));
  // r001 as if another binary had written it, r002 to be run again.
  const auto summary = tmp / "mix/r001/summary.json";
  io::Json j = io::read_json(summary);
  j["rubble_commit"] = "0123456789ab";
  io::write_json(summary, j);
  fs::remove_all(tmp / "mix/r002");
  r = run_cli("sweep " + file.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("written by rubble commit 0123456789ab"));
  EXPECT_THAT(r.out, HasSubstr("does not mix binaries"));
  EXPECT_FALSE(fs::exists(tmp / "mix/r002")) << "no run was started";
  // Gathering the table mixes nothing: each row names its binary.
  r = run_cli("sweep --table-only " + file.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(read_text(tmp / "mix/sweep.csv"), HasSubstr(",0123456789ab,"));
  // A key newer than r001's binary is absent from its scene.toml: no
  // difference where the sweep leaves it at its default (contact.v_reg), a
  // difference where the sweep sets it (output.vtk, in sweep.set).
  const auto scene_file = tmp / "mix/r001/scene.toml";
  const std::string original = read_text(scene_file);
  auto without = [&](const char* table, const char* key) {
    toml::table t = toml::parse(original);
    ASSERT_TRUE(t[table].as_table() && t[table].as_table()->erase(key)) << table << "." << key;
    std::ofstream(scene_file) << t << "\n";
  };
  without("contact", "v_reg");
  r = run_cli("sweep --table-only " + file.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(read_text(tmp / "mix/sweep.csv"), HasSubstr("r001,0.1,complete,"));
  without("output", "vtk");
  r = run_cli("sweep --table-only " + file.string());
  EXPECT_THAT(read_text(tmp / "mix/sweep.csv"), HasSubstr("r001,0.1,other_scene,"));
  EXPECT_THAT(read_text(tmp / "mix/sweep.csv"), HasSubstr("output.vtk = (absent) there"));
}
