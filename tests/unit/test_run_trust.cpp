// Runs a user can trust: run directories held by one run at a time, a new
// run that refuses another run's outputs (or replaces exactly them with
// --overwrite), resumes that check the checkpoint's run and scene, a
// complete run that is extended rather than rewritten, stops that end
// with the stopping signal or exit code 4, and analyses that refuse mixed
// histories and say when a run is incomplete. On the four-block stack
// (tests/data/stack_demo.toml), a few hundred steps a run.
#include "rubble/analysis/punch.h"
#include "rubble/common/error.h"
#include "rubble/io/checkpoint.h"
#include "rubble/io/history.h"
#include "rubble/io/json.h"
#include "rubble/io/run_dir.h"
#include "rubble/scene/Scene.h"
#include "rubble/solve/run.h"
#include "tests/support/support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

using namespace rubble;
using test::read_text;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

namespace {

const fs::path stack = fs::path(RUBBLE_SOURCE_DIR) / "tests/data/stack_demo.toml";

// The stack for 0.004 s; `sets` come after, and win.
scene::Scene stack_scene(const fs::path& dir, const std::vector<std::string>& sets = {}) {
  std::vector<std::string> all = {"output.dir=\"" + dir.string() + "\"",
                                  "output.history_interval=0.0005", "output.interval=0.001",
                                  "time.duration=0.004"};
  all.insert(all.end(), sets.begin(), sets.end());
  return scene::load_scene(stack, all);
}

solve::RunResult run(const scene::Scene& s, const fs::path& resume = {}, bool overwrite = false,
                     std::int64_t stop_at = -1) {
  solve::RunOptions o;
  o.quiet = true;
  o.resume = resume;
  o.overwrite = overwrite;
  o.stop_at_step = stop_at;
  std::ostringstream log;
  return solve::run_scene(s, o, log);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string status_of(const fs::path& dir) {
  const auto j = io::read_json(dir / "summary.json");
  return j.value("status", "(no status)");
}

} // namespace

TEST(RunTrust, ASecondRunIntoALockedDirectoryIsRefused) {
  const test::TempDir tmp;
  const auto dir = tmp / "locked";
  std::ostringstream log;
  {
    const io::RunDirectory held(dir, io::RunDirMode::fresh, log);
    const auto e = error_of([&] { run(stack_scene(dir)); });
    EXPECT_THAT(e, HasSubstr("in use by another run"));
    EXPECT_THAT(e, HasSubstr("pid " + std::to_string(::getpid())));
    EXPECT_TRUE(io::run_directory_in_use(dir));
    EXPECT_FALSE(fs::exists(dir / "history.csv")) << "the refused run wrote into the directory";
  }
  EXPECT_FALSE(io::run_directory_in_use(dir));
  // A lock left by a killed run (its note still there, nobody holding it)
  // is taken over.
  std::ofstream(dir / ".lock") << "pid 999999 on host elsewhere, started then";
  {
    std::ostringstream takeover;
    const io::RunDirectory taken(dir, io::RunDirMode::fresh, takeover);
    EXPECT_THAT(takeover.str(), HasSubstr("taking over"));
    EXPECT_THAT(takeover.str(), HasSubstr("pid 999999"));
  }
  EXPECT_NO_THROW(run(stack_scene(dir)));
  EXPECT_EQ(status_of(dir), "complete");
}

TEST(RunTrust, TwoProcessesIntoOneDirectoryOneIsRefused) {
  const test::TempDir tmp;
  const auto dir = tmp / "two_processes";
  const std::string cmd = std::string(RUBBLE_BINARY) + " run " + stack.string() + " -q --out " +
                          dir.string() + " --set time.duration=0.02 --set output.vtk=false";
  // Both at once: one runs, the other is refused with exit code 2 and
  // writes nothing into the first's history.
  const pid_t a = ::fork();
  if (a == 0) {
    ::execl("/bin/sh", "sh", "-c", (cmd + " > " + (tmp / "a.txt").string() + " 2>&1").c_str(),
            nullptr);
    ::_exit(127);
  }
  for (int i = 0; i < 200 && !io::run_directory_in_use(dir); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(io::run_directory_in_use(dir));
  const auto b = test::run_shell(cmd);
  int sa = 0;
  ::waitpid(a, &sa, 0);
  EXPECT_EQ(WEXITSTATUS(sa), 0) << read_text(tmp / "a.txt");
  EXPECT_EQ(b.code, 2) << b.out;
  EXPECT_THAT(b.out, HasSubstr("in use by another run"));
  const auto h = io::read_history_h5(dir / "history.h5");
  for (std::size_t r = 1; r < h.num_rows(); ++r)
    ASSERT_GT(h.values[r * h.columns.size()], h.values[(r - 1) * h.columns.size()]) << r;
}

TEST(RunTrust, ANewRunRefusesADirectoryHoldingARunAndOverwriteRemovesOnlyItsOutputs) {
  const test::TempDir tmp;
  const auto dir = tmp / "overwrite";
  run(stack_scene(dir));
  const std::string old_summary = read_text(dir / "summary.json");
  // Refused before anything is written: summary and scene stay the old run's.
  const auto e = error_of([&] { run(stack_scene(dir, {"contact.friction=0.5"})); });
  EXPECT_THAT(e, HasSubstr("holds the outputs of an earlier run"));
  EXPECT_THAT(e, HasSubstr("--overwrite"));
  EXPECT_EQ(read_text(dir / "summary.json"), old_summary);
  EXPECT_THAT(read_text(dir / "scene.toml"), Not(HasSubstr("friction = 0.5")));
  // --overwrite removes the files the manifest lists, and nothing else.
  std::ofstream(dir / "notes.txt") << "mine";
  std::ofstream(dir / "vtk" / "mine.vtu") << "mine";
  std::ofstream(dir / "vtk" / "state_999999.vtu") << "a frame of the old run";
  const auto old_id = io::read_json(dir / "manifest.json").at("run_id").get<std::string>();
  run(stack_scene(dir, {"contact.friction=0.5", "output.interval=0.002"}), {}, true);
  EXPECT_EQ(read_text(dir / "notes.txt"), "mine");
  EXPECT_EQ(read_text(dir / "vtk" / "mine.vtu"), "mine");
  EXPECT_FALSE(fs::exists(dir / "vtk" / "state_999999.vtu"));
  EXPECT_THAT(read_text(dir / "scene.toml"), HasSubstr("friction = 0.5"));
  EXPECT_NE(io::read_json(dir / "manifest.json").at("run_id").get<std::string>(), old_id);
  EXPECT_EQ(status_of(dir), "complete");
}

TEST(RunTrust, ResumeChecksTheRunAndTheScene) {
  const test::TempDir tmp;
  const auto a = tmp / "resume_a", b = tmp / "resume_b";
  ASSERT_TRUE(run(stack_scene(a), {}, false, 100).stopped);
  EXPECT_EQ(status_of(a), "stopped");
  run(stack_scene(b));
  const std::string b_history = read_text(b / "history.csv");
  // Into another run's directory: refused, nothing spliced.
  auto e = error_of([&] { run(stack_scene(b), a / "checkpoint.h5"); });
  EXPECT_THAT(e, HasSubstr("the checkpoint is of run"));
  EXPECT_EQ(read_text(b / "history.csv"), b_history);
  // Into a directory holding no run.
  e = error_of([&] { run(stack_scene(tmp / "resume_empty"), a / "checkpoint.h5"); });
  EXPECT_THAT(e, HasSubstr("holds no run to resume"));
  // Another scene: refused naming the key and both values.
  e = error_of([&] { run(stack_scene(a, {"contact.friction=0.5"}), a / "checkpoint.h5"); });
  EXPECT_THAT(e, HasSubstr("key 'contact.friction' = 0.5"));
  EXPECT_THAT(e, HasSubstr("(0.29999999999999999)"));
  // The durations and outputs may change; the change is logged.
  const auto r = run(stack_scene(a, {"output.interval=0.002"}), a / "checkpoint.h5");
  EXPECT_FALSE(r.stopped);
  const auto summary = io::read_json(a / "summary.json");
  ASSERT_TRUE(summary.contains("resumes"));
  const auto& ev = summary.at("resumes").at(0);
  EXPECT_EQ(ev.at("step").get<std::int64_t>(), 100);
  EXPECT_TRUE(ev.at("changed").contains("output.interval"));
}

TEST(RunTrust, ACompleteRunIsExtendedNotRewritten) {
  const test::TempDir tmp;
  const auto dir = tmp / "extend", whole = tmp / "extend_whole";
  run(stack_scene(dir));
  const std::string csv = read_text(dir / "history.csv"), pvd = read_text(dir / "rubble.pvd");
  const auto e = error_of([&] { run(stack_scene(dir), dir / "checkpoint.h5"); });
  EXPECT_THAT(e, HasSubstr("the run is complete"));
  EXPECT_THAT(e, HasSubstr("--set time.duration="));
  EXPECT_EQ(read_text(dir / "history.csv"), csv) << "a refused resume rewrote the history";
  EXPECT_EQ(read_text(dir / "rubble.pvd"), pvd);
  // Extended, it is the longer run: its end-of-run row and frame are
  // dropped, the rest continues bit for bit.
  run(stack_scene(dir, {"time.duration=0.006"}), dir / "checkpoint.h5");
  run(stack_scene(whole, {"time.duration=0.006"}));
  EXPECT_EQ(read_text(dir / "history.csv"), read_text(whole / "history.csv"));
  EXPECT_EQ(read_text(dir / "rubble.pvd"), read_text(whole / "rubble.pvd"));
}

TEST(RunTrust, TheFailedStateIsNotResumedAndOldCheckpointsAreRefused) {
  const test::TempDir tmp;
  const auto dir = tmp / "old_checkpoint";
  ASSERT_TRUE(run(stack_scene(dir), {}, false, 50).stopped);
  auto c = io::read_checkpoint(dir / "checkpoint.h5");
  c.strings["status"] = "failed";
  io::write_checkpoint(dir / "failed.h5", c);
  EXPECT_THAT(error_of([&] { run(stack_scene(dir), dir / "failed.h5"); }),
              HasSubstr("cannot be resumed"));
  c.strings.erase("run_id");
  io::write_checkpoint(dir / "old.h5", c);
  EXPECT_THAT(error_of([&] { run(stack_scene(dir), dir / "old.h5"); }), HasSubstr("no 'run_id'"));
  // A checkpoint of another layout (no format attribute: older rubble;
  // another version number) is refused naming both formats, and one that
  // lacks a dataset names it.
  auto current = io::read_checkpoint(dir / "checkpoint.h5");
  EXPECT_EQ(current.format, 2);
  auto unversioned = current;
  unversioned.format = 0;
  io::write_checkpoint(dir / "unversioned.h5", unversioned);
  EXPECT_THAT(error_of([&] { run(stack_scene(dir), dir / "unversioned.h5"); }),
              AllOf(HasSubstr("unversioned.h5: checkpoint format without a version"),
                    HasSubstr("reads format 2")));
  auto future = current;
  future.format = 3;
  io::write_checkpoint(dir / "future.h5", future);
  EXPECT_THAT(error_of([&] { run(stack_scene(dir), dir / "future.h5"); }),
              HasSubstr("checkpoint format 3; this rubble reads format 2"));
  auto partial = current;
  partial.reals.erase("energy_kinetic");
  io::write_checkpoint(dir / "partial.h5", partial);
  EXPECT_THAT(error_of([&] { run(stack_scene(dir), dir / "partial.h5"); }),
              HasSubstr("partial.h5: the checkpoint has no dataset 'reals/energy_kinetic'"));
}

TEST(RunTrust, ATestShorterThanHalfAStepIsRefused) {
  // A run that would do no step of its test must not say "complete": with
  // time.dt given, the scene refuses it; with the step from the stable
  // limit, the run does, before anything is written.
  const test::TempDir tmp;
  const auto dir = tmp / "no_step";
  auto e = error_of([&] {
    run(stack_scene(dir, {"time.dt=1e-5", "time.duration=4e-6", "time.allow_unstable=true"}));
  });
  EXPECT_THAT(e, HasSubstr("key 'time.duration' = 4e-06 s is shorter than one step"));
  e = error_of([&] { run(stack_scene(dir, {"time.duration=1e-9"})); });
  EXPECT_THAT(e, HasSubstr("key 'time.duration' = 1e-09 s is shorter than half the time step"));
  EXPECT_THAT(e, HasSubstr("no step"));
  EXPECT_FALSE(fs::exists(dir / "summary.json")) << "a refused run wrote a summary";
}

TEST(RunTrust, StaleTemporariesOfAKilledRunAreRemoved) {
  const test::TempDir tmp;
  const auto dir = tmp / "stale";
  ASSERT_TRUE(run(stack_scene(dir), {}, false, 50).stopped);
  std::ofstream(dir / "vtk" / ".state_000003.vtu.7-123456.tmp") << "half a frame";
  std::ofstream(dir / ".checkpoint.h5.2-99.tmp") << "half a checkpoint";
  run(stack_scene(dir), dir / "checkpoint.h5");
  EXPECT_FALSE(fs::exists(dir / "vtk" / ".state_000003.vtu.7-123456.tmp"));
  EXPECT_FALSE(fs::exists(dir / ".checkpoint.h5.2-99.tmp"));
}

namespace {

// Starts the binary on a long run, waits until it has recorded, and sends
// `sig`; returns the wait status.
int stop_cli(const fs::path& dir, int sig, const std::string& extra = "") {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string cmd = std::string(RUBBLE_BINARY) + " run " + stack.string() + " --out " +
                            dir.string() + " --set time.duration=10 " + extra + " > " +
                            (dir.string() + ".log") + " 2>&1";
    ::execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), nullptr);
    ::_exit(127);
  }
  for (int i = 0; i < 500; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::ifstream in(dir / "history.csv");
    std::string line;
    int lines = 0;
    while (std::getline(in, line)) ++lines;
    if (lines > 3) break;
  }
  if (sig != 0) ::kill(pid, sig);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

} // namespace

TEST(RunTrust, StopsEndWithTheirSignalAndResume) {
  const test::TempDir tmp;
  for (const int sig : {SIGINT, SIGTERM}) {
    const auto dir = tmp / (sig == SIGINT ? "sigint" : "sigterm");
    const int status = stop_cli(dir, sig);
    ASSERT_TRUE(WIFSIGNALED(status)) << read_text(dir.string() + ".log");
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_EQ(status_of(dir), "stopped");
    EXPECT_EQ(io::read_json(dir / "summary.json").value("stop_reason", ""),
              sig == SIGINT ? "SIGINT" : "SIGTERM");
    EXPECT_THAT(read_text(dir.string() + ".log"), HasSubstr("--resume"));
    EXPECT_TRUE(fs::exists(dir / "checkpoint.h5"));
    // Resumed (a test shortened to end soon after the stop), it completes
    // with exit code 0.
    const double t = io::read_json(dir / "summary.json").at("t_end [s]").get<double>();
    const auto resumed =
        test::run_cli("run " + stack.string() + " -q --resume " + (dir / "checkpoint.h5").string() +
                      " --set time.duration=" + std::to_string(t + 0.002));
    EXPECT_EQ(resumed.code, 0) << resumed.out;
    EXPECT_EQ(status_of(dir), "complete");
  }
}

TEST(RunTrust, MaxWallTimeStopsWithExitCodeFour) {
  const test::TempDir tmp;
  const auto dir = tmp / "wall";
  const int status = stop_cli(dir, 0, "--max-wall-time 0.0002"); // 0.72 s
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 4) << read_text(dir.string() + ".log");
  EXPECT_EQ(status_of(dir), "stopped");
  EXPECT_EQ(io::read_json(dir / "summary.json").value("stop_reason", ""), "max_wall_time");
}

TEST(RunTrust, AnalyzeRefusesAHistoryWhoseTimeGoesBackAndWarnsOfAnIncompleteRun) {
  const test::TempDir tmp;
  const auto dir = tmp / "analyze";
  fs::create_directories(dir);
  // A punch-through record as a killed run leaves it: summary "running".
  std::ofstream(dir / "summary.json")
      << R"({"status": "running", "indentor": {"rubble_thickness [m]": 1, "width [m]": 1,
      "rubble_density [kg/m^3]": 920, "water_density [kg/m^3]": 1010, "gravity [m/s^2]": 9.81}})";
  std::ostringstream csv;
  csv << "t [s],phase [-],y_I [m],F_I [N/m]\n";
  for (int k = 0; k <= 40; ++k)
    csv << 0.01 * k << ",1," << 0.001 * k << "," << 1000.0 * (k < 20 ? k : 40 - k) << "\n";
  std::ofstream(dir / "history.csv") << csv.str();
  std::ostringstream log;
  const auto a = analysis::analyze_run(dir, false, log);
  EXPECT_EQ(a.run_status, "running");
  EXPECT_THAT(log.str(), HasSubstr("not complete"));
  EXPECT_THAT(log.str(), HasSubstr("killed"));
  EXPECT_THAT(read_text(dir / "analysis.json"), HasSubstr("\"run_status\": \"running\""));
  // Two runs' rows interleaved: the time goes back.
  std::ofstream(dir / "history.csv", std::ios::app) << "0.2,1,0.02,500\n";
  EXPECT_THAT(error_of([&] { analysis::analyze_run(dir, false, log); }),
              HasSubstr("the time goes backwards at record 42"));
}

TEST(RunTrust, ARefusedRerunWithOverwriteLeavesTheOldRunAsItWas) {
  // Overwrite or not, a scene that fails its checks (here a time step above
  // the stable limit) touches nothing in the run directory.
  const test::TempDir tmp;
  const auto dir = tmp / "refused_overwrite";
  run(stack_scene(dir));
  const std::string summary = read_text(dir / "summary.json"),
                    scene = read_text(dir / "scene.toml"), history = read_text(dir / "history.csv");
  EXPECT_THAT(error_of([&] { run(stack_scene(dir, {"time.dt=0.001"}), {}, true); }),
              HasSubstr("above the stable limit"));
  EXPECT_EQ(read_text(dir / "summary.json"), summary);
  EXPECT_EQ(read_text(dir / "scene.toml"), scene);
  EXPECT_EQ(read_text(dir / "history.csv"), history);
}

TEST(RunTrust, ANodeOutsideTheDomainAtTheStartIsBadInput) {
  const test::TempDir tmp;
  const auto dir = tmp / "domain";
  const auto e = error_of([&] {
    run(stack_scene(dir, {"domain.min=[10.0, 10.0]", "domain.max=[20.0, 20.0]"}));
  });
  EXPECT_THAT(e, HasSubstr("in the initial state (t = 0)"));
  EXPECT_THAT(e, HasSubstr("[domain]"));
  EXPECT_THAT(e, Not(HasSubstr("step 1")));
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
}

TEST(RunTrust, TheRunDirectorysSceneRerunsWithItsGeometry) {
  // A scene whose mesh is a .geo script beside it: the run directory holds
  // a copy of the script, and its scene.toml names the mesh absolutely, so
  // it reruns from anywhere.
  const test::TempDir tmp;
  const auto dir = tmp / "rerun_a", again = tmp / "rerun_b";
  const auto s = scene::load_scene(
      fs::path(RUBBLE_SOURCE_DIR) / "scenes/floating.toml",
      {"output.dir=\"" + dir.string() + "\"", "time.duration=0.001", "output.vtk=false"});
  run(s);
  EXPECT_TRUE(fs::exists(dir / "floating.geo"));
  const auto cwd = fs::current_path();
  fs::current_path(fs::temp_directory_path());
  const auto s2 = scene::load_scene(dir / "scene.toml", {"output.dir=\"" + again.string() + "\""});
  fs::current_path(cwd);
  run(s2);
  EXPECT_EQ(read_text(dir / "history.csv"), read_text(again / "history.csv"));
}

// output.checkpoint_wall_interval: with a tiny interval every 64th step
// writes checkpoint.h5 (the log says so), and the run's history is the
// same bytes as without them (a checkpoint changes nothing).
TEST(RunTrust, WallClockCheckpointsChangeNothing) {
  const test::TempDir tmp;
  const auto with = tmp / "with", without = tmp / "without";
  solve::RunOptions o;
  std::ostringstream log;
  solve::run_scene(stack_scene(with, {"output.checkpoint_wall_interval=1e-9"}), o, log);
  EXPECT_THAT(log.str(), HasSubstr("checkpoint (wall-clock interval)"));
  run(stack_scene(without, {"output.checkpoint_wall_interval=0.0"}));
  EXPECT_EQ(read_text(with / "history.csv"), read_text(without / "history.csv"));
}
