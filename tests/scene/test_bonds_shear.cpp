// Freeze bonds in the whole model (Model2D), pure shear with and without
// compression (issue 4): two blocks bonded along one face, the lower one held
// at its base, the upper one pressed down and then driven tangentially by its
// top boundary (prescribed motion ramped in smoothly). Failure where
// beta^-1 (|t_t| - mu |t_n|) = sigma_cr (Eq. 3.7) for three compressive
// loads, with t_t and t_n measured from the boundary reaction; in pure shear
// the energy dissipated by the bonds is G l / beta with Eq. 3.11 as printed
// and G l with the work-conjugate law. A scene without bonds runs no bond
// pass.
#include "rubble/bonds/bond_points.h"
#include "rubble/scene/Scene.h"
#include "rubble/scene/build.h"
#include "rubble/solve/model2d.h"
#include "rubble/solve/run.h"
#include "tests/support/support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

using namespace rubble;

namespace {

const std::filesystem::path source_dir = RUBBLE_SOURCE_DIR;

// Two w x h blocks, one on the other, bonded along y = h, meshed as one
// structured grid (nx columns, ny rows per block) with every diagonal in the
// same direction: the mesh is symmetric under a half turn about the centre
// of the bond, and so is the loading (base held, top moved), so the stress
// at x and at w - x on the bond is the same. With nx = 1 the bond has two
// points of equal traction, each carrying half the reaction: the reaction
// over the bond length is the traction at both points.
std::filesystem::path write_shear_geo(const std::filesystem::path& dir, int nx, int ny, double w,
                                      double h) {
  const auto file = dir / ("shear_" + std::to_string(nx) + "x" + std::to_string(ny) + ".geo");
  std::ofstream out(file);
  out << "w = " << w << "; h = " << h << ";\n"
      << R"(Point(1) = {0, 0, 0}; Point(2) = {w, 0, 0}; Point(3) = {w, h, 0};
Point(4) = {0, h, 0}; Point(5) = {w, 2 * h, 0}; Point(6) = {0, 2 * h, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Line(5) = {3, 5}; Line(6) = {5, 6}; Line(7) = {6, 4};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Curve Loop(2) = {-3, 5, 6, 7}; Plane Surface(2) = {2};
)"
      << "Transfinite Curve{1, 3, 6} = " << nx + 1
      << ";\nTransfinite Curve{2, 4, 5, 7} = " << ny + 1 << ";\n"
      << R"(Transfinite Surface{1} = {1, 2, 3, 4} Right;
Transfinite Surface{2} = {4, 3, 5, 6} Right;
Physical Surface("block:ice") = {1, 2};
Physical Curve("boundary:bottom") = {1};
Physical Curve("boundary:top") = {6};
Physical Curve("bond:freeze") = {3};
)";
  return file;
}

struct Case {
  int nx = 1, ny = 2;
  double w = 0.2, h = 0.2; // block size [m]
  double sigma_cr = 10e3;  // [Pa]
  double tau_cr = 20e3;    // [Pa]: beta = 2, so the two laws differ by 2 in sliding
  double G = 1.0;          // [J/m^2]
  double mu = 0.5;         // contact.friction = mu of Eq. 3.7
  std::string law = "as_printed";
};

// The scene of case c, its mesh script written into `dir`.
scene::Scene shear_scene(const Case& c, const std::filesystem::path& dir) {
  std::ostringstream text;
  text << "[scene]\nname = \"shear\"\n[mesh]\nfile = \""
       << write_shear_geo(dir, c.nx, c.ny, c.w, c.h).string() << R"("
[materials.ice]
density = 900.0
young = 1.0e8
poisson = 0.3
viscosity = 2.0e3
[interfaces.freeze]
sigma_cr = )"
       << c.sigma_cr << "\ntau_cr = " << c.tau_cr << "\nfracture_energy = " << c.G << R"(
[bonds]
law = ")"
       << c.law << R"("
[contact]
friction = )"
       << c.mu << R"(
[boundaries.bottom]
motion = "fixed"
[boundaries.top]
motion = "velocity"
velocity = [0.0, 0.0]
[environment]
gravity = 0.0
)";
  return scene::parse_scene(text.str(), "shear.toml", source_dir);
}

// A smooth start: the motion scale rises from 0 to 1 over `ramp` as
// sin^2, so that the boundary's acceleration has no jump and excites no
// stress wave of note.
double smooth_ramp(double t, double ramp) {
  if (t >= ramp) return 1.0;
  const double s = std::sin(0.5 * std::numbers::pi * t / ramp);
  return s * s;
}

// Index of the boundary "top" in the setup.
std::size_t top_index(const solve::ModelSetup& s) {
  for (std::size_t i = 0; i < s.boundaries.size(); ++i)
    if (s.boundaries[i].name == "top") return i;
  ADD_FAILURE() << "no boundary top";
  return 0;
}

struct ShearResult {
  double T = 0, N = 0;     // boundary reaction at the first failure [N/m]: tangential, normal
  double N_before = 0;     // normal reaction after the compression phase [N/m]
  int failed_together = 0; // points that left the intact state at the first failure
  double dissipated = 0;   // bond dissipation when every point has broken [J/m]
  bool all_broken = false;
  double N_after = 0, T_after = 0; // mean reaction over 20 ms after the break [N/m]
  double l = 0;                    // bond length [m]
};

// Phase 1 (when compress > 0): the top moves down by `compress` [m] along a
// sin^2 velocity bump (starts and ends at rest), bonds unbreakable. Phase 2:
// a new model with the top's velocity tangential, restored from the state of
// phase 1, the velocity ramped in smoothly; runs until every bond point has
// broken (or t_max).
ShearResult shear(const Case& c, double compress) {
  const test::TempDir tmp;
  const auto s = shear_scene(c, tmp);
  const auto mesh = scene::build_mesh(s);
  solve::ModelSetup setup = solve::model_setup(s, mesh);
  const std::size_t top = top_index(setup);
  ShearResult r;
  r.l = c.w;

  // Phase 1: compression.
  const double v_c = 5e-3;                                 // peak speed [m/s]
  const double T1 = compress > 0 ? 2 * compress / v_c : 0; // mean speed v_c / 2
  setup.boundaries[top].velocity = {0.0, -v_c};
  solve::Model2D press(mesh, setup);
  const double dt = 0.5 * press.step_limits().limit();
  press.set_bonds_breakable(false);
  while (press.time() < T1) {
    const double sn = std::sin(std::numbers::pi * (press.time() + 0.5 * dt) / T1);
    press.set_motion_scale(sn * sn);
    press.step(dt);
  }
  // Let the waves of the compression decay a little at rest.
  press.set_motion_scale(0);
  while (press.time() < T1 + 0.01) press.step(dt);
  r.N_before = press.boundary_force()[top][1];

  // Phase 2: shear.
  const double v_s = 4e-3, ramp = 0.02, t_max = 0.4; // [m/s], [s], [s]
  setup.boundaries[top].velocity = {v_s, 0.0};
  solve::Model2D model(mesh, setup);
  model.restore(press.snapshot());
  const double t0 = model.time();
  const auto n = static_cast<std::int32_t>(model.bond_points().size());
  bool failed = false;
  while (model.time() < t0 + t_max) {
    model.set_motion_scale(smooth_ramp(model.time() - t0, ramp));
    model.step(dt);
    const auto counts = model.bond_counts();
    if (!failed && counts.intact < n) {
      failed = true;
      r.T = model.boundary_force()[top][0];
      r.N = model.boundary_force()[top][1];
      r.failed_together = n - counts.intact;
    }
    if (counts.broken == n) {
      r.all_broken = true;
      break;
    }
  }
  // Slide on: only contact (normal force and friction) acts across the
  // broken bond now.
  if (r.all_broken) {
    r.dissipated = bonds::total_dissipated(model.bond_history());
    const double t1 = model.time();
    std::int64_t k = 0;
    while (model.time() < t1 + 0.02) {
      model.step(dt);
      r.N_after += model.boundary_force()[top][1];
      r.T_after += model.boundary_force()[top][0];
      ++k;
    }
    r.N_after /= static_cast<double>(k);
    r.T_after /= static_cast<double>(k);
    return r;
  }
  r.dissipated = bonds::total_dissipated(model.bond_history());
  return r;
}

} // namespace

// Failure under compression, Eq. 3.7: (|t_t| - mu |t_n|) / beta = sigma_cr,
// i.e. |T| = tau_cr l + mu |N| with the reaction T, N of the driven top on
// the model. The reaction is the bond's force on the upper block up to that
// block's inertia (36 kg/m; the drive accelerates at most v_s pi / (2 ramp)
// = 0.3 m/s^2, during the ramp only: 11 N/m against T > 5,700 N/m, 0.2%)
// and the load growth within one step (< 0.01%); the 2% tolerance covers
// these and the stress waves left by the ramps (measured: 0.02%).
TEST(BondShearModel, FailureUnderCompressionForThreeLoads) {
  const Case c;
  const double beta = c.tau_cr / c.sigma_cr;
  // Top displacements giving about 0.4, 0.7 and 1.5 times tau_cr / mu of
  // normal compression (measured, not assumed: the reaction says).
  for (const double d : {0.5e-4, 1.0e-4, 2.0e-4}) {
    const ShearResult r = shear(c, d);
    SCOPED_TRACE(testing::Message() << "compression " << d << " m");
    // The model is compressed: the top boundary holds the upper block down
    // against the block's push (the force of the model on it points up).
    const double t_n = -std::abs(r.N) / r.l, t_t = std::abs(r.T) / r.l;
    EXPECT_GT(r.N, 0.2 * c.tau_cr / c.mu * r.l) << "compression too small to matter";
    // Both points of the symmetric mesh fail in the same step.
    EXPECT_EQ(r.failed_together, 2);
    // The normal load at failure is the compression's plus a part that
    // grows with the shear: the structured mesh (all diagonals one way) is
    // not symmetric under x -> -x, so its discrete shear response couples
    // to the normal force (about 10% of the shear force with one column,
    // 2% with four); t_n is measured at failure, so this does not matter.
    EXPECT_GT(r.N, r.N_before);
    EXPECT_LT(r.N, r.N_before + 0.15 * std::abs(r.T));
    const double t_e = (t_t - c.mu * std::abs(t_n)) / beta;
    EXPECT_NEAR(t_e, c.sigma_cr, 0.02 * c.sigma_cr)
        << "t_t = " << t_t << " Pa, t_n = " << t_n << " Pa";
    // After the break the compression is carried by contact alone (the
    // normal part of the holding force is left to contact at release): the
    // normal reaction goes back to what the compression set, up to the
    // mesh's shear-normal coupling of the friction force that remains (a
    // tenth of it, as above). 5% covers the overlap the penalty contact
    // needs to build up and the vibrations after the break, averaged over
    // 20 ms (measured: within 1.2%).
    ASSERT_TRUE(r.all_broken);
    EXPECT_NEAR(r.N_after, r.N_before, 0.05 * r.N_before + 0.15 * std::abs(r.T_after));
    // Released under compression, the points slide closed (delta_n < 0 has no
    // part in Eq. 3.9): pure sliding, G l / beta with Eq. 3.11 as printed.
    EXPECT_NEAR(r.dissipated, c.G * r.l / beta, 0.02 * c.G * r.l / beta);
    std::cout << "[ info ] compression " << d << " m: t_n = " << -r.N_before / r.l
              << " Pa before the shear; at failure t_n = " << t_n << " Pa, t_t = " << t_t
              << " Pa, (|t_t| - mu |t_n|) / beta = " << t_e << " Pa (sigma_cr " << c.sigma_cr
              << ")\n";
    std::cout << "[ info ] after the break, contact only: N = " << r.N_after
              << " N/m; bonds dissipated " << r.dissipated << " J/m\n";
  }
}

// Pure shear, no compression: every point releases in sliding (t_n ~ 0) and
// breaks after sliding delta_f; the bonds dissipate c G l with c = 1 / beta
// (Eq. 3.11 as printed) or 1 (work-conjugate). The dissipation is computed
// in closed form per point (exact in a fixed mode), so the tolerance covers
// the mode mix: a point whose faces open (delta_n > 0) while it slides
// dissipates more than G l / beta as printed. 2% allows an opening of a few
// percent of the sliding.
TEST(BondShearModel, SlidingDissipatesGlOverBetaAsPrintedAndGlWorkConjugate) {
  for (const int nx : {1, 4}) {
    for (const std::string law : {"as_printed", "work_conjugate"}) {
      Case c;
      c.nx = nx;
      c.ny = 2 * nx;
      c.law = law;
      const double beta = c.tau_cr / c.sigma_cr;
      const ShearResult r = shear(c, 0.0);
      SCOPED_TRACE(testing::Message() << law << ", " << nx << " columns");
      ASSERT_TRUE(r.all_broken);
      // Released in shear: no compression was applied, and the normal
      // reaction is only the mesh's shear-normal coupling (see above), 10%
      // of the shear force with one column.
      EXPECT_LT(std::abs(r.N), 0.15 * std::abs(r.T));
      const double Gl = c.G * r.l;
      const double expected = law == "as_printed" ? Gl / beta : Gl;
      EXPECT_NEAR(r.dissipated, expected, 0.02 * expected);
      std::cout << "[ info ] " << law << ", " << nx << " columns: dissipated " << r.dissipated
                << " J/m, expected " << expected << " J/m (G l = " << Gl << " J/m)\n";
    }
  }
}

// A scene without bond interfaces, or whose only interface is unbonded, runs
// no bond pass (no tie pass, no cohesive pass, no bond history).
TEST(BondShearModel, SceneWithoutBondsRunsNoBondPass) {
  Case c;
  const test::TempDir tmp;
  auto s = shear_scene(c, tmp);
  const auto mesh = scene::build_mesh(s);
  auto setup = solve::model_setup(s, mesh);
  {
    solve::Model2D bonded(mesh, setup);
    EXPECT_TRUE(bonded.has_bonds());
    EXPECT_NE(bonded.describe_passes().find("freeze bonds"), std::string::npos);
  }
  setup.interfaces.at("freeze").bonded = false;
  {
    solve::Model2D m(mesh, setup);
    EXPECT_FALSE(m.has_bonds());
    EXPECT_EQ(m.describe_passes().find("bond"), std::string::npos) << m.describe_passes();
    EXPECT_EQ(m.bond_points().size(), 0);
  }
  setup.interfaces.clear();
  {
    solve::Model2D m(mesh, setup);
    EXPECT_FALSE(m.has_bonds());
    EXPECT_EQ(m.describe_passes().find("bond"), std::string::npos) << m.describe_passes();
    // The model steps without a bond pass: the blocks just touch (contact only).
    m.step(0.5 * m.step_limits().limit());
    EXPECT_EQ(m.bond_counts().intact + m.bond_counts().softening + m.bond_counts().broken, 0);
  }
}
