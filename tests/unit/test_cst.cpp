// Tests of the constant-strain triangle (rubble/fem/cst.h) against analytical
// solutions and conservation laws: patch test, rigid-motion invariance,
// objectivity, forces as the energy gradient, Newton's third law, viscous
// damping, stable time step and the P-wave speed in uniaxial strain.

#include "rubble/common/error.h"
#include "rubble/common/random.h"
#include "rubble/fem/cst.h"
#include "rubble/fem/material.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

namespace {

using namespace rubble::fem;
using Mat = std::array<double, 4>; // 2x2 row-major [xx xy; yx yy]

constexpr double pi = std::numbers::pi;

// Sea ice, roughly (Young's modulus and density of Publication IV's order).
const ElasticMaterial ice = plane_strain(5e9, 0.3, 0.0, 920.0);

struct TestMesh {
  std::vector<double> X;           // 2 per node
  std::vector<std::int32_t> cells; // 3 per cell
  std::vector<std::int32_t> cell_material;
  std::int32_t num_nodes() const { return static_cast<std::int32_t>(X.size() / 2); }
  std::int32_t num_cells() const { return static_cast<std::int32_t>(cells.size() / 3); }
};

/// A structured mesh of nx x ny rectangles dx x dy, each cut into two right
/// triangles (counter-clockwise). Node (i, j) is j * (nx + 1) + i.
TestMesh structured(int nx, int ny, double dx, double dy) {
  TestMesh m;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      m.X.push_back(i * dx);
      m.X.push_back(j * dy);
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::int32_t n00 = j * (nx + 1) + i, n10 = n00 + 1, n01 = n00 + nx + 1, n11 = n01 + 1;
      m.cells.insert(m.cells.end(), {n00, n10, n11, n00, n11, n01});
    }
  m.cell_material.assign(m.cells.size() / 3, 0);
  return m;
}

/// The unit square on a 4 x 4 grid of nodes whose 4 interior nodes are moved
/// at random, quads cut along alternating diagonals: 18 irregular triangles.
TestMesh irregular_patch(rubble::Random& rng) {
  TestMesh m;
  const double h = 1.0 / 3.0;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      const bool interior = i > 0 && i < 3 && j > 0 && j < 3;
      m.X.push_back(i * h + (interior ? rng.uniform(-0.25, 0.25) * h : 0.0));
      m.X.push_back(j * h + (interior ? rng.uniform(-0.25, 0.25) * h : 0.0));
    }
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      const std::int32_t n00 = 4 * j + i, n10 = n00 + 1, n01 = n00 + 4, n11 = n01 + 1;
      if ((i + j) % 2 == 0)
        m.cells.insert(m.cells.end(), {n00, n10, n11, n00, n11, n01});
      else
        m.cells.insert(m.cells.end(), {n00, n10, n01, n10, n11, n01});
    }
  m.cell_material.assign(m.cells.size() / 3, 0);
  return m;
}

bool patch_interior(std::int32_t node) {
  const int i = node % 4, j = node / 4;
  return i > 0 && i < 3 && j > 0 && j < 3;
}

Mat rotation(double theta) {
  return {std::cos(theta), -std::sin(theta), std::sin(theta), std::cos(theta)};
}

Mat mul(const Mat& a, const Mat& b) {
  return {a[0] * b[0] + a[1] * b[2], a[0] * b[1] + a[1] * b[3], a[2] * b[0] + a[3] * b[2],
          a[2] * b[1] + a[3] * b[3]};
}

Mat transpose(const Mat& a) {
  return {a[0], a[2], a[1], a[3]};
}

/// y = c + A (x - c) + t for every point of x.
std::vector<double> map_points(std::span<const double> x, const Mat& A,
                               std::array<double, 2> c = {0, 0}, std::array<double, 2> t = {0, 0}) {
  std::vector<double> y(x.size());
  for (std::size_t n = 0; n < x.size() / 2; ++n) {
    const double px = x[2 * n] - c[0], py = x[2 * n + 1] - c[1];
    y[2 * n] = c[0] + t[0] + A[0] * px + A[1] * py;
    y[2 * n + 1] = c[1] + t[1] + A[2] * px + A[3] * py;
  }
  return y;
}

/// Q applied to each 2-vector of a node field.
std::vector<double> rotate_vectors(std::span<const double> u, const Mat& Q) {
  return map_points(u, Q);
}

double max_abs(std::span<const double> u) {
  double m = 0.0;
  for (double a : u) m = std::max(m, std::abs(a));
  return m;
}

/// Internal forces of the whole mesh (the pass on a zeroed array).
std::vector<double> forces(const TestMesh& m, const CstGeometry& g, const ElasticMaterial& mat,
                           std::span<const double> x, std::span<const double> v,
                           std::int32_t* inverted = nullptr) {
  std::vector<double> f(x.size(), 0.0);
  const std::array<ElasticMaterial, 1> mats{mat};
  const std::int32_t bad = cst_internal_forces(g, m.cells, m.cell_material, mats, x, v, f);
  if (inverted) *inverted = bad;
  return f;
}

double energy(const TestMesh& m, const CstGeometry& g, const ElasticMaterial& mat,
              std::span<const double> x) {
  const std::array<ElasticMaterial, 1> mats{mat};
  return cst_strain_energy(g, m.cells, m.cell_material, mats, x);
}

std::vector<double> stresses(const TestMesh& m, const CstGeometry& g, const ElasticMaterial& mat,
                             std::span<const double> x, std::span<const double> v) {
  const std::array<ElasticMaterial, 1> mats{mat};
  std::vector<double> s(cst_stress_size * m.num_cells());
  cst_cauchy_stress(g, m.cells, m.cell_material, mats, x, v, s);
  return s;
}

/// x = X + small random displacements (amplitude eps * h) and then a rigid
/// rotation by theta: a general strained, rotated state.
std::vector<double> strained_state(const TestMesh& m, rubble::Random& rng, double eps, double h,
                                   double theta) {
  std::vector<double> x = m.X;
  for (double& a : x) a += rng.uniform(-1.0, 1.0) * eps * h;
  return map_points(x, rotation(theta), {0.5, 0.5});
}

// ---------------------------------------------------------------------------

TEST(CstMaterial, PlaneStrainLameConstants) {
  const double E = 5e9, nu = 0.3;
  const ElasticMaterial m = plane_strain(E, nu, 1e3, 920.0);
  // The standard inverse relations give back E and nu; round-off only.
  EXPECT_NEAR(m.mu * (3.0 * m.lambda + 2.0 * m.mu) / (m.lambda + m.mu), E, 1e-14 * E);
  EXPECT_NEAR(m.lambda / (2.0 * (m.lambda + m.mu)), nu, 1e-14);
  // P-wave modulus of uniaxial strain, E (1 - nu) / ((1 + nu)(1 - 2 nu)).
  EXPECT_NEAR(p_wave_speed(m), std::sqrt(E * (1 - nu) / ((1 + nu) * (1 - 2 * nu)) / 920.0),
              1e-14 * p_wave_speed(m));
  EXPECT_EQ(m.eta, 1e3);
  EXPECT_EQ(m.rho, 920.0);
  EXPECT_THROW(plane_strain(0.0, 0.3, 0.0, 920.0), rubble::InputError);
  EXPECT_THROW(plane_strain(5e9, 0.5, 0.0, 920.0), rubble::InputError);
  EXPECT_THROW(plane_strain(5e9, -1.0, 0.0, 920.0), rubble::InputError);
  EXPECT_THROW(plane_strain(5e9, 0.3, -1.0, 920.0), rubble::InputError);
  EXPECT_THROW(plane_strain(5e9, 0.3, 0.0, 0.0), rubble::InputError);
  EXPECT_THROW(plane_strain(std::nan(""), 0.3, 0.0, 920.0), rubble::InputError);
}

TEST(CstGeometry, InverseAndAreaMatchTheReferenceCells) {
  rubble::Random rng(11);
  const TestMesh m = irregular_patch(rng);
  const CstGeometry g = precompute_cst(m.X, m.cells);
  ASSERT_EQ(g.num_cells(), 18);
  double total = 0.0;
  for (std::int32_t c = 0; c < g.num_cells(); ++c) {
    const std::int32_t* n = m.cells.data() + 3 * c;
    const Mat Dm = {m.X[2 * n[1]] - m.X[2 * n[0]], m.X[2 * n[2]] - m.X[2 * n[0]],
                    m.X[2 * n[1] + 1] - m.X[2 * n[0] + 1], m.X[2 * n[2] + 1] - m.X[2 * n[0] + 1]};
    const Mat I =
        mul({g.dm_inv[4 * c], g.dm_inv[4 * c + 1], g.dm_inv[4 * c + 2], g.dm_inv[4 * c + 3]}, Dm);
    // Dm^-1 Dm = I to round-off (the cells are well shaped: condition ~ 10).
    EXPECT_NEAR(I[0], 1.0, 1e-14);
    EXPECT_NEAR(I[1], 0.0, 1e-14);
    EXPECT_NEAR(I[2], 0.0, 1e-14);
    EXPECT_NEAR(I[3], 1.0, 1e-14);
    EXPECT_GT(g.area0[c], 0.0);
    total += g.area0[c];
  }
  // The cells tile the unit square.
  EXPECT_NEAR(total, 1.0, 1e-14);
}

// Patch test: x = Q (I + S) X is a uniform deformation with known polar
// decomposition (R = Q, U = I + S), so every cell must carry the Biot
// stress T = lambda tr(S) I + 2 mu S and the Cauchy stress
// Q T (I + S) Q^T / det(I + S), exactly; interior nodes must be in balance
// and boundary nodes must carry minus the consistent traction load.
TEST(CstPatch, UniformDeformationGivesExactStressAndBalancedInteriorNodes) {
  rubble::Random rng(2024);
  const TestMesh m = irregular_patch(rng);
  const CstGeometry g = precompute_cst(m.X, m.cells);
  const Mat S = {1.2e-3, -0.4e-3, -0.4e-3, -0.7e-3};
  const Mat U = {1.0 + S[0], S[1], S[2], 1.0 + S[3]};
  for (double theta : {0.0, 0.3, -2.0}) {
    const Mat Q = rotation(theta);
    const Mat F = mul(Q, U);
    const std::vector<double> x = map_points(m.X, F, {0, 0}, {0.7, -0.2});
    const std::vector<double> v(x.size(), 0.0);

    const double trS = S[0] + S[3];
    const Mat T = {ice.lambda * trS + 2 * ice.mu * S[0], 2 * ice.mu * S[1], 2 * ice.mu * S[2],
                   ice.lambda * trS + 2 * ice.mu * S[3]};
    const double J = U[0] * U[3] - U[1] * U[2];
    const Mat P = mul(Q, T);
    const Mat TU = mul(T, U);
    const Mat sigma = mul(mul(Q, TU), transpose(Q));
    const double scale = std::max(std::abs(T[0]), std::abs(T[3])); // ~ 1e7 Pa

    // Stress: round-off of E = U - I (about 1e-16 / 1e-3 relative) allows 1e-10.
    const std::vector<double> s = stresses(m, g, ice, x, v);
    for (std::int32_t c = 0; c < m.num_cells(); ++c) {
      EXPECT_NEAR(s[5 * c + 0], sigma[0] / J, 1e-10 * scale) << "cell " << c;
      EXPECT_NEAR(s[5 * c + 1], sigma[3] / J, 1e-10 * scale) << "cell " << c;
      EXPECT_NEAR(s[5 * c + 2], sigma[1] / J, 1e-10 * scale) << "cell " << c;
      EXPECT_NEAR(s[5 * c + 3], ice.lambda * trS / J, 1e-10 * scale) << "cell " << c;
    }

    // Node forces: interior ones vanish; boundary ones equal minus the
    // traction P N (reference normal N) lumped half to each end of each edge.
    std::vector<double> expected(x.size(), 0.0);
    const std::array<std::array<int, 2>, 4> side_step{{{1, 0}, {0, 1}, {-1, 0}, {0, -1}}};
    const std::array<std::array<double, 2>, 4> normal{{{0, -1}, {1, 0}, {0, 1}, {-1, 0}}};
    int i = 0, j = 0;
    for (int side = 0; side < 4; ++side)
      for (int k = 0; k < 3; ++k) {
        const int a = 4 * j + i;
        i += side_step[side][0];
        j += side_step[side][1];
        const int b = 4 * j + i;
        const double half = 0.5 / 3.0; // half the edge length
        for (int node : {a, b}) {
          expected[2 * node] -= half * (P[0] * normal[side][0] + P[1] * normal[side][1]);
          expected[2 * node + 1] -= half * (P[2] * normal[side][0] + P[3] * normal[side][1]);
        }
      }
    const std::vector<double> f = forces(m, g, ice, x, v);
    const double fscale = scale / 3.0; // stress x edge length [N/m]
    for (std::int32_t n = 0; n < m.num_nodes(); ++n) {
      EXPECT_NEAR(f[2 * n], expected[2 * n], 1e-10 * fscale) << "node " << n;
      EXPECT_NEAR(f[2 * n + 1], expected[2 * n + 1], 1e-10 * fscale) << "node " << n;
      if (patch_interior(n)) {
        EXPECT_EQ(expected[2 * n], 0.0);
        EXPECT_EQ(expected[2 * n + 1], 0.0);
      }
    }
  }
}

// Rigid motions leave U = I: no strain, no stress, no force, whatever the
// angle (the closed-form polar decomposition has no branch cut).
TEST(CstRigid, TranslationsAndRotationsGiveNoForceAndNoEnergy) {
  rubble::Random rng(7);
  const TestMesh m = irregular_patch(rng);
  const CstGeometry g = precompute_cst(m.X, m.cells);
  const double h = 1.0 / 3.0;
  const std::vector<double> v(m.X.size(), 0.0);
  for (double deg : {0.0, 30.0, 90.0, 180.0, 270.0, -135.0}) {
    const std::vector<double> x =
        map_points(m.X, rotation(deg * pi / 180.0), {0.3, 0.6}, {12.5, -3.25});
    const std::vector<double> f = forces(m, g, ice, x, v);
    // Round-off in F is ~1e-16 relative (coordinates ~ 10 m, edges ~ 0.3 m:
    // 1e-15 strain), so forces are ~ E h 1e-15; 1e-10 E h is a wide margin
    // that still catches any strain of 1e-10.
    EXPECT_LT(max_abs(f), 1e-10 * 5e9 * h) << deg << " degrees";
    // Energy is quadratic in the round-off strain: ~ E h^2 1e-30. 1e-24 E h^2
    // corresponds to a strain of 1e-12.
    EXPECT_LT(energy(m, g, ice, x), 1e-24 * 5e9 * h * h) << deg << " degrees";
  }
}

// Objectivity: rotating a strained, moving body by Q and adding a rigid spin
// rotates the forces (elastic and viscous) and the stress, and keeps the
// energy and the dissipation.
TEST(CstRigid, SuperposedRotationAndSpinRotateForcesAndStress) {
  rubble::Random rng(99);
  const TestMesh m = irregular_patch(rng);
  const CstGeometry g = precompute_cst(m.X, m.cells);
  const ElasticMaterial mat = plane_strain(5e9, 0.3, 1e3, 920.0);
  const std::array<ElasticMaterial, 1> mats{mat};
  const double h = 1.0 / 3.0;
  const std::vector<double> x = strained_state(m, rng, 1e-3, h, 0.4);
  std::vector<double> v(x.size());
  // Velocity differences ~ 1e3 m/s over 0.3 m: a viscous stress eta D
  // ~ 3e6 Pa, comparable to the elastic one (E 1e-3 = 5e6 Pa).
  for (double& a : v) a = rng.uniform(-1e3, 1e3);
  const std::vector<double> f = forces(m, g, mat, x, v);
  const std::vector<double> s = stresses(m, g, mat, x, v);
  const double w = energy(m, g, mat, x);
  const double p = cst_damping_power(g, m.cells, m.cell_material, mats, x, v);

  for (double deg : {30.0, 90.0, 180.0, 270.0}) {
    const Mat Q = rotation(deg * pi / 180.0);
    const std::array<double, 2> t{-4.0, 2.5};
    const std::vector<double> xr = map_points(x, Q, {0, 0}, t);
    // Rotating frame with angular velocity omega: v' = Q v + omega k x (x' - t).
    // omega = 2e3 rad/s gives spin velocities ~ 1e3 m/s, as large as v.
    const double omega = 2e3;
    std::vector<double> vr = rotate_vectors(v, Q);
    for (std::size_t n = 0; n < vr.size() / 2; ++n) {
      vr[2 * n] += -omega * (xr[2 * n + 1] - t[1]);
      vr[2 * n + 1] += omega * (xr[2 * n] - t[0]);
    }
    const std::vector<double> fr = forces(m, g, mat, xr, vr);
    const std::vector<double> fq = rotate_vectors(f, Q);
    const double fmax = max_abs(f);
    // Round-off: inputs ~ 1 m and 1e3 m/s, results ~ 1e-3 of them; 1e-10
    // relative leaves a margin of 1e3-1e4 over the observed 1e-13.
    for (std::size_t i = 0; i < f.size(); ++i)
      EXPECT_NEAR(fr[i], fq[i], 1e-10 * fmax) << deg << " degrees, dof " << i;
    EXPECT_NEAR(energy(m, g, mat, xr), w, 1e-10 * w);
    EXPECT_NEAR(cst_damping_power(g, m.cells, m.cell_material, mats, xr, vr), p, 1e-10 * p);
    const std::vector<double> sr = stresses(m, g, mat, xr, vr);
    for (std::int32_t c = 0; c < m.num_cells(); ++c) {
      const Mat sig = {s[5 * c], s[5 * c + 2], s[5 * c + 2], s[5 * c + 1]};
      const Mat sq = mul(mul(Q, sig), transpose(Q));
      const double smax = std::max({std::abs(s[5 * c]), std::abs(s[5 * c + 1]),
                                    std::abs(s[5 * c + 2]), std::abs(s[5 * c + 3])});
      EXPECT_NEAR(sr[5 * c], sq[0], 1e-10 * smax);
      EXPECT_NEAR(sr[5 * c + 1], sq[3], 1e-10 * smax);
      EXPECT_NEAR(sr[5 * c + 2], sq[1], 1e-10 * smax);
      EXPECT_NEAR(sr[5 * c + 3], s[5 * c + 3], 1e-10 * smax);
      EXPECT_NEAR(sr[5 * c + 4], s[5 * c + 4], 1e-10 * smax); // von Mises is invariant
    }
  }
}

// The elastic forces are minus the gradient of the strain energy (the
// formulation is hyperelastic). Checked by central differences at a state
// with 1 % strain and a large rotation, where a non-conservative
// co-rotational force would differ at first order in the strain.
TEST(CstEnergy, ForcesAreMinusTheEnergyGradient) {
  rubble::Random rng(5);
  const TestMesh m = irregular_patch(rng);
  const CstGeometry g = precompute_cst(m.X, m.cells);
  const double h = 1.0 / 3.0;
  std::vector<double> x = strained_state(m, rng, 1e-2, h, 1.1);
  const std::vector<double> v(x.size(), 0.0);
  const std::vector<double> f = forces(m, g, ice, x, v);
  const double fmax = max_abs(f);
  // delta = 1e-5 h: truncation (delta/h)^2 ~ 1e-10 and round-off
  // eps W / (delta f) ~ 1e-16 * 1e-2 / 1e-5 ~ 1e-13, both far below 1e-6.
  const double delta = 1e-5 * h;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double xi = x[i];
    x[i] = xi + delta;
    const double wp = energy(m, g, ice, x);
    x[i] = xi - delta;
    const double wm = energy(m, g, ice, x);
    x[i] = xi;
    EXPECT_NEAR(f[i], -(wp - wm) / (2.0 * delta), 1e-6 * fmax) << "dof " << i;
  }
}

// Newton's third law: the forces of each cell sum to zero, and so do their
// moments (the Cauchy stress is symmetric), for elastic and viscous parts.
TEST(CstEnergy, ForcesAndMomentsOfEachCellSumToZero) {
  rubble::Random rng(31);
  const ElasticMaterial mat = plane_strain(5e9, 0.3, 2e3, 920.0);
  const TestMesh m = irregular_patch(rng);
  const CstGeometry g = precompute_cst(m.X, m.cells);
  const std::vector<double> x = strained_state(m, rng, 2e-2, 1.0 / 3.0, 2.5);
  for (std::int32_t c = 0; c < m.num_cells(); ++c) {
    double xe[6], ve[6], fe[6];
    for (int a = 0; a < 3; ++a)
      for (int k = 0; k < 2; ++k) {
        xe[2 * a + k] = x[2 * m.cells[3 * c + a] + k] + 3.0; // off the origin
        ve[2 * a + k] = rng.uniform(-500.0, 500.0);
      }
    ASSERT_TRUE(cst_kernel(xe, ve, g.dm_inv.data() + 4 * c, g.area0[c], mat, fe));
    double fx = 0, fy = 0, mz = 0, fmax = 0, xmax = 0;
    for (int a = 0; a < 3; ++a) {
      fx += fe[2 * a];
      fy += fe[2 * a + 1];
      mz += xe[2 * a] * fe[2 * a + 1] - xe[2 * a + 1] * fe[2 * a];
      fmax = std::max({fmax, std::abs(fe[2 * a]), std::abs(fe[2 * a + 1])});
      xmax = std::max({xmax, std::abs(xe[2 * a]), std::abs(xe[2 * a + 1])});
    }
    ASSERT_GT(fmax, 0.0);
    // Round-off: sums of three terms of size fmax (moments fmax * xmax).
    EXPECT_NEAR(fx, 0.0, 1e-13 * fmax) << "cell " << c;
    EXPECT_NEAR(fy, 0.0, 1e-13 * fmax) << "cell " << c;
    EXPECT_NEAR(mz, 0.0, 1e-12 * fmax * xmax) << "cell " << c;
  }
}

// A purely viscous material isolates the damping term.
const ElasticMaterial viscous_only{0.0, 0.0, 1e4, 920.0};

// A rigid velocity field (translation plus spin) has D = 0: no viscous force,
// in any deformed state.
TEST(CstDamping, RigidVelocityFieldGivesNoViscousForce) {
  rubble::Random rng(17);
  const TestMesh m = irregular_patch(rng);
  const CstGeometry g = precompute_cst(m.X, m.cells);
  const std::vector<double> x = strained_state(m, rng, 5e-2, 1.0 / 3.0, 0.8);
  const double omega = 50.0; // rad/s
  std::vector<double> v(x.size());
  for (std::size_t n = 0; n < v.size() / 2; ++n) {
    v[2 * n] = 3.0 - omega * (x[2 * n + 1] - 0.2);
    v[2 * n + 1] = -1.0 + omega * (x[2 * n] - 0.4);
  }
  const std::vector<double> f = forces(m, g, viscous_only, x, v);
  // A spin not removed from L would give forces ~ eta omega h; round-off
  // leaves ~ 1e-15 of that.
  EXPECT_LT(max_abs(f), 1e-10 * viscous_only.eta * omega / 3.0);
  const std::array<ElasticMaterial, 1> mats{viscous_only};
  EXPECT_LT(cst_damping_power(g, m.cells, m.cell_material, mats, x, v),
            1e-20 * viscous_only.eta * omega * omega);
}

// v = L0 x, a uniform velocity gradient, gives sigma_v = eta sym(L0) in every
// cell of any deformed mesh; the dissipation A eta D:D equals the power the
// viscous forces take, -sum f.v.
TEST(CstDamping, UniformVelocityGradientGivesEtaD) {
  rubble::Random rng(23);
  const TestMesh m = irregular_patch(rng);
  const CstGeometry g = precompute_cst(m.X, m.cells);
  const std::array<ElasticMaterial, 1> mats{viscous_only};
  const std::vector<double> x = strained_state(m, rng, 5e-2, 1.0 / 3.0, -0.6);
  const Mat L0 = {2.0, 3.5, -1.5, -0.5}; // 1/s: stretching plus spin
  const Mat D0 = {2.0, 1.0, 1.0, -0.5};
  const std::vector<double> v = map_points(x, L0);
  const std::vector<double> s = stresses(m, g, viscous_only, x, v);
  const double eta = viscous_only.eta;
  for (std::int32_t c = 0; c < m.num_cells(); ++c) {
    // Round-off: F^-1 of a cell with condition ~ 10; 1e-12 of eta |D|.
    EXPECT_NEAR(s[5 * c], eta * D0[0], 1e-12 * eta * 2.0) << "cell " << c;
    EXPECT_NEAR(s[5 * c + 1], eta * D0[3], 1e-12 * eta * 2.0) << "cell " << c;
    EXPECT_NEAR(s[5 * c + 2], eta * D0[1], 1e-12 * eta * 2.0) << "cell " << c;
    EXPECT_NEAR(s[5 * c + 3], 0.0, 1e-12 * eta * 2.0) << "cell " << c;
  }
  // Current area of the mesh: sum of det(F) A0 by the shoelace formula.
  double area = 0.0;
  for (std::int32_t c = 0; c < m.num_cells(); ++c) {
    const std::int32_t* n = m.cells.data() + 3 * c;
    area += 0.5 * ((x[2 * n[1]] - x[2 * n[0]]) * (x[2 * n[2] + 1] - x[2 * n[0] + 1]) -
                   (x[2 * n[2]] - x[2 * n[0]]) * (x[2 * n[1] + 1] - x[2 * n[0] + 1]));
  }
  const double DD = D0[0] * D0[0] + D0[3] * D0[3] + 2 * D0[1] * D0[1];
  const double p = cst_damping_power(g, m.cells, m.cell_material, mats, x, v);
  EXPECT_NEAR(p, area * eta * DD, 1e-12 * p);
  const std::vector<double> f = forces(m, g, viscous_only, x, v);
  double fv = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) fv += f[i] * v[i];
  EXPECT_NEAR(-fv, p, 1e-12 * p);
}

TEST(CstMass, LumpedMassGivesEachNodeAThirdOfItsCells) {
  rubble::Random rng(3);
  const TestMesh m = irregular_patch(rng);
  const CstGeometry g = precompute_cst(m.X, m.cells);
  const std::array<ElasticMaterial, 1> mats{ice};
  const std::vector<double> mass = lumped_mass(g, m.cells, m.cell_material, mats, m.num_nodes());
  ASSERT_EQ(mass.size(), 16u);
  double total = 0.0;
  for (double a : mass) total += a;
  EXPECT_NEAR(total, ice.rho * 1.0, 1e-13 * ice.rho); // rho x unit square
  // Corner node 0 touches cells 0 and 1 (quad (0,0) is cut along 0-5);
  // corner node 3 only cell 4 (quad (2,0) is cut along 2-7).
  EXPECT_NEAR(mass[0], ice.rho * (g.area0[0] + g.area0[1]) / 3.0, 1e-15 * ice.rho);
  EXPECT_NEAR(mass[3], ice.rho * g.area0[4] / 3.0, 1e-15 * ice.rho);
}

// ---------------------------------------------------------------------------
// Stable time step

TEST(CstStableStep, EquilateralAndRightTrianglesMatchTheHandFormula) {
  const double a = 0.1;
  const std::vector<double> X = {
      0, 0, a,        0, 0.5 * a, 0.5 * std::sqrt(3.0) * a, // equilateral
      1, 0, 1 + 0.03, 0, 1,       0.04};                    // right, legs 3,4 cm
  const std::vector<std::int32_t> cells = {0, 1, 2, 3, 4, 5};
  const std::vector<std::int32_t> cell_material = {0, 0};
  const double cp = p_wave_speed(ice);
  const double h_eq = 0.5 * std::sqrt(3.0) * a, h_right = 0.03 * 0.04 / 0.05;
  {
    const std::array<ElasticMaterial, 1> mats{ice};
    const StableStep s = cst_stable_step(X, cells, cell_material, mats);
    EXPECT_EQ(s.cell, 1); // h = 2.4 cm < 8.7 cm
    EXPECT_NEAR(s.dt, h_right / cp, 1e-14 * s.dt);
    const StableStep s0 =
        cst_stable_step(X, std::span(cells).first(3), std::span(cell_material).first(1), mats);
    EXPECT_EQ(s0.cell, 0);
    EXPECT_NEAR(s0.dt, h_eq / cp, 1e-14 * s0.dt);
  }
  {
    // Damping ratio xi = 0.75 in the right triangle: factor sqrt(1 + xi^2) - xi = 0.5.
    ElasticMaterial damped = ice;
    damped.eta = 0.75 * ice.rho * cp * h_right;
    const std::array<ElasticMaterial, 1> mats{damped};
    const StableStep s = cst_stable_step(X, cells, cell_material, mats);
    EXPECT_EQ(s.cell, 1);
    EXPECT_NEAR(s.dt, 0.5 * h_right / cp, 1e-14 * s.dt);
  }
  const StableStep none = cst_stable_step({}, {}, {}, {});
  EXPECT_EQ(none.cell, -1);
  EXPECT_TRUE(std::isinf(none.dt));
}

/// Stiffness matrix (linearised at x = X) of the dofs `dofs` of a mesh, by
/// central differences of the force pass. The forces are linear in the
/// displacement to O(strain^2), so a perturbation of 1e-7 h gives K to ~1e-7.
Eigen::MatrixXd stiffness(const TestMesh& m, const CstGeometry& g, const ElasticMaterial& mat,
                          const std::vector<int>& dofs, double h) {
  const int n = static_cast<int>(dofs.size());
  Eigen::MatrixXd K(n, n);
  std::vector<double> x = m.X;
  const std::vector<double> v(x.size(), 0.0);
  const double delta = 1e-7 * h;
  for (int j = 0; j < n; ++j) {
    x[dofs[j]] = m.X[dofs[j]] + delta;
    const std::vector<double> fp = forces(m, g, mat, x, v);
    x[dofs[j]] = m.X[dofs[j]] - delta;
    const std::vector<double> fm = forces(m, g, mat, x, v);
    x[dofs[j]] = m.X[dofs[j]];
    for (int i = 0; i < n; ++i) K(i, j) = -(fp[dofs[i]] - fm[dofs[i]]) / (2.0 * delta);
  }
  return 0.5 * (K + K.transpose());
}

/// Largest circular frequency of M^-1 K, M the lumped mass of the dofs.
double max_frequency(const Eigen::MatrixXd& K, const std::vector<double>& mass,
                     const std::vector<int>& dofs) {
  const int n = static_cast<int>(dofs.size());
  Eigen::VectorXd s(n);
  for (int i = 0; i < n; ++i) s(i) = 1.0 / std::sqrt(mass[dofs[i] / 2]);
  const Eigen::MatrixXd A = s.asDiagonal() * K * s.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A, Eigen::EigenvaluesOnly);
  return std::sqrt(eig.eigenvalues().maxCoeff());
}

// How the estimate h_min / c_p relates to the exact limit 2 / omega_max of a
// single free element with lumped mass, which by the element eigenvalue
// bound (Irons) bounds the limit of any mesh of such elements, and is
// reached by a one-cell body. The estimate is NOT below it: the uniform
// dilatation of an equilateral triangle (u_a = alpha (X_a - centroid)) has
// omega^2 = 9 (lambda + mu) / (rho h^2), so 2 / omega = (2/3)
// sqrt((lambda + 2 mu) / (lambda + mu)) h / c_p, 0.79 h / c_p at nu = 0.3 and
// 2/3 h / c_p as nu -> 0.5. Over all shapes and nu the ratio stays >= 2/3
// (slivers give sqrt(2/3)): the stepper's safety factor must not exceed 2/3.
TEST(CstStableStep, ExactLimitOfSingleElementsIsAtLeastTwoThirdsOfTheEstimate) {
  rubble::Random rng(4);
  std::vector<std::vector<double>> shapes = {
      {0, 0, 1, 0, 0.5, 0.5 * std::sqrt(3.0)}, // equilateral
      {0, 0, 1, 0, 0, 1},                      // right isosceles
      {0, 0, 1, 0, 0, 3},                      // right, 1:3
      {0, 0, 1, 0, 0.8, 0.3},                  // obtuse
      {0, 0, 1, 0, 1.0, 0.01},                 // sliver
  };
  for (int k = 0; k < 20; ++k)
    shapes.push_back({0, 0, 1, 0, rng.uniform(-2.0, 3.0), std::exp(rng.uniform(-5.0, 1.0))});
  const std::vector<int> dofs = {0, 1, 2, 3, 4, 5};
  for (double nu : {-0.9, 0.0, 0.3, 0.45, 0.499}) {
    const ElasticMaterial mat = plane_strain(5e9, nu, 0.0, 920.0);
    const std::array<ElasticMaterial, 1> mats{mat};
    for (std::size_t k = 0; k < shapes.size(); ++k) {
      TestMesh m;
      m.X = shapes[k];
      m.cells = {0, 1, 2};
      m.cell_material = {0};
      const CstGeometry g = precompute_cst(m.X, m.cells);
      const std::vector<double> mass = lumped_mass(g, m.cells, m.cell_material, mats, 3);
      const double exact = 2.0 / max_frequency(stiffness(m, g, mat, dofs, 1.0), mass, dofs);
      const double estimate = cst_stable_step(m.X, m.cells, m.cell_material, mats).dt;
      // K is exact to ~1e-7 (see stiffness), hence the 1e-6 allowance.
      EXPECT_GE(exact, (2.0 / 3.0) * estimate * (1.0 - 1e-6)) << "nu " << nu << ", shape " << k;
      if (k == 0 && nu >= 0.25) { // the breathing mode is the highest one
        const double ratio =
            (2.0 / 3.0) * std::sqrt((mat.lambda + 2 * mat.mu) / (mat.lambda + mat.mu));
        EXPECT_NEAR(exact, ratio * estimate, 1e-6 * exact) << "nu " << nu;
      }
    }
  }
}

/// Leapfrog (central difference) on the x dofs of a bar whose nodes are all
/// on lateral rollers (y fixed). Returns the kinetic energy per step.
/// prescribed(n) true holds node n at velocity v0 in x (from the start).
struct BarRun {
  std::vector<double> kinetic;  // at each half step
  std::vector<double> modified; // 1/2 v- M v+ + W(x): conserved by leapfrog
  std::vector<double> x, v;
};

template <typename Prescribed, typename Observer>
BarRun run_bar(const TestMesh& m, const CstGeometry& g, const ElasticMaterial& mat, double dt,
               int steps, std::vector<double> v, Prescribed prescribed, Observer observe) {
  const std::array<ElasticMaterial, 1> mats{mat};
  const std::vector<double> mass = lumped_mass(g, m.cells, m.cell_material, mats, m.num_nodes());
  BarRun r;
  r.x = m.X;
  std::vector<double> f(r.x.size());
  for (int step = 0; step < steps; ++step) {
    std::fill(f.begin(), f.end(), 0.0);
    const std::int32_t bad = cst_internal_forces(g, m.cells, m.cell_material, mats, r.x, v, f);
    if (bad >= 0) break; // blown up
    const double w = cst_strain_energy(g, m.cells, m.cell_material, mats, r.x);
    double vmv = 0.0, ke = 0.0;
    for (std::int32_t n = 0; n < m.num_nodes(); ++n) {
      const double vm = v[2 * n];
      if (!prescribed(n)) v[2 * n] += dt * f[2 * n] / mass[n];
      v[2 * n + 1] = 0.0; // rollers
      vmv += 0.5 * mass[n] * vm * v[2 * n];
      ke += 0.5 * mass[n] * v[2 * n] * v[2 * n];
    }
    r.modified.push_back(vmv + w);
    r.kinetic.push_back(ke);
    for (std::size_t i = 0; i < r.x.size(); ++i) r.x[i] += dt * v[i];
    observe(step, v);
  }
  r.v = std::move(v);
  return r;
}

// Stability in practice: a bar on rollers (a 1D chain of CST strips) run at
// 0.9 of the element estimate keeps its energy; run 5 % above its exact
// limit 2 / omega_max (from the assembled K), it blows up. The exact limit of
// this mesh is 1.21 times the estimate: h_min is the altitude on the
// diagonal, dx / sqrt(2), while the highest mode with the y dofs held mixes
// the uniaxial (limit dx / c_p) and shear coupling of the cell pairs.
TEST(CstStableStep, BarIsStableBelowTheLimitAndBlowsUpAbove) {
  const int nx = 20;
  const double dx = 0.05;
  const TestMesh m = structured(nx, 1, dx, dx);
  const CstGeometry g = precompute_cst(m.X, m.cells);
  const std::array<ElasticMaterial, 1> mats{ice};
  const std::vector<double> mass = lumped_mass(g, m.cells, m.cell_material, mats, m.num_nodes());
  std::vector<int> dofs;
  for (std::int32_t n = 0; n < m.num_nodes(); ++n) dofs.push_back(2 * n);
  const double dt_exact = 2.0 / max_frequency(stiffness(m, g, ice, dofs, dx), mass, dofs);
  const double dt_crit = cst_stable_step(m.X, m.cells, m.cell_material, mats).dt;
  EXPECT_LE(dt_crit, dt_exact);
  // Small random velocities (1 cm/s: strain ~ v / c_p ~ 4e-6) excite every
  // mode in the linear regime, yet far above round-off (1e-16 / 4e-6).
  rubble::Random rng(8);
  std::vector<double> v0(m.X.size(), 0.0);
  for (std::int32_t n = 0; n < m.num_nodes(); ++n) v0[2 * n] = rng.uniform(-1e-2, 1e-2);
  const auto free = [](std::int32_t) { return false; };
  const auto none = [](int, const std::vector<double>&) {};

  const BarRun stable = run_bar(m, g, ice, 0.9 * dt_crit, 3000, v0, free, none);
  ASSERT_EQ(stable.modified.size(), 3000u);
  const double e0 = stable.modified.front();
  double emin = e0, emax = e0;
  for (double e : stable.modified) emin = std::min(emin, e), emax = std::max(emax, e);
  // Leapfrog conserves the modified energy of a linear system exactly; the
  // co-rotational nonlinearity, relative size ~ strain ~ 4e-6, leaves ~2e-6.
  // An unstable mode would grow without bound.
  EXPECT_LT(emax - emin, 1e-4 * e0);

  const BarRun unstable = run_bar(m, g, ice, 1.05 * dt_exact, 300, v0, free, none);
  // The highest mode grows by |g| = 1.6 per step at omega dt = 2.1: a factor
  // 1e60 over 300 steps; 1e6 is reached in a few dozen steps.
  EXPECT_GT(unstable.kinetic.back(), 1e6 * unstable.kinetic.front());
}

// ---------------------------------------------------------------------------
// Elastic P-wave in uniaxial strain: all nodes on lateral rollers, a step
// velocity v0 at x = 0. The half-amplitude front must reach a station at
// x_s after x_s / c_p, c_p = sqrt((lambda + 2 mu) / rho). (A triangle whose
// volumetric term acts as 2 lambda runs 19 % fast at nu = 0.3.)
TEST(CstWave, PWaveFrontTravelsAtTheUniaxialStrainSpeed) {
  const int nx = 200, ny = 2;
  const double length = 2.0, dx = length / nx;
  const TestMesh m = structured(nx, ny, dx, dx);
  const CstGeometry g = precompute_cst(m.X, m.cells);
  const std::array<ElasticMaterial, 1> mats{ice};
  const double cp = p_wave_speed(ice);
  const double dt = 0.5 * cst_stable_step(m.X, m.cells, m.cell_material, mats).dt;
  const double v0 = 1e-4 * cp; // strain 1e-4: small
  const int station = 150;     // column at x_s = 0.75 L, ahead of any reflection
  const double x_s = station * dx;
  const int steps = static_cast<int>(1.0 * length / cp / dt); // reflection back at 1.25 L / c_p
  std::vector<double> v(m.X.size(), 0.0);
  const auto at_x0 = [nx](std::int32_t n) { return n % (nx + 1) == 0; };
  for (std::int32_t n = 0; n < m.num_nodes(); ++n)
    if (at_x0(n)) v[2 * n] = v0;
  double previous = 0.0, arrival = -1.0;
  const auto observe = [&](int step, const std::vector<double>& vel) {
    if (arrival >= 0.0) return;
    double mean = 0.0;
    for (int j = 0; j <= ny; ++j) mean += vel[2 * (j * (nx + 1) + station)];
    mean /= ny + 1;
    // vel is v at t = (step + 1/2) dt; interpolate the crossing of v0 / 2.
    if (mean >= 0.5 * v0) {
      const double t = (step + 0.5) * dt;
      arrival = t - dt * (mean - 0.5 * v0) / (mean - previous);
    }
    previous = mean;
  };
  run_bar(m, g, ice, dt, steps, v, at_x0, observe);
  ASSERT_GT(arrival, 0.0) << "the front did not reach the station";
  // 2 %: dispersion of the discrete chain spreads the front over a few
  // cells (Airy-type) and the time discretisation adds O(dt); the
  // half-amplitude point arrives 0.7 % late at 150 cells. The 2-lambda
  // error (arrival 16 % early, a wave 19 % fast) is far outside.
  EXPECT_NEAR(arrival / (x_s / cp), 1.0, 0.02)
      << "arrival " << arrival << " s, expected " << x_s / cp << " s";
}

// ---------------------------------------------------------------------------
// Degenerate and inverted cells

TEST(CstInversion, PrecomputeRefusesDegenerateAndClockwiseCells) {
  const std::vector<double> X = {0, 0, 1, 0, 0, 1, 2, 0, 1, 1};
  // cell 0 fine; cell 1 collinear (0, 1, 3); cell 2 clockwise (0, 2, 1)
  for (const auto& [cells, id, what] :
       {std::tuple{std::vector<std::int32_t>{0, 1, 2, 0, 1, 3}, "cell 1 ", "degenerate"},
        std::tuple{std::vector<std::int32_t>{0, 1, 2, 1, 4, 2, 0, 2, 1}, "cell 2 ", "inverted"}}) {
    try {
      precompute_cst(X, cells);
      ADD_FAILURE() << "no error for " << id;
    } catch (const rubble::InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(id), std::string::npos) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
      EXPECT_NE(msg.find("(1, 0)"), std::string::npos) << msg; // coordinates named
    }
  }
  // A sliver of aspect ratio 1e12 is degenerate to round-off.
  EXPECT_THROW(precompute_cst(std::vector<double>{0, 0, 1, 0, 0.5, 1e-12},
                              std::vector<std::int32_t>{0, 1, 2}),
               rubble::InputError);
  EXPECT_NO_THROW(precompute_cst(std::vector<double>{0, 0, 1, 0, 0.5, 1e-6},
                                 std::vector<std::int32_t>{0, 1, 2}));
  EXPECT_THROW(precompute_cst(X, std::vector<std::int32_t>{0, 1, 7}), rubble::InputError);
  EXPECT_THROW(precompute_cst(X, std::vector<std::int32_t>{0, 1}), rubble::InputError);
}

TEST(CstInversion, PassReportsTheFirstInvertedCell) {
  rubble::Random rng(41);
  const TestMesh m = irregular_patch(rng);
  const CstGeometry g = precompute_cst(m.X, m.cells);
  const std::vector<double> v(m.X.size(), 0.0);
  std::int32_t bad = 0;
  forces(m, g, ice, m.X, v, &bad);
  EXPECT_EQ(bad, -1);
  // Push interior node 5 (grid (1,1)) through the opposite side of its cells.
  std::vector<double> x = m.X;
  x[2 * 5] += 0.6;
  x[2 * 5 + 1] += 0.6;
  std::int32_t first = -1, count = 0;
  for (std::int32_t c = 0; c < m.num_cells(); ++c) {
    const std::int32_t* n = m.cells.data() + 3 * c;
    const double a2 = (x[2 * n[1]] - x[2 * n[0]]) * (x[2 * n[2] + 1] - x[2 * n[0] + 1]) -
                      (x[2 * n[2]] - x[2 * n[0]]) * (x[2 * n[1] + 1] - x[2 * n[0] + 1]);
    if (a2 <= 0.0) {
      if (first < 0) first = c;
      ++count;
    }
  }
  ASSERT_GE(count, 1);
  const std::vector<double> f = forces(m, g, ice, x, v, &bad);
  EXPECT_EQ(bad, first);
  for (double a : f) EXPECT_TRUE(std::isfinite(a));
  // The subset pass reports only cells of its subset.
  const std::array<ElasticMaterial, 1> mats{ice};
  std::vector<std::int32_t> others, inverted_only = {first};
  for (std::int32_t c = 0; c < m.num_cells(); ++c) {
    const std::int32_t* n = m.cells.data() + 3 * c;
    const double a2 = (x[2 * n[1]] - x[2 * n[0]]) * (x[2 * n[2] + 1] - x[2 * n[0] + 1]) -
                      (x[2 * n[2]] - x[2 * n[0]]) * (x[2 * n[1] + 1] - x[2 * n[0] + 1]);
    if (a2 > 0.0) others.push_back(c);
  }
  std::vector<double> fs(x.size(), 0.0);
  EXPECT_EQ(cst_internal_forces(g, m.cells, m.cell_material, mats, others, x, v, fs), -1);
  EXPECT_EQ(cst_internal_forces(g, m.cells, m.cell_material, mats, inverted_only, x, v, fs), first);
  // NaN coordinates count as inverted (a blow-up is reported, not hidden).
  x[0] = std::nan("");
  forces(m, g, ice, x, v, &bad);
  EXPECT_EQ(bad, 0);
}

// The subset pass over all cells equals the whole-mesh pass.
TEST(CstPass, SubsetOfAllCellsEqualsTheWholePass) {
  rubble::Random rng(77);
  const TestMesh m = irregular_patch(rng);
  const CstGeometry g = precompute_cst(m.X, m.cells);
  const ElasticMaterial mat = plane_strain(5e9, 0.3, 1e3, 920.0);
  const std::array<ElasticMaterial, 2> mats{ice, mat};
  TestMesh m2 = m;
  for (std::int32_t c = 0; c < m.num_cells(); ++c) m2.cell_material[c] = c % 2;
  const std::vector<double> x = strained_state(m, rng, 1e-3, 1.0 / 3.0, 0.2);
  std::vector<double> v(x.size());
  for (double& a : v) a = rng.uniform(-1.0, 1.0);
  std::vector<std::int32_t> all(m.num_cells());
  for (std::int32_t c = 0; c < m.num_cells(); ++c) all[c] = m.num_cells() - 1 - c; // reversed
  std::vector<double> f1(x.size(), 0.0), f2(x.size(), 0.0);
  cst_internal_forces(g, m2.cells, m2.cell_material, mats, x, v, f1);
  cst_internal_forces(g, m2.cells, m2.cell_material, mats, all, x, v, f2);
  const double fmax = max_abs(f1);
  // Only the order of summation differs.
  for (std::size_t i = 0; i < f1.size(); ++i) EXPECT_NEAR(f1[i], f2[i], 1e-13 * fmax);
}

// The passes that return the viscous dissipation from the force kernel's
// own terms (the step's one pass over the cells) and the unscattered pass
// of the threaded step agree with the separate cst_damping_power and with
// the scattered forces: the same sums in another order (1e-12).
TEST(CstPass, DissipationFromTheForcePassAndUnscatteredForces) {
  rubble::Random rng(31);
  const TestMesh m = irregular_patch(rng);
  const CstGeometry g = precompute_cst(m.X, m.cells);
  const std::array<ElasticMaterial, 1> mats{plane_strain(5e9, 0.3, 1e3, 920.0)};
  const std::vector<double> x = strained_state(m, rng, 1e-3, 1.0 / 3.0, 0.3);
  std::vector<double> v(x.size());
  for (double& a : v) a = rng.uniform(-10.0, 10.0);
  std::vector<std::int32_t> all(m.num_cells());
  for (std::int32_t c = 0; c < m.num_cells(); ++c) all[c] = c;
  const double p = cst_damping_power(g, m.cells, m.cell_material, mats, x, v);
  ASSERT_GT(p, 0.0);
  std::vector<double> f(x.size(), 0.0);
  double p1 = 0;
  EXPECT_EQ(cst_internal_forces(g, m.cells, m.cell_material, mats, all, x, v, f, &p1), -1);
  EXPECT_NEAR(p1, p, 1e-12 * p);
  std::vector<double> fe(6 * all.size(), 0.0), fs(x.size(), 0.0);
  double p2 = 0;
  EXPECT_EQ(cst_element_forces(g, m.cells, m.cell_material, mats, all, 0, all.size(), x, v,
                               fe.data(), &p2),
            -1);
  EXPECT_NEAR(p2, p, 1e-12 * p);
  for (std::size_t i = 0; i < all.size(); ++i)
    for (int a = 0; a < 3; ++a)
      for (int d = 0; d < 2; ++d) fs[2 * m.cells[3 * all[i] + a] + d] += fe[6 * i + 2 * a + d];
  const double fmax = max_abs(f);
  for (std::size_t i = 0; i < f.size(); ++i) EXPECT_NEAR(fs[i], f[i], 1e-12 * fmax) << i;
}

} // namespace
