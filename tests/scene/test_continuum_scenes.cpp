// Continuum scenes end to end (scenes/continuum/, continuum/run.h): a coarse
// Prandtl footing (phi = 0) against N_c = 2 + pi with tri6, the same mesh
// with tri3 locking, and the continuum punch-through scene (Fig. 4.9
// geometry) running with its buoyant load in equilibrium. The three-mesh
// Prandtl study for phi = 0, 20, 30 deg is validation/continuum.

#include "rubble/analysis/punch.h"
#include "rubble/continuum/run.h"
#include "rubble/io/history.h"
#include "rubble/io/vtk.h"
#include "tests/support/support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

using namespace rubble;
namespace fs = std::filesystem;

namespace {

const fs::path scenes = fs::path(RUBBLE_SOURCE_DIR) / "scenes/continuum";

// prandtl.geo (or another script with "f = 1.0;") with every element size
// scaled by f.
fs::path prandtl_mesh(const fs::path& dir, const std::string& f,
                      const std::string& geo = "prandtl.geo") {
  std::string text = test::read_text(scenes / geo);
  const auto at = text.find("f = 1.0;");
  EXPECT_NE(at, std::string::npos);
  text.replace(at, 8, "f = " + f + ";");
  const auto p = dir / (fs::path(geo).stem().string() + "_f" + f + ".geo");
  std::ofstream(p) << text;
  return p;
}

// N_c of the coarse footing (f = 2) with elements of the given order.
double coarse_prandtl_nc(int order) {
  const test::TempDir dir;
  const auto geo = prandtl_mesh(dir, "2");
  auto s = continuum::load_scene(
      scenes / "prandtl_phi0.toml",
      {"mesh.file=" + geo.string(), "mesh.order=" + std::to_string(order),
       "boundaries.footing.displacement=[0.0,-0.1]", "continuum.steps=20", "output.vtk=false"});
  s.output_dir = dir / "run";
  std::ostringstream log;
  const auto r = continuum::run(s, true, log);
  EXPECT_EQ(r.steps, 20);
  const auto h = test::read_history(dir / "run/history.h5");
  const auto f = h.column("F_I [N/m]");
  const std::size_t last = h.num_rows() - 1;
  // tri6: at the plateau, the last quarter of the settlement changes the
  // load by less than 0.5 %; locking tri3 keep rising.
  if (order == 2) {
    EXPECT_LT(std::abs(f[last] - f[last - 5]) / f[last], 5e-3);
  }
  // Half model: q = F_I / (B / 2), B = 1 m, c = 10 kPa.
  return f[last] / (0.5 * 1e4);
}

} // namespace

TEST(ContinuumScenes, PrandtlCoarseTri6) {
  // The coarse mesh (f = 2: 195 tri6 cells, elements of 0.08 m at the
  // footing edge): N_c = 5.37, +4.5 % above 2 + pi (the finer meshes of
  // validation/continuum converge towards it). Bound: within 6 %, from above.
  const double nc = coarse_prandtl_nc(2);
  const double exact = 2 + std::numbers::pi;
  EXPECT_GT(nc, exact);
  EXPECT_LT(nc, 1.06 * exact);
}

TEST(ContinuumScenes, PrandtlCoarseTri3Locks) {
  // The same mesh with linear triangles (1 Gauss point): isochoric plastic
  // flow locks them, N_c = 7.6 (+48 %). Bound: more than 25 % above 2 + pi,
  // which tri6 on the same mesh is well inside.
  const double nc = coarse_prandtl_nc(1);
  EXPECT_GT(nc, 1.25 * (2 + std::numbers::pi));
}

TEST(ContinuumScenes, RoundFootingCoarseAxisymmetric) {
  // scenes/continuum/round_footing.toml on the coarse mesh (f = 2, 195 tri6
  // cells): a smooth circular footing of radius 0.5 m on Tresca soil, limit
  // pressure 5.69 c (Shield 1955). Measured 6.25 c (+9.9 %) on this mesh,
  // 5.95 (+4.5 %) and 5.82 (+2.4 %) on the finer ones (validation/continuum).
  // Bound: from above, within 12 %.
  const test::TempDir dir;
  const auto geo = prandtl_mesh(dir, "2");
  auto s = continuum::load_scene(
      scenes / "round_footing.toml",
      {"mesh.file=" + geo.string(), "continuum.steps=20", "output.vtk=false"});
  s.output_dir = dir / "run";
  std::ostringstream log;
  continuum::run(s, true, log);
  const auto h = test::read_history(dir / "run/history.h5");
  const auto f = h.column("F_I [N]"); // the whole ring
  const double q = f[h.num_rows() - 1] / (std::numbers::pi * 0.25);
  const double exact = 5.69;
  EXPECT_GT(q / 1e4, exact);
  EXPECT_LT(q / 1e4, 1.12 * exact);
}

TEST(ContinuumScenes, PunchThroughSceneRuns) {
  // scenes/continuum/punch2d.toml, the first 3 mm of indentor travel: the
  // run directory is complete, the buoyant load of the rubble is carried by
  // the cover and the indentor, and the indentor force grows.
  const test::TempDir dir;
  auto s = continuum::load_scene(
      scenes / "punch2d.toml",
      {"boundaries.indentor.displacement=[0.0,-0.003]", "continuum.steps=3", "output.vtk_every=5"});
  s.output_dir = dir / "run";
  std::ostringstream log;
  const auto r = continuum::run(s, true, log);
  EXPECT_GE(r.steps, 2 + 3);
  const auto h = test::read_history(dir / "run/history.h5");
  const auto stage = h.column("stage [-]");
  const auto fi = h.column("F_I [N/m]");
  const auto cover = h.column("F_cover_y [N/m]"), ind = h.column("F_indentor_y [N/m]"),
             sides = h.column("F_sides_y [N/m]");
  // End of the load stage (row 2): the constraints hold the buoyant weight
  // (1 - n)(rho_w - rho_ice) g x area, area = 20 m x 4 m, to the Newton
  // tolerance (1e-8 relative; 1e-7 allowed).
  ASSERT_EQ(stage[2], 0.0);
  const double buoyant = (1 - 0.35) * (1010.0 - 920.0) * 9.81 * 20 * 4;
  EXPECT_NEAR(cover[2] + ind[2] + sides[2], -buoyant, 1e-7 * buoyant);
  EXPECT_GT(fi[2], 0); // the indentor already holds part of it down
  for (std::size_t row = 3; row < h.num_rows(); ++row) EXPECT_GT(fi[row], fi[row - 1]);
  EXPECT_NEAR(h.column("u_I [m]")[h.num_rows() - 1], 0.003, 1e-12);
  EXPECT_GT(h.column("plastic_points [-]")[h.num_rows() - 1], 0);
  EXPECT_NE(test::read_text(dir / "run/summary.json").find("\"status\": \"complete\""),
            std::string::npos);
  ASSERT_TRUE(fs::exists(dir / "run/rubble.pvd"));
  ASSERT_TRUE(fs::exists(dir / "run/mesh.msh"));
}

namespace {
struct PunchDemoRun {
  continuum::RunResult r;
  double f_end = 0;
};
PunchDemoRun punch_demo(const fs::path& dir, const fs::path& geo, bool extrapolate) {
  auto s = continuum::load_scene(
      scenes / "punch_demo.toml",
      {"mesh.file=" + geo.string(), "boundaries.indentor.displacement=[0.0,-0.01]",
       "continuum.steps=10", "materials.rubble.tension_cutoff=2.5e3", "output.vtk=false",
       std::string("continuum.extrapolate=") + (extrapolate ? "true" : "false")});
  s.output_dir = dir / (extrapolate ? "predicted" : "plain");
  std::ostringstream log;
  PunchDemoRun out;
  out.r = continuum::run(s, true, log);
  out.f_end = out.r.final_force;
  return out;
}
} // namespace

TEST(ContinuumScenes, PunchDemoPredictorAndAnalysis) {
  // scenes/continuum/punch_demo.toml on a coarser mesh (sizes x 1.5), 10 mm
  // of indentor travel in 10 steps, with a 2.5 kPa tension cut-off. The
  // predictor (continuum.extrapolate) reaches the same load with far fewer
  // Newton iterations; the run directory goes through `rubble analyze`.
  const test::TempDir dir;
  const auto geo = prandtl_mesh(dir, "1.5", "punch_demo.geo");
  const auto with = punch_demo(dir, geo, true);
  const auto without = punch_demo(dir, geo, false);
  // Both solve every step to the Newton tolerance; the step sequences may
  // differ by cuts, and the perfectly plastic path with them, so the loads
  // agree to 1% (measured: see the message), not to round-off.
  EXPECT_NEAR(with.f_end, without.f_end, 0.01 * without.f_end)
      << with.f_end << " vs " << without.f_end;
  // On the full meshes the predictor cuts the Newton work by 3-7x
  // (docs/continuum.md); half is required here.
  EXPECT_LT(2 * with.r.newton_iterations, without.r.newton_iterations)
      << with.r.newton_iterations << " vs " << without.r.newton_iterations;
  EXPECT_LE(with.r.cuts, without.r.cuts);

  std::ostringstream log;
  const auto a = analysis::analyze_run(dir / "predicted", false, log);
  // The record rises to a plateau: the peak is the largest load, at the end
  // of the stroke or close to it.
  EXPECT_NEAR(a.peak_force, with.r.peak_force, 1e-9 * with.r.peak_force);
  EXPECT_GT(a.peak_y, 0.003);
  // Eq. 2.1 three ways: alpha = 0 plug (1 - n) (rho_w - rho_i) g h w_I with
  // no own buoyancy of the (prescribed) indentor, the displaced plug, and
  // the body force's potential.
  ASSERT_EQ(a.estimates.size(), 3u);
  const double fa = (1 - 0.38) * (1010.0 - 920.0) * 9.81 * 2.5 * 2.0;
  EXPECT_NEAR(a.estimates[0].buoyant_load, fa, 1e-9 * fa);
  EXPECT_NEAR(a.shear_area, 5.0, 1e-12);
  // The plug moving with the indentor is at least the ice under it, and
  // its buoyant load is positive.
  EXPECT_GT(a.plug_area, 0.5 * (1 - 0.38) * 2.5 * 2.0);
  EXPECT_GT(a.estimates[1].buoyant_load, 0.0);
}

TEST(ContinuumScenes, RoundPunchAxisymmetricBelowThePlugBound) {
  // scenes/continuum/punch_round.toml (axisymmetric, round rough indentor of
  // radius r_I = 1 m through a layer h = 2.5 m, R = 5 m, 619 tri6), Tresca (phi = psi = 0, no
  // cut-off: associated flow), c = 5 kPa, a cut-off (10 MPa) far above any stress here, 20 mm in 10
  // steps.
  const test::TempDir dir;
  auto s = continuum::load_scene(
      scenes / "punch_round.toml",
      {"materials.rubble.friction_angle=0", "materials.rubble.dilation_angle=0",
       "materials.rubble.tension_cutoff=1e7", "boundaries.indentor.displacement=[0.0,-0.02]",
       "continuum.steps=10", "output.vtk=false"});
  s.output_dir = dir / "run";
  std::ostringstream log;
  const auto r = continuum::run(s, true, log);
  const auto h = test::read_history(dir / "run/history.h5");
  const auto cover = h.column("F_cover_z [N]"), ind = h.column("F_indentor_z [N]"),
             axis = h.column("F_axis_z [N]");
  // End of the load stage (row 1): the constraints hold the buoyant weight
  // of the whole ring, gamma' pi R^2 h, to the Newton tolerance (1e-8
  // relative; 1e-7 allowed).
  const double gamma = (1 - 0.38) * (1010.0 - 920.0) * 9.81;
  const double buoyant = gamma * std::numbers::pi * 25.0 * 2.5;
  EXPECT_NEAR(cover[1] + ind[1] + axis[1], -buoyant, 1e-7 * buoyant);
  // The plug mechanism (the cylinder under the indentor pushed out through
  // the free bottom, shearing at c on its side) is kinematically
  // admissible for this associated material: its load 2 pi r_I h c +
  // gamma' pi r_I^2 h bounds the limit load from above. The tri6 solution
  // is an upper estimate too, and above the plug bound where the mesh does
  // not follow the cylindrical shear band (graded only towards the
  // indentor's edge): F / bound = 1.124, 1.044, 1.036 with sizes x 2, 1,
  // 0.5 (182, 619, 2180 cells). Required: within -10% / +6% of the bound,
  // i.e. the continuum finds the plug mechanism and nothing much cheaper.
  const double bound = 2 * std::numbers::pi * 1.0 * 2.5 * 5e3 + gamma * std::numbers::pi * 2.5;
  EXPECT_LT(r.final_force, 1.06 * bound) << r.final_force / bound;
  EXPECT_GT(r.final_force, 0.90 * bound) << r.final_force / bound;
  // At the plateau: the last 4 mm change the load by less than 2%.
  const auto f = h.column("F_I [N]");
  const std::size_t last = h.num_rows() - 1;
  EXPECT_LT(std::abs(f[last] - f[last - 2]) / f[last], 0.02);
}
