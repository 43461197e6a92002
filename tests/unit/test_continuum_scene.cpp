// Continuum scenes: parsing and its messages, every key documented in
// docs/continuum.md, and `rubble run` dispatching a [continuum] file to the
// continuum model with the run directory it writes.

#include "rubble/common/error.h"
#include "rubble/continuum/run.h"
#include "rubble/io/history.h"
#include "rubble/io/vtk.h"
#include "rubble/scene/reader.h"
#include "tests/support/support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

using namespace rubble;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

const fs::path source_dir = RUBBLE_SOURCE_DIR;
const fs::path scenes = source_dir / "scenes/continuum";

// A small biaxial scene on square.geo.
std::string biaxial(const std::string& extra = "") {
  return R"([scene]
name = "biaxial"
[mesh]
file = "square.geo"
[materials.soil]
young = 2.0e7
cohesion = 1.0e4
friction_angle = 30.0
dilation_angle = 30.0
[boundaries.left]
type = "roller_x"
[boundaries.bottom]
type = "roller_y"
[boundaries.right]
type = "traction"
traction = [-2.0e4, 0.0]
[boundaries.top]
type = "displacement"
displacement = [0.0, -0.02]
smooth = true
[continuum]
load_steps = 1
steps = 8
)" + extra;
}

std::string error_of(const std::string& text) {
  try {
    continuum::parse_scene(text, "test.toml", scenes);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

} // namespace

TEST(ContinuumScene, ParsesAndFillsDefaults) {
  EXPECT_TRUE(continuum::is_continuum_scene(biaxial(), "test.toml"));
  EXPECT_FALSE(continuum::is_continuum_scene("[scene]\nname = \"x\"\n", "test.toml"));
  const auto s = continuum::parse_scene(biaxial(), "test.toml", scenes);
  EXPECT_EQ(s.name, "biaxial");
  EXPECT_EQ(s.order, 2);
  EXPECT_EQ(s.indentor, "top"); // the only displacement boundary
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_DOUBLE_EQ(s.materials[0].second.model.poisson, 0.3);
  EXPECT_FALSE(std::isfinite(s.materials[0].second.model.tension_cutoff));
  EXPECT_THAT(s.resolved_toml, HasSubstr("tolerance"));
}

TEST(ContinuumScene, BadInputNamesFileLineAndKey) {
  EXPECT_THAT(error_of(biaxial("frobnicate = 1\n")), HasSubstr("frobnicate"));
  EXPECT_THAT(error_of(biaxial("tolerance = 0.5\n")), HasSubstr("test.toml:"));
  EXPECT_THAT(error_of(biaxial("tolerance = 0.5\n")), HasSubstr("continuum.tolerance"));
  std::string t = biaxial();
  t.replace(t.find("dilation_angle = 30.0"), 21, "dilation_angle = 40.0");
  EXPECT_THAT(error_of(t), HasSubstr("dilation_angle"));
  t = biaxial();
  t.replace(t.find("type = \"roller_x\""), 17, "type = \"sticky\"");
  EXPECT_THAT(error_of(t), HasSubstr("boundaries.left.type"));
  t = biaxial();
  t.replace(t.find("square.geo"), 10, "missing.geo");
  EXPECT_THAT(error_of(t), HasSubstr("no such file"));
  EXPECT_THAT(error_of(biaxial("body_force = \"self_weight\"\n")), HasSubstr("density"));
  EXPECT_THAT(error_of(biaxial("indentor = \"left\"\n")), HasSubstr("continuum.indentor"));
}

TEST(ContinuumScene, EveryKeyIsDocumented) {
  // Every key of the effective scene (defaults filled in), with the optional
  // ones set, is described in docs/continuum.md as `section.key`.
  std::string t = biaxial();
  t.replace(t.find("dilation_angle = 30.0"), 21,
            "dilation_angle = 30.0\ntension_cutoff = 1e3\ndensity = 900.0\nporosity = 0.3");
  t += "body_force = \"buoyant_rubble\"\n[output]\nvtk = false\n";
  const auto s = continuum::parse_scene(t, "test.toml", scenes);
  const std::string doc = test::read_text(source_dir / "docs/continuum.md");
  ASSERT_FALSE(doc.empty());
  const toml::table resolved = scene::parse_toml(s.resolved_toml, "resolved");
  int checked = 0;
  for (const auto& [section, node] : resolved) {
    const auto* tab = node.as_table();
    ASSERT_TRUE(tab) << section.str();
    for (const auto& [key, value] : *tab) {
      std::string name = std::string(section.str()) + "." + std::string(key.str());
      if (value.is_table()) {
        // materials.NAME.key, boundaries.NAME.key
        for (const auto& [k2, v2] : *value.as_table()) {
          (void)v2;
          std::string doc_key = "`";
          doc_key.append(section.str()).append(".NAME.").append(k2.str()).append("`");
          EXPECT_NE(doc.find(doc_key), std::string::npos)
              << doc_key << " is not in docs/continuum.md";
          ++checked;
        }
        continue;
      }
      EXPECT_NE(doc.find("`" + name + "`"), std::string::npos)
          << name << " is not in docs/continuum.md";
      ++checked;
    }
  }
  EXPECT_GE(checked, 25);
}

TEST(ContinuumScene, RunDispatchesAndWritesTheRunDirectory) {
  const test::TempDir dir;
  fs::copy_file(scenes / "square.geo", dir / "square.geo");
  std::ofstream(dir / "biaxial.toml") << biaxial();
  const auto r = test::run_cli("run " + (dir / "biaxial.toml").string() + " --out " +
                               (dir / "run").string() + " --set continuum.steps=6");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("continuum scene biaxial"));
  const test::History h = test::read_history(dir / "run/history.h5");
  ASSERT_EQ(h.num_rows(), 1u + 1u + 6u); // initial, 1 load step, 6 displacement steps
  const std::size_t cu = h.index("u_I [m]"), cf = h.index("F_I [N/m]"),
                    cn = h.index("newton_iterations [-]");
  h.index("F_right_x [N/m]");
  const std::size_t last = h.num_rows() - 1;
  EXPECT_NEAR(h.at(last, cu), 0.02, 1e-15);
  // The top pushes the yielded square: F_I = sigma_1 x width (1 m) with
  // sigma_1 = 2e4 * 3 + 2 * 1e4 * sqrt(3) (phi = 30 deg) at the end.
  const double s1 = 2e4 * 3 + 2e4 * std::sqrt(3.0);
  EXPECT_NEAR(h.at(last, cf), s1, 1e-6 * s1);
  EXPECT_GE(h.at(last, cn), 1);
  const std::string summary = test::read_text(dir / "run/summary.json");
  EXPECT_THAT(summary, HasSubstr("\"status\": \"complete\""));
  EXPECT_THAT(test::read_text(dir / "run/scene.toml"), HasSubstr("steps = 6"));
  // The last VTK frame has the fields, the yield state "plane" (1) everywhere.
  const auto grid = io::read_vtu(dir / "run/vtk/state_000007.vtu");
  for (const char* f : {"sigma_xx [Pa]", "sigma_yy [Pa]", "sigma_xy [Pa]", "sigma_zz [Pa]",
                        "eqps [-]", "yield_state [-]", "von_mises [Pa]"})
    ASSERT_NE(grid.cell_array(f), nullptr) << f;
  ASSERT_NE(grid.point_array("displacement [m]"), nullptr);
  for (double v : grid.cell_array("yield_state [-]")->values) EXPECT_EQ(v, 1.0);
  // Bad input: exit code 2 with the key named.
  const auto bad =
      test::run_cli("run " + (dir / "biaxial.toml").string() + " --set continuum.steps=0");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.out, HasSubstr("continuum.steps"));
}
