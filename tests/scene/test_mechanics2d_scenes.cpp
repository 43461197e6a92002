// Analytical validation of the 2D FEM-DEM mechanics (issue 3), the slower
// cases: the scenes/ files run end to end through run_scene (deformable
// blocks on gmsh meshes, settling phase, histories), their history.csv
// analysed against the analytical results. The fast versions (small
// structured meshes, mostly rigid blocks) are in
// tests/unit/test_mechanics2d.cpp; validation/mechanics2d/run.sh reruns
// these scenes from the command line and writes summary.md.
//
// Positions come from the history: E_grav = sum of m g y over the free
// nodes is M g y_c for a single free block of mass M (a third of each
// triangle's mass on each corner: y_c is the exact centre of mass).
#include "rubble/common/format.h"
#include "rubble/io/checkpoint.h"
#include "rubble/scene/Scene.h"
#include "rubble/solve/run.h"
#include "tests/support/support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <sstream>

using namespace rubble;

namespace {

constexpr double g = 9.81;
constexpr double pi = std::numbers::pi;
const std::filesystem::path scenes = std::filesystem::path(RUBBLE_SOURCE_DIR) / "scenes";

using test::History;

/// The rows of one phase (0 settling, 1 test).
History phase(const History& h, double p) {
  History out;
  out.columns = h.columns;
  const std::size_t ph = h.index("phase [-]"), nc = h.columns.size();
  for (std::size_t r = 0; r < h.num_rows(); ++r)
    if (h.at(r, ph) == p)
      out.values.insert(out.values.end(), h.values.begin() + r * nc,
                        h.values.begin() + (r + 1) * nc);
  return out;
}

/// Runs scenes/NAME.toml (with overrides) in a fresh temporary directory,
/// without VTK output; returns its history. The directory is removed.
History run(const std::string& name, std::vector<std::string> sets = {}) {
  const test::TempDir dir(name);
  sets.push_back(cat("output.dir=\"", dir.string(), "\""));
  sets.push_back("output.vtk=false");
  const auto s = scene::load_scene(scenes / (name + ".toml"), sets);
  std::ostringstream log;
  solve::RunOptions options;
  options.quiet = true;
  solve::run_scene(s, options, log);
  return test::read_history(dir / "history.csv");
}

/// Least-squares polynomial coefficient fit (degree 1 or 2) of u(t), by the
/// normal equations in centred time; returns the highest coefficient.
double leading_coefficient(const std::vector<double>& t, const std::vector<double>& u, int degree) {
  double tm = 0;
  for (double ti : t) tm += ti;
  tm /= static_cast<double>(t.size());
  const int n = degree + 1;
  double A[3][4] = {};
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double tau = t[i] - tm;
    double p[3] = {1, tau, tau * tau};
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) A[r][c] += p[r] * p[c];
      A[r][n] += p[r] * u[i];
    }
  }
  // Gaussian elimination (n <= 3, symmetric positive definite).
  for (int k = 0; k < n; ++k)
    for (int r = k + 1; r < n; ++r) {
      const double f = A[r][k] / A[k][k];
      for (int c = k; c <= n; ++c) A[r][c] -= f * A[k][c];
    }
  double x[3] = {};
  for (int r = n - 1; r >= 0; --r) {
    double v = A[r][n];
    for (int c = r + 1; c < n; ++c) v -= A[r][c] * x[c];
    x[r] = v / A[r][r];
  }
  return x[degree]; // unchanged by the shift of time origin
}

/// Down-slope displacement of a single free block of mass M on a slope
/// rising at theta (the slope's direction is (cos, sin)): u = -dy / sin.
void down_slope(const History& h, double mass, double theta, std::vector<double>& t,
                std::vector<double>& u) {
  const auto& tt = h.column("t [s]");
  const auto& eg = h.column("E_grav [J/m]");
  t.clear();
  u.clear();
  for (std::size_t i = 0; i < tt.size(); ++i) {
    t.push_back(tt[i] - tt[0]);
    u.push_back(-(eg[i] - eg[0]) / (mass * g) / std::sin(theta));
  }
}

} // namespace

TEST(Mechanics2DScenes, DeformableBlockSlidesDownTheInclineWithCoulombAcceleration) {
  // scenes/incline_slide.toml: 30 degrees, mu = 0.3, a 450 kg/m deformable
  // block (86 cells) settled onto the slab, then released.
  const double theta = 30 * pi / 180, mu = 0.3;
  const double a_expected = g * (std::sin(theta) - mu * std::cos(theta));
  const History h = phase(run("incline_slide"), 1);
  std::vector<double> t, u;
  down_slope(h, 450, theta, t, u);
  ASSERT_GT(t.size(), 50u);
  const double a = 2 * leading_coefficient(t, u, 2);
  // 2%: the target. Stick-slip friction (the default) slides at
  // exactly mu N per key once the springs have loaded (a deflection of
  // mu N / k_t, 1e-7 m); the rest is the block's elastic response to the
  // friction at its base, far below 1%.
  EXPECT_NEAR(a, a_expected, 0.02 * a_expected);
  RecordProperty("acceleration_ratio", cat(a / a_expected));
}

TEST(Mechanics2DScenes, APairLawSetsTheFrictionOfItsTwoMaterials) {
  // The incline of the test above with the default friction at 0.55 and a
  // law for the pair (ice, slab) at mu = 0.3: the block slides with the
  // pair's Coulomb acceleration (0.3), not the default's (0.55 would give
  // an acceleration 7 times smaller). Same 2% as above.
  const double theta = 30 * pi / 180, mu = 0.3;
  const double a_expected = g * (std::sin(theta) - mu * std::cos(theta));
  const History h = phase(run("incline_slide", {"contact.friction=0.55",
                                                "contact.pairs.base.materials=[\"slab\", \"ice\"]",
                                                "contact.pairs.base.friction=0.3"}),
                          1);
  std::vector<double> t, u;
  down_slope(h, 450, theta, t, u);
  ASSERT_GT(t.size(), 50u);
  const double a = 2 * leading_coefficient(t, u, 2);
  EXPECT_NEAR(a, a_expected, 0.02 * a_expected);
}

TEST(Mechanics2DScenes, DeformableBlockBelowTheFrictionAngleCreepsAtTheRegularisedSpeed) {
  // scenes/incline_creep.toml: 15 degrees, mu = 0.5, a deformable block,
  // with the regularised friction law (the default, stick-slip, holds it:
  // see the next test); v = v_reg t / sqrt(mu^2 - t^2), t = tan theta, at
  // two v_reg. The step is
  // within the friction bound (see the scene): 1e-6 s at v_reg = 1e-4,
  // 1e-5 s at 1e-3.
  const double theta = 15 * pi / 180, mu = 0.5, tt = std::tan(theta);
  std::vector<double> speeds;
  for (auto [v_reg, dt] : {std::pair{1e-3, 1e-5}, std::pair{1e-4, 1e-6}}) {
    const History h =
        phase(run("incline_creep", {"contact.friction_model=\"regularized\"",
                                    cat("contact.v_reg=", v_reg), cat("time.dt=", dt)}),
              1);
    std::vector<double> t, u, t2, u2;
    down_slope(h, 450, theta, t, u);
    // After the transient: the block reaches its creep speed within a few
    // v_reg / (mu g) < 1 ms of the release; fit from 50 ms on.
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] >= 0.05) {
        t2.push_back(t[i]);
        u2.push_back(u[i]);
      }
    ASSERT_GT(t2.size(), 20u);
    const double v = leading_coefficient(t2, u2, 1);
    const double expected = v_reg * tt / std::sqrt(mu * mu - tt * tt);
    // 5%: the target. A deformable block creeping steadily moves
    // rigidly (every node at the same speed, the friction balance is the
    // rigid one); measured within 0.04%.
    EXPECT_NEAR(v, expected, 0.05 * expected) << "v_reg = " << v_reg;
    speeds.push_back(v);
    RecordProperty(cat("creep_ratio_", v_reg), cat(v / expected));
  }
  // It vanishes with v_reg: a tenth of v_reg, a tenth of the creep (to the
  // 5% of each measurement above).
  EXPECT_NEAR(speeds[1] / speeds[0], 0.1, 0.1 * 0.1);
}

TEST(Mechanics2DScenes, DeformableBlockBelowTheFrictionAngleSticksWithStickSlipFriction) {
  // scenes/incline_creep.toml at its own keys but the stick-slip friction
  // law (the default; the scene picks the regularised one) and the stable
  // step: the block settles and stays. Bound: its weight's
  // down-slope part on a single spring, W sin / k_t (k_t = s = 1e9 Pa:
  // 1.2e-6 m), plus its base shear W sin / (1 m) / G times its 0.5 m
  // height (1.5e-6 m); the regularised law creeps 3e-5 m in the same time.
  const double theta = 15 * pi / 180, weight = 450 * g;
  const History h = phase(run("incline_creep", {"contact.friction_model=\"stick_slip\"",
                                                "time.dt=0", "time.duration=0.3"}),
                          1);
  std::vector<double> t, u;
  down_slope(h, 450, theta, t, u);
  ASSERT_GT(t.size(), 50u);
  const double bound = weight * std::sin(theta) * (1 / 1e9 + 0.5 / (1e9 / 2.6));
  double worst = 0;
  for (double x : u) worst = std::max(worst, std::abs(x));
  EXPECT_LT(worst, bound);
  RecordProperty("max_u_over_bound", cat(worst / bound));
}

TEST(Mechanics2DScenes, DeformableBlockFloatsAtItsDraftWithTheHydrostaticPeriod) {
  // scenes/floating.toml: a 2 m x 1 m deformable block, 1800 kg/m, released
  // 5 cm below its draft; 4 periods.
  const double H = 1, rho_i = 900, rho_w = 1010, M = rho_i * 2 * H;
  const double draft = rho_i / rho_w * H, period = 2 * pi * std::sqrt(rho_i * H / (rho_w * g));
  const History h = run("floating");
  const auto& t = h.column("t [s]");
  std::vector<double> d; // bottom depth below the water line
  for (double e : h.column("E_grav [J/m]")) d.push_back(H / 2 - e / (M * g));
  const double mid =
      0.5 * (*std::max_element(d.begin(), d.end()) + *std::min_element(d.begin(), d.end()));
  std::vector<double> cross;
  std::vector<std::size_t> at;
  for (std::size_t i = 1; i < d.size(); ++i)
    if (d[i - 1] < mid && d[i] >= mid) {
      cross.push_back(t[i - 1] + (mid - d[i - 1]) / (d[i] - d[i - 1]) * (t[i] - t[i - 1]));
      at.push_back(i);
    }
  ASSERT_GE(cross.size(), 3u);
  const double measured = (cross.back() - cross.front()) / static_cast<double>(cross.size() - 1);
  double mean = 0;
  for (std::size_t i = at.front(); i < at.back(); ++i) mean += d[i];
  mean /= static_cast<double>(at.back() - at.front());
  // 1%: the target. The heave is a rigid motion, on which the
  // material damping does nothing, and the buoyancy of the exact submerged
  // part is linear in the draft: a harmonic oscillator, whose mean over
  // whole periods (sampled every 5 ms, 380 samples a period) and whose
  // period the leapfrog gets to far below 1e-3 at this step. The block's
  // elastic compression under its own weight changes the draft by about
  // rho g H / E = 1e-5.
  EXPECT_NEAR(mean, draft, 0.01 * draft);
  EXPECT_NEAR(measured, period, 0.01 * period);
  RecordProperty("draft_ratio", cat(mean / draft));
  RecordProperty("period_ratio", cat(measured / period));
}

TEST(Mechanics2DScenes, PenetrationOfASettledBlockIsInverselyProportionalToThePenalty) {
  // scenes/penetration.toml: a rigid 450 kg/m block settled on a floor,
  // structured meshes with contact altitude h = 0.125 m on both sides:
  // d = M g / (3 s L (2 / h)) (derivation in tests/unit/test_mechanics2d.cpp).
  std::vector<double> sd;
  for (double s : {1e7, 1e8, 1e9}) {
    const History h = phase(run("penetration", {cat("contact.penalty=", s)}), 1);
    const auto& eg = h.column("E_grav [J/m]");
    ASSERT_FALSE(eg.empty());
    double y = 0;
    for (double e : eg) y += e / (450 * g);
    y /= static_cast<double>(eg.size());
    const double depth = 0.25 - y, expected = 450 * g / (3 * s * 1.0 * (2 / 0.125));
    // 1%: the relation holds to O(d/h) < 1e-4 (measured 1.5e-4 at 1e7).
    EXPECT_NEAR(depth, expected, 0.01 * expected) << s;
    sd.push_back(s * depth);
  }
  // 1/s to 1e-3: the O(d/h) corrections and the rest left after settling
  // (E_kin < 1e-12 J/m) are far smaller.
  for (double v : sd) EXPECT_NEAR(v, sd[0], 1e-3 * sd[0]);
}

TEST(Mechanics2DScenes, StackOfDeformableBlocksSettlesWithTheFloorCarryingItsWeight) {
  // scenes/stack.toml: three deformable 450 kg/m blocks in running bond.
  const double weight = 3 * 450 * g;
  const History h = run("stack");
  const History settle = phase(h, 0), test = phase(h, 1);
  ASSERT_FALSE(settle.column("E_kin [J/m]").empty());
  ASSERT_FALSE(test.column("F_floor_y [N/m]").empty());
  // The settling phase ended at rest: below its threshold (1e-6 J/m, a
  // speed of 4e-5 m/s for 1350 kg/m) before its maximum duration.
  EXPECT_LT(settle.column("E_kin [J/m]").back(), 1e-6);
  EXPECT_LT(settle.column("t [s]").back(), 1.0);
  // 0.5%, the target, for every record of the undamped test phase:
  // what is left of the settling oscillates about the weight (measured at
  // most 0.33% off, 0.004% off on average).
  for (double f : test.column("F_floor_y [N/m]")) EXPECT_NEAR(-f, weight, 0.005 * weight);
}

TEST(Mechanics2DScenes, SettledStackStaysAtRestForALongTestPhaseAtTheDefaultKeys) {
  // scenes/stack.toml at the scene defaults for friction (stick-slip;
  // v_reg = 1e-4 m/s, which chattered under the regularised law and
  // stopped the run on "energy grows without cause"), settled, then 2 s of
  // undamped test phase. It must end normally, its kinetic energy stay
  // at the settled level (below the settling threshold 1e-6 J/m, a mean
  // speed of 4e-5 m/s for 1350 kg/m; measured 2.3e-7 J/m at most, the
  // oscillation left by the release of the damping), and no node drift from
  // its settled position by more than 1e-6 m (a key's spring deflects
  // mu N / k_t ~ 3e-7 m at most under this stack; measured 9e-8 m; a creep
  // of 1e-4 m/s, the regularised law's scale, would move 2e-4 m).
  const test::TempDir dir;
  const auto s = scene::load_scene(scenes / "stack.toml",
                                   {"contact.v_reg=1e-4", "contact.friction_model=\"stick_slip\"",
                                    "time.duration=2", "output.history_interval=0.01",
                                    cat("output.dir=\"", dir.string(), "\""), "output.vtk=false"});
  std::ostringstream log;
  solve::RunOptions options;
  options.quiet = true;
  ASSERT_NO_THROW(solve::run_scene(s, options, log)) << log.str();
  const History test = phase(test::read_history(dir / "history.csv"), 1);
  ASSERT_FALSE(test.column("t [s]").empty());
  EXPECT_GT(test.column("t [s]").back() - test.column("t [s]").front(), 1.99);
  double ek = 0;
  for (double e : test.column("E_kin [J/m]")) ek = std::max(ek, e);
  EXPECT_LT(ek, 1e-6);
  const auto x0 = io::read_checkpoint(dir / "settled.h5").reals.at("x");
  const auto x1 = io::read_checkpoint(dir / "checkpoint.h5").reals.at("x");
  ASSERT_EQ(x0.size(), x1.size());
  double drift = 0;
  for (std::size_t i = 0; i < x0.size(); ++i) drift = std::max(drift, std::abs(x1[i] - x0[i]));
  EXPECT_LT(drift, 1e-6);
  const double weight = 3 * 450 * g;
  for (double f : test.column("F_floor_y [N/m]")) EXPECT_NEAR(-f, weight, 0.005 * weight);
  RecordProperty("max_E_kin", cat(ek));
  RecordProperty("max_drift", cat(drift));
}

TEST(Mechanics2DScenes, EnergyBalanceOfATiltedBlockDroppedWithFrictionAndViscosity) {
  // scenes/energy_drop.toml: a deformable block tilted by 20 degrees lands
  // on its corner, tips over and slides; friction 0.3, viscosity 3e3 Pa s.
  std::vector<double> fraction;
  for (double safety : {0.5, 0.25}) {
    const History h = run("energy_drop", {cat("time.safety=", safety)});
    const auto& eg = h.column("E_grav [J/m]");
    const double drop =
        (*std::max_element(eg.begin(), eg.end()) - *std::min_element(eg.begin(), eg.end()));
    const double in_play = h.column("E_kin [J/m]").front() + drop;
    double worst = 0;
    for (double r : h.column("E_residual [J/m]")) worst = std::max(worst, std::abs(r));
    EXPECT_GT(h.column("E_diss [J/m]").back(), 0.2 * in_play)
        << "friction and damping must take a real part";
    fraction.push_back(worst / in_play);
    RecordProperty(cat("residual_fraction_", safety), cat(worst / in_play));
  }
  // Below 1% of the energy in play at the default safety and at a quarter of
  // the limit (measured with stick-slip friction, the default: 0.073% and
  // 0.037%; with the regularised law at the scene's v_reg = 0.1, 0.12% and
  // 0.15%). The convergence with dt is asserted in the unit test
  // (Mechanics2DEnergy).
  EXPECT_LT(fraction[0], 0.01);
  EXPECT_LT(fraction[1], 0.01);
}
