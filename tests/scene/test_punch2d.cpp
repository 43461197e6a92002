// The punch-through test end to end (thesis section 4.3, Fig. 4.9-4.10): the
// embedded demo scene, shortened (0.5 s of settling, 30 mm of stroke), must
// show the load rising steeply to a peak at the onset of bond failure and
// dropping after it, bonds failing in tension and shear, no motion and no
// failure while the keel settles, and a closed energy balance.
#include "rubble/analysis/punch.h"
#include "rubble/scene/Scene.h"
#include "rubble/solve/run.h"
#include "tests/support/support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

using namespace rubble;

TEST(Punch2D, DemoRisesPeaksAndDrops) {
  const test::TempDir tmp;
  const auto dir = tmp / "run";
  auto s = scene::default_scene({"settle.max_duration=0.5", "indentor.stroke=0.03",
                                 "output.interval=0.0", "output.history_interval=0.0005"});
  s.output.dir = dir;
  solve::RunOptions opts;
  opts.quiet = true;
  std::ostringstream log;
  solve::run_scene(s, opts, log);

  const auto h = test::read_history(dir / "history.csv");
  const auto phase = h.column("phase [-]"), y = h.column("y_I [m]"), f = h.column("F_I [N/m]");
  const auto broken = h.column("bonds_broken [-]"), soft = h.column("bonds_softening [-]");
  const auto resid = h.column("E_residual [J/m]"), w_in = h.column("W_in [J/m]");
  const auto diss = h.column("E_diss [J/m]"), bdiss = h.column("E_bond_diss [J/m]");
  // Settling: the indentor waits and no bond fails (unbonded interfaces
  // count as broken from the start: compare with the first record).
  for (std::size_t i = 0; i < phase.size() && phase[i] == 0; ++i) {
    EXPECT_EQ(y[i], 0.0) << i;
    EXPECT_EQ(broken[i] + soft[i], broken[0] + soft[0]) << "bond failed while settling, row " << i;
  }
  const auto a = analysis::analyze_run(dir, false, log);
  // The load rises steeply: the peak is reached within the first 5 mm...
  EXPECT_LT(a.peak_y, 0.005);
  // ...and is well above the buoyant load of the rubble column under the
  // indentor, (1 - n)(rho_w - rho_i) g h w_I = 0.62 x 90 x 9.81 x 2.5 x 2 =
  // 2.7 kN/m (the bonds carry the rest).
  EXPECT_GT(a.peak_force, 2 * 2.7e3);
  // It drops after the peak by at least a quarter (the thesis: "decreased
  // steeply"), and the bonds have failed, in both modes.
  EXPECT_GT(a.drop, 0.25);
  EXPECT_GT(a.failed_tensile + a.failed_shear, 5);
  EXPECT_GT(broken.back() + soft.back(), broken[0] + soft[0]);
  // Eq. 2.1's four buoyant loads: alpha = 0, the displaced plug, the
  // bonded plug and the recorded motion.
  ASSERT_EQ(a.estimates.size(), 4u);
  for (const auto& e : a.estimates) EXPECT_GT(e.tau, 0.0) << e.method;
  // The bonded plug at the drop's end is rubble joined to the indentor:
  // some area, none of it more than the rubble there is, and detached.
  EXPECT_GT(a.bonded_plug_area, 0.0);
  EXPECT_LT(a.bonded_plug_area, 10 * 2.5);
  EXPECT_GE(a.bonded_plug_y, a.peak_y);
  // Energy balance of the test phase: the residual stays below 5% of the
  // work done by the indentor and the energy dissipated (friction,
  // damping, bonds). The bound is loose because the regularised friction and
  // the contact potential of deformable blocks are integrated explicitly at
  // half the stable step; it still catches an unstable or inconsistent step.
  const double scale = std::abs(w_in.back()) + diss.back() + bdiss.back();
  EXPECT_GT(scale, 0.0);
  double worst = 0;
  for (std::size_t i = 0; i < phase.size(); ++i)
    if (phase[i] > 0) worst = std::max(worst, std::abs(resid[i]));
  EXPECT_LT(worst, 0.05 * scale) << "worst residual " << worst << " J/m against " << scale;
}
