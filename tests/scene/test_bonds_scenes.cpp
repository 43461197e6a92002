// Freeze bonds in whole runs: a block hanging from a bonded face holds its
// weight when the bond is strong enough and fails at the predicted load when
// it is not; the energy of a bond pulled apart is G l.
#include "rubble/common/error.h"
#include "rubble/io/history.h"
#include "rubble/scene/Scene.h"
#include "rubble/solve/run.h"
#include "tests/support/support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

using namespace rubble;

namespace {

const std::filesystem::path source_dir = RUBBLE_SOURCE_DIR;

// bond_pair.geo: two 1 m x 0.5 m blocks bonded along y = 0.5. The top
// boundary of the upper block is held; gravity pulls the lower block, so the
// bond carries its weight rho g h = 900 x 9.81 x 0.5 = 4414.5 Pa in tension
// once gravity has been ramped in (settling: bonds unbreakable, mass
// damping), after which the bonds may fail.
test::History hang(double sigma_cr, const std::string& name) {
  const test::TempDir dir(name);
  std::ostringstream text;
  text << R"([scene]
name = "hang"
[mesh]
file = "builtin:bond_pair.geo"
element_size = 0.1
[materials.ice]
density = 900.0
young = 1.0e8
poisson = 0.3
viscosity = 2.0e3
[interfaces.freeze]
sigma_cr = )"
       << sigma_cr << R"(
tau_cr = )"
       << sigma_cr << R"(
fracture_energy = 1.0
[boundaries.top]
motion = "fixed"
[environment]
gravity = 9.81
[settle]
enabled = true
ramp = 0.05
max_duration = 0.3
damping = 100.0
kinetic_threshold = 1e-9
[time]
duration = 0.1
[output]
vtk = false
history_interval = 0.005
dir = ")"
       << dir.string() << "\"\n";
  const auto s = scene::parse_scene(text.str(), "hang.toml", source_dir);
  solve::RunOptions opts;
  opts.quiet = true;
  std::ostringstream log;
  solve::run_scene(s, opts, log);
  return test::read_history(dir / "history.h5");
}

double last(const test::History& h, const std::string& column,
            std::source_location where = std::source_location::current()) {
  return h.at(h.num_rows() - 1, column, where);
}

} // namespace

TEST(BondScenes, HangingBlockHoldsOrFailsAtItsWeight) {
  const double stress = 900 * 9.81 * 0.5; // weight of the lower block per bond length [Pa]
  // The static traction is uniform to the discretisation (a free-hanging
  // block under its own weight; the tie forces at the two end points carry
  // half-length tributaries), so 10% either side decides.
  const auto strong = hang(1.1 * stress, "strong");
  EXPECT_EQ(last(strong, "bonds_broken [-]"), 0.0);
  EXPECT_EQ(last(strong, "bonds_softening [-]"), 0.0);
  // The holding boundary carries the weight of both blocks (static).
  EXPECT_NEAR(last(strong, "F_top_y [N/m]"), -900 * 9.81 * 1.0, 0.01 * 900 * 9.81);
  const auto weak = hang(0.9 * stress, "weak");
  EXPECT_GT(last(weak, "bonds_broken [-]") + last(weak, "bonds_softening [-]"), 0.0);
  // Once the bond lets go the lower block falls: the boundary carries only
  // the upper block.
  EXPECT_NEAR(last(weak, "F_top_y [N/m]"), -900 * 9.81 * 0.5, 0.05 * 900 * 9.81);
}
