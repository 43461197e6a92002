// Plane-strain continuum model (continuum/model.h) on small gmsh meshes:
// elastic solutions it must reproduce exactly (tri6 holds quadratic
// displacement fields), the homogeneous biaxial test yielding at the
// Mohr-Coulomb stress, and bad input refused.

#include "rubble/common/error.h"
#include "rubble/continuum/model.h"
#include "rubble/mesh/gmsh_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

using namespace rubble;
using namespace rubble::continuum;

namespace {

const std::filesystem::path scenes = std::filesystem::path(RUBBLE_SOURCE_DIR) / "scenes/continuum";

mesh::Mesh load(const char* geo, int order, double size = 0) {
  mesh::GeoOptions o;
  o.order = order;
  o.element_size = size;
  return mesh::mesh_geo(scenes / geo, o);
}

MohrCoulomb elastic_material() {
  MohrCoulomb m;
  m.young = 2e7;
  m.poisson = 0.3;
  m.cohesion = 1e12; // never yields here
  m.friction_angle = 0;
  return m;
}

BoundaryCondition bc(const char* group, bool fx, bool fy, double ux = 0, double uy = 0) {
  BoundaryCondition b;
  b.group = group;
  b.fix_x = fx, b.fix_y = fy, b.ux = ux, b.uy = uy;
  return b;
}

// The largest nodal error against u_exact(x, y), relative to max |u_exact|.
template <typename F>
double nodal_error(const Model& model, const mesh::Mesh& mesh, F u_exact) {
  double err = 0, scale = 0;
  for (std::int32_t i = 0; i < mesh.num_nodes(); ++i) {
    const auto p = mesh.point(i);
    const auto ue = u_exact(p[0], p[1]);
    const auto n = model.node_map()[i];
    err =
        std::max({err, std::abs(model.u()[2 * n] - ue[0]), std::abs(model.u()[2 * n + 1] - ue[1])});
    scale = std::max({scale, std::abs(ue[0]), std::abs(ue[1])});
  }
  return err / scale;
}

} // namespace

TEST(ContinuumModel, SelfWeightColumnIsExactWithTri6) {
  // Column of height H on a fixed base with rollers on both sides, unit
  // weight gamma: u_x = 0, u_y = -(gamma / M)(H y - y^2 / 2) with M = lambda
  // + 2 mu, sigma_yy = -gamma (H - y), sigma_xx = sigma_zz = nu / (1 - nu)
  // sigma_yy. The displacement is quadratic: tri6 hold it exactly, so the
  // error is round-off (1e-9 of the largest displacement; a direct solve of
  // a few hundred dofs).
  const auto m = elastic_material();
  const double gamma = 9000, H = 2;
  const double M = lame_lambda(m) + 2 * shear_modulus(m);
  auto exact = [&](double, double y) {
    return std::array<double, 2>{0, -(gamma / M) * (H * y - 0.5 * y * y)};
  };
  for (const int order : {2, 1}) {
    const auto mesh = load("column.geo", order);
    ASSERT_EQ(mesh.num_bodies(), 2);
    Model model(mesh, {m}, {{0, -gamma}},
                {bc("bottom", true, true), bc("left", true, false), bc("right", true, false)});
    const auto r = model.solve(1, 0, {1e-12, 5});
    ASSERT_TRUE(r.converged) << r.failure;
    EXPECT_EQ(r.iterations, 1); // linear: one Newton step
    const double err = nodal_error(model, mesh, exact);
    if (order == 2) {
      EXPECT_LT(err, 1e-9);
      // K0 stress state at every Gauss point.
      const auto& s = model.stress();
      const double k0 = m.poisson / (1 - m.poisson);
      for (std::size_t g = 0; g < s.size() / 4; ++g) {
        EXPECT_NEAR(s[4 * g], k0 * s[4 * g + 1], 1e-8 * gamma * H);
        EXPECT_NEAR(s[4 * g + 2], 0, 1e-8 * gamma * H);
        EXPECT_NEAR(s[4 * g + 3], k0 * s[4 * g + 1], 1e-8 * gamma * H);
      }
    } else {
      // Linear triangles cannot hold the quadratic field: the check above
      // would fail for them (this is what makes it a check).
      EXPECT_GT(err, 1e-4);
    }
    // The base carries the weight (the side rollers carry no vertical force).
    const auto base = model.reaction(0);
    EXPECT_NEAR(base[1], gamma * 1 * H, 1e-9 * gamma * H);
    EXPECT_NEAR(model.total_load()[1], -gamma * H, 1e-12 * gamma * H);
  }
}

TEST(ContinuumModel, UniformTractionPatchTest) {
  // Compression p on the right side, rollers on the left and bottom: sigma_xx
  // = -p, sigma_yy = 0, sigma_zz = -nu p; u_x = -p (1 - nu^2) / E x, u_y = p
  // nu (1 + nu) / E y. Linear fields: exact for tri3 and tri6 alike.
  const auto m = elastic_material();
  const double p = 1e5;
  const double exx = -p * (1 - m.poisson * m.poisson) / m.young;
  const double eyy = p * m.poisson * (1 + m.poisson) / m.young;
  for (const int order : {1, 2}) {
    const auto mesh = load("square.geo", order);
    auto right = bc("right", false, false);
    right.tx = -p;
    Model model(mesh, {m}, {{0, 0}}, {bc("left", true, false), bc("bottom", false, true), right});
    const auto r = model.solve(1, 0, {1e-12, 5});
    ASSERT_TRUE(r.converged) << r.failure;
    EXPECT_LT(nodal_error(model, mesh,
                          [&](double x, double y) {
                            return std::array<double, 2>{exx * x, eyy * y};
                          }),
              1e-9);
    const auto& s = model.stress();
    for (std::size_t g = 0; g < s.size() / 4; ++g) {
      EXPECT_NEAR(s[4 * g], -p, 1e-9 * p);
      EXPECT_NEAR(s[4 * g + 1], 0, 1e-9 * p);
      EXPECT_NEAR(s[4 * g + 2], 0, 1e-9 * p);
      EXPECT_NEAR(s[4 * g + 3], -m.poisson * p, 1e-9 * p);
    }
    EXPECT_NEAR(model.reaction(0)[0], p, 1e-9 * p);
  }
}

TEST(ContinuumModel, BiaxialPlaneStrainYieldsAtMohrCoulombStress) {
  // Homogeneous plane-strain compression of an unstructured tri6 patch:
  // confinement sigma_3 by traction on the right, rollers left and bottom,
  // the top pushed down (smooth). After yield the axial stress is
  // sigma_1 = sigma_3 (1 + sin phi) / (1 - sin phi) + 2 c cos phi /
  // (1 - sin phi) (compression positive), at every Gauss point and as the
  // top reaction / width. The return puts each point on the yield plane to
  // round-off (test_continuum_material.cpp); here the Newton tolerance is
  // 1e-12, near the round-off floor of the assembled forces, and at the
  // plateau the tangent of perfect plasticity is singular along the
  // homogeneous flow mode, which amplifies the residual into point-to-point
  // stress differences of about 2e-9: tolerance 1e-8. With the predictor
  // (NewtonOptions::extrapolate) each step starts on the plateau, displaced
  // along that singular mode, and the same tolerance leaves point-to-point
  // differences of about 1.5e-7: tolerance 1e-6 there (both far below any
  // physical use; the return itself is exact to 1e-10, see above).
  const auto mesh = load("square.geo", 2);
  for (const bool extrapolate : {false, true})
    for (const double psi_frac : {1.0, 0.0})
      for (const double s3 : {0.0, 2e4, 1e5}) {
        MohrCoulomb m;
        m.young = 2e7;
        m.poisson = 0.3;
        m.cohesion = 1e4;
        m.friction_angle = 30 * std::numbers::pi / 180;
        m.dilation_angle = psi_frac * m.friction_angle;
        const double sp = std::sin(m.friction_angle), cp = std::cos(m.friction_angle);
        const double s1 = s3 * (1 + sp) / (1 - sp) + 2 * m.cohesion * cp / (1 - sp);
        auto right = bc("right", false, false);
        right.tx = -s3;
        const double push = 3 * s1 / m.young; // well past yield (about 2x the yield strain)
        Model model(mesh, {m}, {{0, 0}},
                    {bc("left", true, false), bc("bottom", false, true), right,
                     bc("top", false, true, 0, -push)});
        const NewtonOptions opt{1e-12, 25, extrapolate};
        const double tol = extrapolate ? 1e-6 : 1e-8;
        ASSERT_TRUE(model.solve(1, 0, opt).converged);
        int max_it = 0;
        for (int k = 1; k <= 10; ++k) {
          const auto r = model.solve(1, 0.1 * k, opt);
          ASSERT_TRUE(r.converged) << "step " << k << ": " << r.failure;
          max_it = std::max(max_it, r.iterations);
        }
        EXPECT_LE(max_it, 6); // quadratic convergence of the consistent tangent
        const auto& s = model.stress();
        for (std::size_t g = 0; g < s.size() / 4; ++g) {
          EXPECT_NEAR(-s[4 * g + 1], s1, tol * s1)
              << "sigma_3 " << s3 << " predictor " << extrapolate;
          EXPECT_NEAR(-s[4 * g], s3, tol * s1);
          EXPECT_EQ(model.yield_state()[g], static_cast<std::int8_t>(YieldState::plane));
        }
        EXPECT_NEAR(model.reaction(3)[1], -s1 * 1.0, tol * s1);
      }
}

TEST(ContinuumModel, FailedSolveKeepsTheStateAndNamesTheSnesReason) {
  // The biaxial patch of the test above (phi = 30 deg, psi = 10 deg), solved
  // by SNES: a plastic step allowed one Newton iteration stops with
  // SNES_DIVERGED_MAX_IT and keeps the committed state; the same step with
  // enough iterations converges. A displacement step so large that the
  // predicted stresses overflow has no admissible state: the function's
  // domain error (SNESSetFunctionDomainError) ends the solve with
  // SNES_DIVERGED_FUNCTION_DOMAIN, and the solver remains usable.
  const auto mesh = load("square.geo", 2);
  MohrCoulomb m;
  m.young = 2e7;
  m.poisson = 0.3;
  m.cohesion = 1e4;
  m.friction_angle = 30 * std::numbers::pi / 180;
  m.dilation_angle = 10 * std::numbers::pi / 180;
  Model model(
      mesh, {m}, {{0, 0}},
      {bc("left", true, false), bc("bottom", false, true), bc("top", true, true, 0, -3e-3)});
  const auto linear = model.solve(0, 0.1, {1e-10, 5});
  ASSERT_TRUE(linear.converged) << linear.failure;
  EXPECT_EQ(linear.reason, "CONVERGED_FNORM_RELATIVE");
  const auto u = model.u();
  const auto short_of = model.solve(0, 1, {1e-10, 1});
  EXPECT_FALSE(short_of.converged);
  EXPECT_EQ(short_of.iterations, 1);
  EXPECT_EQ(short_of.reason, "DIVERGED_MAX_IT");
  EXPECT_NE(short_of.failure.find("no convergence in 1 iterations"), std::string::npos)
      << short_of.failure;
  EXPECT_NE(short_of.failure.find("SNES DIVERGED_MAX_IT"), std::string::npos) << short_of.failure;
  EXPECT_EQ(model.u(), u);
  EXPECT_EQ(model.lambda_disp(), 0.1);
  const auto plastic = model.solve(0, 1, {1e-10, 25});
  ASSERT_TRUE(plastic.converged) << plastic.failure;
  EXPECT_GT(plastic.iterations, 1);
  EXPECT_EQ(model.lambda_disp(), 1.0);
  const auto after = model.u();
  const auto overflow = model.solve(0, 1e305, {1e-10, 25});
  EXPECT_FALSE(overflow.converged);
  EXPECT_EQ(overflow.reason, "DIVERGED_FUNCTION_DOMAIN") << overflow.failure;
  EXPECT_NE(overflow.failure.find("no admissible state"), std::string::npos) << overflow.failure;
  EXPECT_EQ(model.u(), after);
  const auto next = model.solve(0, 1.1, {1e-10, 25});
  EXPECT_TRUE(next.converged) << next.failure;
}

TEST(ContinuumModel, RefusesBadInput) {
  const auto mesh = load("square.geo", 2);
  const auto m = elastic_material();
  EXPECT_THROW(Model(mesh, {m}, {{0, 0}}, {bc("nowhere", true, true)}), InputError);
  auto bad = m;
  bad.poisson = 0.6;
  EXPECT_THROW(Model(mesh, {bad}, {{0, 0}}, {bc("left", true, true)}), InputError);
  // Two moving boundaries that disagree at a shared corner node.
  EXPECT_THROW(Model(mesh, {m}, {{0, 0}},
                     {bc("left", true, true, 0, -1e-3), bc("bottom", true, true, 0, -2e-3)}),
               InputError);
}

TEST(ContinuumModel, AxisymmetricRadialCompressionIsExact) {
  // Axisymmetric (x = r, y = z): a solid cylinder of radius 1 m (square.geo,
  // its left side on the axis) under radial pressure p, held between
  // smooth platens (u_z = 0 top and bottom): sigma_rr = sigma_tt = -p,
  // sigma_zz = -2 nu p, u_r = -p (1 - nu - 2 nu^2) / E r. Linear in r:
  // exact for tri6 and tri3; the hoop strain u_r / r and the factor r of
  // every integral are what is checked.
  const auto m = elastic_material();
  const double p = 1e5;
  const double er = -p * (1 - m.poisson - 2 * m.poisson * m.poisson) / m.young;
  for (const int order : {1, 2}) {
    const auto mesh = load("square.geo", order);
    auto right = bc("right", false, false);
    right.tx = -p;
    Model model(mesh, {m}, {{0, 0}},
                {bc("left", true, false), bc("bottom", false, true), bc("top", false, true), right},
                true);
    const auto r = model.solve(1, 0, {1e-12, 5});
    ASSERT_TRUE(r.converged) << r.failure;
    EXPECT_LT(nodal_error(model, mesh,
                          [&](double x, double) {
                            return std::array<double, 2>{er * x, 0};
                          }),
              1e-9);
    const auto& s = model.stress();
    for (std::size_t g = 0; g < s.size() / 4; ++g) {
      EXPECT_NEAR(s[4 * g], -p, 1e-9 * p);                     // sigma_rr
      EXPECT_NEAR(s[4 * g + 1], -2 * m.poisson * p, 1e-9 * p); // sigma_zz
      EXPECT_NEAR(s[4 * g + 2], 0, 1e-9 * p);                  // sigma_rz
      EXPECT_NEAR(s[4 * g + 3], -p, 1e-9 * p);                 // sigma_tt
    }
    // Per radian: the top platen holds sigma_zz over the disc (R^2 / 2 per
    // radian), pushing down on the cylinder, which would lengthen.
    EXPECT_NEAR(model.reaction(2)[1], -2 * m.poisson * p * 0.5, 1e-9 * p);
    // The radial load per radian: p R h = p.
    EXPECT_NEAR(model.total_load()[0], -p, 1e-12 * p);
  }
}

TEST(ContinuumModel, AxisymmetricRefusesNegativeRadius) {
  const auto mesh = load("square.geo", 2);
  auto shifted = mesh;
  for (std::int32_t i = 0; i < shifted.num_nodes(); ++i) shifted.x()[3 * i] -= 0.5;
  EXPECT_THROW(Model(shifted, {elastic_material()}, {{0, 0}}, {bc("left", true, true)}, true),
               InputError);
}
