// A write that fails in the middle of a run (a full disk) at the history, a
// VTK frame or a checkpoint: the `rubble` process must end with exit code 2
// and the error (never a crash, also not in HDF5's exit handler), leave a
// summary.json with status "failed", and keep what it wrote before readable.
// The failures are injected (RUBBLE_FAIL_WRITE, io/fs.h) and, where the
// test may mount one (root), real: a run into a tmpfs of a few dozen KiB.
#include "rubble/io/checkpoint.h"
#include "rubble/io/history.h"
#include "rubble/io/json.h"
#include "rubble/io/vtk.h"
#include "tests/support/support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/mount.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace rubble;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

const std::string stack = std::string(RUBBLE_SOURCE_DIR) + "/tests/data/stack_demo.toml";

test::CliResult run_cli(const std::string& env, const fs::path& dir) {
  return test::run_cli("run " + stack + " -q --out " + dir.string() +
                           " --set time.duration=0.004 --set output.interval=0.001"
                           " --set output.checkpoint_interval=0.001",
                       env);
}

// The frames a .pvd index lists (read only: PvdSeries::resume rewrites it).
std::vector<std::string> frames_of(const fs::path& dir) {
  const std::string text = test::read_text(dir / "rubble.pvd");
  EXPECT_THAT(text, HasSubstr("</VTKFile>")) << "a torn index";
  std::vector<std::string> files;
  for (auto at = text.find("file=\""); at != std::string::npos; at = text.find("file=\"", at + 1))
    files.push_back(text.substr(at + 6, text.find('"', at + 6) - at - 6));
  return files;
}

// What a failed run must leave: a failed summary naming the error, and
// every output it wrote readable.
void expect_readable_failure(const fs::path& dir, const test::CliResult& o,
                             const std::string& what) {
  // sh reports a command a signal killed as 128 + signal.
  const int signal = o.code > 128 ? o.code - 128 : 0;
  EXPECT_EQ(signal, 0) << what << ": killed by signal " << signal << "\n" << o.out;
  EXPECT_EQ(o.code, 2) << what << "\n" << o.out;
  EXPECT_THAT(o.out, HasSubstr("No space left on device")) << what;
  const auto summary = io::read_json(dir / "summary.json");
  EXPECT_EQ(summary.value("status", ""), "failed") << what;
  EXPECT_THAT(summary.value("error", ""), HasSubstr("No space left on device")) << what;
  if (fs::exists(dir / "history.h5")) {
    const auto h = io::read_history_h5(dir / "history.h5");
    std::ifstream csv(dir / "history.csv");
    std::string line;
    std::int64_t lines = 0;
    while (std::getline(csv, line)) ++lines;
    EXPECT_EQ(lines, static_cast<std::int64_t>(h.num_rows()) + 1) << what << ": csv and h5 rows";
  }
  // The series index is whole and names only frames that exist.
  if (fs::exists(dir / "rubble.pvd")) {
    for (const auto& f : frames_of(dir)) EXPECT_TRUE(fs::exists(dir / f)) << what << ": " << f;
  }
  if (fs::exists(dir / "checkpoint.h5")) {
    EXPECT_NO_THROW(io::read_checkpoint(dir / "checkpoint.h5")) << what;
  }
}

} // namespace

TEST(RunFaults, AFailedHistoryWriteEndsWithAFailedSummaryAndReadableOutputs) {
  const test::TempDir tmp;
  const auto dir = tmp / "history";
  const auto o = run_cli("RUBBLE_FAIL_WRITE=history:3", dir);
  expect_readable_failure(dir, o, "history");
  EXPECT_EQ(io::read_history_h5(dir / "history.h5").num_rows(), 2u);
}

TEST(RunFaults, AFailedFrameWriteEndsWithAFailedSummaryAndReadableOutputs) {
  const test::TempDir tmp;
  const auto dir = tmp / "frame";
  const auto o = run_cli("RUBBLE_FAIL_WRITE=frame:3", dir);
  expect_readable_failure(dir, o, "frame");
  // The index lists the two frames written (they exist, checked above).
  EXPECT_EQ(frames_of(dir).size(), 2u);
}

TEST(RunFaults, AFailedCheckpointWriteEndsWithAFailedSummaryAndKeepsTheLastCheckpoint) {
  const test::TempDir tmp;
  const auto dir = tmp / "checkpoint";
  const auto o = run_cli("RUBBLE_FAIL_WRITE=checkpoint:2", dir);
  expect_readable_failure(dir, o, "checkpoint");
  // The first checkpoint stays whole, and the run resumes from it.
  ASSERT_TRUE(fs::exists(dir / "checkpoint.h5"));
  const auto resumed =
      test::run_cli("run " + stack + " -q --resume " + (dir / "checkpoint.h5").string() +
                    " --set time.duration=0.004 --set output.interval=0.001"
                    " --set output.checkpoint_interval=0.001");
  EXPECT_EQ(resumed.code, 0) << resumed.out;
  EXPECT_EQ(io::read_json(dir / "summary.json").value("status", ""), "complete");
}

TEST(RunFaults, AFullFileSystemNeverCrashesTheRun) {
  // Real full disks of four sizes: on this scene the first frame, the
  // series index, a later frame and a checkpoint are the writes that fail
  // (HDF5's exit handler crashed after a failed checkpoint write). Needs
  // root (mount); skipped otherwise.
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  const test::TempDir tmp;
  for (const char* size : {"56k", "160k", "200k", "240k"}) {
    const auto mnt = tmp / (std::string("tmpfs_") + size);
    fs::create_directories(mnt);
    if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, (std::string("size=") + size).c_str()) != 0)
      GTEST_SKIP() << "cannot mount a tmpfs here";
    const auto dir = mnt / "run";
    const auto o = run_cli("", dir);
    if (o.code == 0) {
      EXPECT_EQ(io::read_json(dir / "summary.json").value("status", ""), "complete");
    } else {
      expect_readable_failure(dir, o, size);
    }
    ::umount(mnt.c_str());
  }
}
