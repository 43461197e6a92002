// Sweep files: the grid and list forms, and bad sweep files named by line
// and key. The runner (through the `rubble` binary, whole runs) is
// tests/scene/test_sweep_runs.cpp.
#include "rubble/analysis/sweep.h"
#include "rubble/common/error.h"
#include "tests/support/support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

using namespace rubble;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

const std::string stack = std::string(RUBBLE_SOURCE_DIR) + "/tests/data/stack_demo.toml";

} // namespace

// The sweep files of a test in a directory of its own.
class Sweep : public ::testing::Test {
protected:
  fs::path write(const std::string& name, const std::string& text) const {
    return test::write_text(tmp / name, text);
  }

  std::string error_of(const std::string& text) const {
    try {
      analysis::load_sweep(write("bad.toml", text));
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }

  const test::TempDir tmp;
};

TEST_F(Sweep, GridAndList) {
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

TEST_F(Sweep, BadFilesAreNamed) {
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

// The table of a 3D sweep over scene files (a swept scene.base) with an
// array value: before any run, one row per run with every cell in place
// (the array quoted, one cell), the 3D analysis's columns, status missing.
TEST_F(Sweep, ThreeDTableKeepsArrayValuesInOneCell) {
  const std::string scenes = std::string(RUBBLE_SOURCE_DIR) + "/scenes/";
  const auto file =
      write("lab.toml", "[sweep]\nname = \"lab\"\nscene = \"" + scenes +
                            "lab3d_case.toml\"\ndir = \"" + (tmp / "out").string() +
                            "\"\n[[sweep.runs]]\n\"scene.base\" = \"lab3d_small.toml\"\n"
                            "\"blocks.rubble.count\" = [0, 0, 0]\n\"time.dt\" = 4e-5\n"
                            "[[sweep.runs]]\n\"scene.base\" = \"lab3d_small.toml\"\n");
  const auto spec = analysis::load_sweep(file);
  std::ostringstream log;
  const auto table = analysis::write_sweep_table(spec, log);
  const std::string text = test::read_text(table);
  EXPECT_THAT(text, HasSubstr(",status,peak_force [N],peak_y [m],level_force [N],"));
  EXPECT_THAT(text, HasSubstr("r001,\"[0, 0, 0]\",lab3d_small.toml,4e-05,missing"));
  EXPECT_THAT(text, HasSubstr("r002,,lab3d_small.toml,,missing"));
}
