// Tests of the rigid block's mass properties (rubble/rigid/mass3d.h) against
// closed forms: cuboids split in several ways, a moved and rotated cuboid, a
// sheared prism (parallelepiped), a regular tetrahedron, and the principal
// frame of degenerate inertias (cube, square slab, regular tetrahedron).
//
// Tolerance: every quantity is a sum of a few dozen exactly integrated
// polynomial terms, so it agrees with its closed form to a small multiple of
// the double precision epsilon (2.2e-16); 1e-13 relative (of the largest
// entry) leaves room for the sums, not for any approximation.

#include "rubble/common/error.h"
#include "rubble/rigid/mass3d.h"
#include "rubble/rigid/rotation3d.h"
#include "tests/support3d/blocks3d.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

namespace {

using rubble::rigid::mass_properties;
using rubble::rigid::principal_axes;
using Mat = std::array<double, 9>;

constexpr double tol = 1e-13;

double max_abs(const Mat& m) {
  double r = 0;
  for (double v : m) r = std::max(r, std::abs(v));
  return r;
}

Mat mul(const Mat& a, const Mat& b) {
  Mat c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return c;
}
Mat transpose(const Mat& a) {
  Mat t;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t[3 * i + j] = a[3 * j + i];
  return t;
}
double det(const Mat& a) {
  return a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
         a[2] * (a[3] * a[7] - a[4] * a[6]);
}

void expect_matrix_near(const Mat& a, const Mat& b, double rel) {
  const double scale = std::max(max_abs(a), max_abs(b));
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(a[i], b[i], rel * scale) << "entry " << i;
}

/// R^T R = 1 and det R = +1, and R diag(moments) R^T = inertia.
void expect_principal_frame(const Mat& inertia, double rel) {
  const auto pa = principal_axes(inertia);
  const Mat& r = pa.axes;
  expect_matrix_near(mul(transpose(r), r), {1, 0, 0, 0, 1, 0, 0, 0, 1}, 1e-15 * 4);
  EXPECT_NEAR(det(r), 1.0, 1e-15 * 4);
  EXPECT_LE(pa.moments[0], pa.moments[1]);
  EXPECT_LE(pa.moments[1], pa.moments[2]);
  const Mat d = {pa.moments[0], 0, 0, 0, pa.moments[1], 0, 0, 0, pa.moments[2]};
  expect_matrix_near(mul(mul(r, d), transpose(r)), inertia, rel);
}

Mat cuboid_inertia(double m, double a, double b, double c) {
  return {m / 12 * (b * b + c * c), 0, 0, 0, m / 12 * (a * a + c * c), 0, 0, 0,
          m / 12 * (a * a + b * b)};
}

TEST(Mass3D, CuboidIsExactForEverySplit) {
  const double a = 1.0, b = 0.6, c = 0.2, rho = 917;
  const double m = rho * a * b * c;
  struct Case {
    int split, nx, ny, nz;
  };
  for (const Case& k :
       {Case{5, 1, 1, 1}, Case{6, 1, 1, 1}, Case{6, 3, 2, 2}, Case{5, 3, 2, 2}, Case{5, 4, 3, 1}}) {
    SCOPED_TRACE(testing::Message()
                 << k.split << " tets per cell, " << k.nx << "x" << k.ny << "x" << k.nz);
    const auto blk = rubble::test3d::cuboid(a, b, c, k.split, k.nx, k.ny, k.nz);
    EXPECT_EQ(blk.tets.size() / 4, static_cast<std::size_t>(k.split * k.nx * k.ny * k.nz));
    const auto mp = mass_properties(blk.nodes, blk.tets, rho);
    EXPECT_NEAR(mp.volume, a * b * c, tol * a * b * c);
    EXPECT_NEAR(mp.mass, m, tol * m);
    EXPECT_NEAR(mp.centre[0], a / 2, tol);
    EXPECT_NEAR(mp.centre[1], b / 2, tol);
    EXPECT_NEAR(mp.centre[2], c / 2, tol);
    expect_matrix_near(mp.inertia, cuboid_inertia(m, a, b, c), tol);
    const auto pa = principal_axes(mp.inertia);
    EXPECT_NEAR(pa.moments[0], m / 12 * (b * b + c * c), tol * m);
    EXPECT_NEAR(pa.moments[2], m / 12 * (a * a + b * b), tol * m);
    expect_principal_frame(mp.inertia, tol);
  }
}

TEST(Mass3D, MovedAndRotatedCuboid) {
  // The cuboid centred at the origin, rotated by R and moved far from the
  // origin (digits are not lost: the second moment is taken about the centre).
  const double a = 0.8, b = 0.5, c = 0.3, rho = 900;
  const double m = rho * a * b * c;
  auto blk = rubble::test3d::cuboid(a, b, c, 6, 2, 2, 1);
  const auto q = rubble::rigid::quat_normalized({0.9, 0.2, -0.3, 0.25});
  const Mat r = rubble::rigid::rotation_matrix(q);
  const std::array<double, 3> t = {1234.5, -678.25, 42.0};
  rubble::test3d::move(blk, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {-a / 2, -b / 2, -c / 2});
  rubble::test3d::move(blk, r, t);
  const auto mp = mass_properties(blk.nodes, blk.tets, rho);
  EXPECT_NEAR(mp.mass, m, tol * m);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(mp.centre[d], t[d], tol * 1e4);
  const Mat expected = mul(mul(r, cuboid_inertia(m, a, b, c)), transpose(r));
  // Node coordinates of order 1e3 carry absolute round-off 1e-13 m, a
  // relative 3e-13 of the block size: the inertia agrees to a few 1e-13.
  expect_matrix_near(mp.inertia, expected, 2e-12);
  // The principal axes are R's columns up to sign, moments ascending as a, b, c
  // order them (I_1 about the long axis a).
  const auto pa = principal_axes(mp.inertia);
  for (int j = 0; j < 3; ++j) {
    double dotp = 0;
    for (int d = 0; d < 3; ++d) dotp += pa.axes[3 * d + j] * r[3 * d + j];
    EXPECT_NEAR(std::abs(dotp), 1.0, 1e-11) << "axis " << j;
  }
  expect_principal_frame(mp.inertia, 2e-12);
}

TEST(Mass3D, ShearedPrism) {
  // The parallelepiped spanned by A, B, C from a corner (a cuboid under an
  // affine map, 6 tetrahedra per cell): with y = alpha A + beta B + gamma C,
  // alpha, beta, gamma uniform in [-1/2, 1/2], the second moment about the
  // centre is rho V / 12 (A A^T + B B^T + C C^T), V = A . (B x C).
  const std::array<double, 9> abc = {0.7, 0.0,  0.0,  0.25, 0.5,
                                     0.0, 0.15, -0.1, 0.3}; // rows A, B, C
  const Mat map = transpose(abc);                           // columns A, B, C
  auto blk = rubble::test3d::cuboid(1, 1, 1, 6, 2, 1, 2);
  rubble::test3d::move(blk, map, {0.3, -0.2, 0.1});
  const double rho = 1000, vol = det(abc), m = rho * vol;
  const auto mp = mass_properties(blk.nodes, blk.tets, rho);
  EXPECT_NEAR(mp.volume, vol, tol * vol);
  Mat s{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) s[3 * i + j] += m / 12 * abc[3 * k + i] * abc[3 * k + j];
  const double tr = s[0] + s[4] + s[8];
  Mat expected;
  for (int i = 0; i < 9; ++i) expected[i] = (i % 4 == 0 ? tr : 0.0) - s[i];
  expect_matrix_near(mp.inertia, expected, tol);
  for (int d = 0; d < 3; ++d) {
    const double c = (d == 0   ? 0.3
                      : d == 1 ? -0.2
                               : 0.1) +
                     0.5 * (abc[d] + abc[3 + d] + abc[6 + d]);
    EXPECT_NEAR(mp.centre[d], c, tol);
  }
  expect_principal_frame(mp.inertia, tol);
}

TEST(Mass3D, RegularTetrahedron) {
  // Edge e: V = e^3 / (6 sqrt 2), inertia m e^2 / 20 about every axis
  // through the centroid (isotropic: a triply degenerate frame).
  const double e = 0.4, rho = 917;
  const double s = e / (2 * std::sqrt(2.0)); // vertices (+-s, +-s, +-s) with even signs
  auto blk = rubble::test3d::tetrahedron({s, s, s, s, -s, -s, -s, s, -s, -s, -s, s});
  rubble::test3d::move(blk, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {2.0, 3.0, -1.0});
  const double vol = e * e * e / (6 * std::sqrt(2.0)), m = rho * vol;
  const auto mp = mass_properties(blk.nodes, blk.tets, rho);
  EXPECT_NEAR(mp.volume, vol, tol * vol);
  EXPECT_NEAR(mp.centre[0], 2.0, tol * 4);
  EXPECT_NEAR(mp.centre[1], 3.0, tol * 4);
  EXPECT_NEAR(mp.centre[2], -1.0, tol * 4);
  const double i0 = m * e * e / 20;
  expect_matrix_near(mp.inertia, {i0, 0, 0, 0, i0, 0, 0, 0, i0}, 1e-12);
  expect_principal_frame(mp.inertia, 1e-12);
}

TEST(Mass3D, DegenerateInertiaGivesRightHandedOrthonormalFrame) {
  // A cube (triple moment), a square slab (double moment), both rotated so
  // that the tensor is not diagonal, and exactly diagonal ones.
  const auto q = rubble::rigid::quat_normalized({0.3, -0.5, 0.7, 0.1});
  const Mat r = rubble::rigid::rotation_matrix(q);
  for (const std::array<double, 3> dims :
       {std::array<double, 3>{0.5, 0.5, 0.5}, {0.4, 0.4, 0.1}, {0.4, 0.1, 0.4}}) {
    for (bool rotated : {false, true}) {
      SCOPED_TRACE(testing::Message() << dims[0] << " x " << dims[1] << " x " << dims[2]
                                      << (rotated ? " rotated" : ""));
      auto blk = rubble::test3d::cuboid(dims[0], dims[1], dims[2], 5, 2, 2, 2);
      if (rotated) rubble::test3d::move(blk, r, {0.1, 0.2, 0.3});
      const auto mp = mass_properties(blk.nodes, blk.tets, 917);
      expect_principal_frame(mp.inertia, tol);
    }
  }
  // Exactly isotropic and exactly axially symmetric tensors.
  expect_principal_frame({2, 0, 0, 0, 2, 0, 0, 0, 2}, tol);
  expect_principal_frame({1, 0, 0, 0, 3, 0, 0, 0, 3}, tol);
  expect_principal_frame({3, 0, 0, 0, 1, 0, 0, 0, 3}, tol);
}

TEST(Mass3D, RefusesBadInput) {
  auto blk = rubble::test3d::cuboid(1, 1, 1, 6);
  // An inverted tetrahedron.
  std::vector<int> bad = blk.tets;
  std::swap(bad[4], bad[5]);
  EXPECT_THROW(mass_properties(blk.nodes, bad, 917), rubble::InputError);
  // A flat one.
  std::vector<double> flat = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  EXPECT_THROW(mass_properties(flat, std::vector<int>{0, 1, 2, 3}, 917), rubble::InputError);
  // A node index out of range, a non-positive density, empty meshes.
  bad = blk.tets;
  bad[0] = 99;
  EXPECT_THROW(mass_properties(blk.nodes, bad, 917), rubble::InputError);
  EXPECT_THROW(mass_properties(blk.nodes, blk.tets, 0), rubble::InputError);
  EXPECT_THROW(mass_properties({}, blk.tets, 917), rubble::InputError);
  EXPECT_THROW(mass_properties(blk.nodes, {}, 917), rubble::InputError);
}

} // namespace
