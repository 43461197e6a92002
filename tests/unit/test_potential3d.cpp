// Tests of the 3D tetrahedral potential contact (rubble/contact/potential3d.h):
// hand-computed units, zero outside, the clipped integrals against CGAL's
// exact clipping and against brute-force quadrature, continuity, the pair's
// force and torque as minus the gradient of its energy, the energy and
// overlap volume against exact cell-by-cell volume integration (CGAL),
// action and reaction, invariance under rigid motions, and the stiffness
// and depth of a face contact.

#include "rubble/common/random.h"
#include "rubble/contact/potential3d.h"
#include "rubble/rigid/rotation3d.h"
#include "tests/support3d/blocks3d.h"
#include "tests/support3d/cgal_oracle3d.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

/// A value for RecordProperty, in scientific notation.
std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

using rubble::contact::BodyPairResult;
using rubble::contact::RigidMeshView;
using rubble::contact::tri_tet;
using rubble::contact::TriTetResult;
using rubble::test3d::Block;
using Tri = std::array<double, 9>;
using Tet = std::array<double, 12>;
using V3 = std::array<double, 3>;

constexpr double s_pen = 1e6; // penalty [Pa] of the tests

double norm3(const double* v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

TriTetResult unit(const Tri& tri, const Tet& tet, const V3& origin = {0, 0, 0}) {
  TriTetResult r;
  tri_tet(tri, tet, origin, s_pen, r);
  return r;
}

// The target tetrahedron of the hand-computed cases: its face 3 (opposite
// vertex 3) is z = 0 with height H = 1.5 over it, and
// lambda_1 = x/2, lambda_2 = y/2, lambda_3 = z/H, lambda_0 = 1 - x/2 - y/2 - z/H.
constexpr double H = 1.5;
const Tet hand_tet = {0, 0, 0, 2, 0, 0, 0, 2, 0, 0, 0, H};

TEST(Potential3D, TriangleInsideOneSubTetrahedronHandComputed) {
  // Vertices in sub-tetrahedron 3 (lambda_3 the smallest at each), where
  // phi = 4 z / H: phi = 0.2, 0.4, 0.2.
  const Tri tri = {0.6, 0.6, 0.075, 0.8, 0.6, 0.15, 0.6, 0.8, 0.075};
  // e1 = (0.2, 0, 0.075), e2 = (0, 0.2, 0), N = e1 x e2 = (-0.015, 0, 0.04),
  // |T| = |N| / 2; Phi = |T| (0.2 + 0.4 + 0.2) / 3; force = -s Phi N / |N|
  // = -s (0.4 / 3) N = s (0.002, 0, -0.016/3); point = sum (phi_i + sum phi)
  // x_i / (4 sum phi) = (1.0 x_0 + 1.2 x_1 + 1.0 x_2) / 3.2.
  const double nn = std::sqrt(0.015 * 0.015 + 0.04 * 0.04), area = nn / 2;
  const TriTetResult r = unit(tri, hand_tet, {0.5, 0.5, 0.375});
  EXPECT_EQ(r.pieces, 1);
  EXPECT_NEAR(r.area, area, 1e-15);
  EXPECT_NEAR(r.phi_area, area * 0.8 / 3, 1e-15);
  EXPECT_NEAR(r.force[0], s_pen * 0.002, 1e-15 * s_pen);
  EXPECT_NEAR(r.force[1], 0.0, 1e-15 * s_pen);
  EXPECT_NEAR(r.force[2], -s_pen * 0.016 / 3, 1e-15 * s_pen);
  EXPECT_NEAR(r.point[0], 0.675, 1e-15);
  EXPECT_NEAR(r.point[1], 0.6625, 1e-15);
  EXPECT_NEAR(r.point[2], 0.103125, 1e-15);
  EXPECT_NEAR(r.phi_max, 0.4, 1e-15);
  EXPECT_NEAR(r.depth, 0.15, 1e-15); // z of the deepest vertex: lambda_3 H
  // With o = g = (0.5, 0.5, 0.375): (x_0 - g) . N = -0.0135, so
  // energy = s [(-0.0135 / |N|) Phi / 4 + (-0.0135 / |N|) |T| / 6]
  //        = s (-0.0135 * 0.8 / 24 - 0.0135 / 12), volume = -0.0135 / 6 / 3... / |N| |T|.
  EXPECT_NEAR(r.energy, -s_pen * (0.0135 * 0.8 / 24 + 0.0135 / 12), 1e-15 * s_pen);
  EXPECT_NEAR(r.volume, -0.0135 / 6, 1e-16);
  // The other orientation of the triangle: the same loads, the force reversed.
  const Tri flipped = {tri[0], tri[1], tri[2], tri[6], tri[7], tri[8], tri[3], tri[4], tri[5]};
  const TriTetResult f = unit(flipped, hand_tet, {0.5, 0.5, 0.375});
  EXPECT_NEAR(f.phi_area, r.phi_area, 1e-16);
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(f.force[d], -r.force[d], 1e-15 * s_pen);
    EXPECT_NEAR(f.point[d], r.point[d], 1e-15);
  }
}

/// The rigid-mesh view of a block, its torque centre the centroid of its
/// nodes (any point will do for the tests).
RigidMeshView view(const Block& b) {
  RigidMeshView v{b.nodes, b.surface, b.tets, {0, 0, 0}};
  const double n = static_cast<double>(b.nodes.size() / 3);
  for (std::size_t i = 0; i < b.nodes.size(); ++i) v.centre[i % 3] += b.nodes[i] / n;
  return v;
}

BodyPairResult pair(const Block& a, const Block& b) {
  const RigidMeshView va = view(a), vb = view(b);
  const V3 o = {0.5 * (va.centre[0] + vb.centre[0]), 0.5 * (va.centre[1] + vb.centre[1]),
                0.5 * (va.centre[2] + vb.centre[2])};
  return rubble::contact::body_pair_contact(va, vb, o, s_pen);
}

TEST(Potential3D, ClosedContactorInsideOneSubTetrahedron) {
  // A small tetrahedron C wholly inside sub-tetrahedron 3 of t: phi_t = 4 z / H
  // on all of C, t's faces do not reach into C, so exactly
  //   E = s (int_C phi_t dV + int_C phi_C dV) = s V (4 z_c / H + 1/4),
  //   f_C = -s V grad phi_t = -s V (0, 0, 4 / H), no torque about C's centroid,
  //   |C cap t| = V (from C's faces alone).
  const Block c = rubble::test3d::tetrahedron(
      {0.6, 0.6, 0.05, 0.8, 0.6, 0.05, 0.6, 0.8, 0.05, 0.65, 0.65, 0.2});
  const Block t = rubble::test3d::tetrahedron(hand_tet);
  const double v = 0.2 * 0.2 * 0.15 / 6, zc = (3 * 0.05 + 0.2) / 4;
  const BodyPairResult r = pair(c, t);
  EXPECT_NEAR(r.volume, v, 1e-17);
  EXPECT_NEAR(r.energy, s_pen * v * (4 * zc / H + 0.25), 1e-15 * s_pen * v);
  EXPECT_NEAR(r.force[0], 0.0, 1e-15 * s_pen * v);
  EXPECT_NEAR(r.force[1], 0.0, 1e-15 * s_pen * v);
  EXPECT_NEAR(r.force[2], -s_pen * v * 4 / H, 1e-14 * s_pen * v);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(r.torque_a[d], 0.0, 1e-14 * s_pen * v);
  EXPECT_EQ(r.units, 4); // C's four faces in t; none of t's faces in C
}

TEST(Potential3D, OutsideOrTouchingGivesZero) {
  TriTetResult r;
  const V3 o = {0, 0, 0};
  auto expect_zero = [&](const Tri& tri) {
    EXPECT_FALSE(tri_tet(tri, hand_tet, o, s_pen, r));
    EXPECT_EQ(r.phi_area, 0.0);
    EXPECT_EQ(r.area, 0.0);
    EXPECT_EQ(r.energy, 0.0);
    EXPECT_EQ(r.force[0], 0.0);
    EXPECT_EQ(r.force[2], 0.0);
    EXPECT_EQ(r.pieces, 0);
  };
  // Far away; below the face z = 0; beyond the slanted face 0.
  expect_zero({5, 5, 5, 6, 5, 5, 5, 6, 5});
  expect_zero({0.2, 0.2, -0.1, 0.8, 0.2, -0.1, 0.2, 0.8, -0.05});
  expect_zero({1.9, 1.9, 0.1, 1.5, 2.5, 0.2, 2.5, 1.5, 0.3});
  // Just outside the edge between faces 3 and 0: the first vertex is inside
  // face 0's plane, the second inside face 3's, so no face plane separates;
  // lambda_3 >= 0 and lambda_0 >= 0 have no common point on the triangle
  // and the clipping empties it.
  expect_zero({1, 0.5, -0.1, 1.3, 1.3, 0.1, 1.6, 0.9, -0.02});
  // Degenerate triangle; inverted tetrahedron.
  expect_zero({0.5, 0.5, 0.1, 0.6, 0.6, 0.1, 0.7, 0.7, 0.1});
  const Tet inverted = {2, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0, H};
  EXPECT_FALSE(
      tri_tet(Tri{0.6, 0.6, 0.075, 0.8, 0.6, 0.15, 0.6, 0.8, 0.075}, inverted, o, s_pen, r));
  // Lying on the face z = 0, where phi = 0: no load, and its area (0.18 of
  // it inside the face) counts half in the volume share.
  EXPECT_TRUE(
      tri_tet(Tri{0.2, 0.2, 0, 0.8, 0.2, 0, 0.2, 0.8, 0}, hand_tet, V3{0, 0, -1}, s_pen, r));
  EXPECT_TRUE(r.coplanar);
  EXPECT_EQ(r.phi_area, 0.0);
  EXPECT_EQ(r.force[2], 0.0);
  EXPECT_NEAR(r.area, 0.18, 1e-15);
  EXPECT_NEAR(r.volume, 0.5 * 1.0 * 0.18 / 3, 1e-16); // (x_T - o).n = 1
  EXPECT_NEAR(r.energy, s_pen * 0.5 * 0.18 / 6, 1e-16 * s_pen);
}

// ---------------------------------------------------------------------------
// Random poses.

Tet random_tet(rubble::Random& rng, double size) {
  for (;;) {
    Tet t;
    for (double& x : t) x = rng.uniform(-size, size);
    const double a[3] = {t[3] - t[0], t[4] - t[1], t[5] - t[2]};
    const double b[3] = {t[6] - t[0], t[7] - t[1], t[8] - t[2]};
    const double c[3] = {t[9] - t[0], t[10] - t[1], t[11] - t[2]};
    double v6 = a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
                a[2] * (b[0] * c[1] - b[1] * c[0]);
    if (v6 < 0) {
      for (int d = 0; d < 3; ++d) std::swap(t[3 + d], t[6 + d]);
      v6 = -v6;
    }
    // Reasonable shapes only (the volume at least a tenth of a cube of side size).
    if (v6 / 6 > 0.1 * size * size * size) return t;
  }
}

Tri random_triangle(rubble::Random& rng, double size) {
  Tri t;
  for (double& x : t) x = rng.uniform(-1.2 * size, 1.2 * size);
  return t;
}

TEST(Potential3D, ClippedIntegralsMatchCgalExactClipping) {
  // CGAL clips the triangle by each centroid sub-tetrahedron in exact
  // rational arithmetic (its own Sutherland-Hodgman on exact planes) and
  // phi_t is integrated exactly on the pieces. The kernel must agree to
  // round-off: 1e-12 of the triangle's area (areas and Phi), of area times
  // size (moments); its round-off is a few 1e-16 per operation over ~100
  // operations.
  rubble::Random rng(20240622);
  int overlapping = 0, multi_piece = 0;
  for (int n = 0; n < 300; ++n) {
    const Tet t = random_tet(rng, 1.0);
    const Tri tri = random_triangle(rng, 1.0);
    const auto ex = rubble::test_oracle::tri_tet_exact(tri.data(), t.data());
    const TriTetResult r = unit(tri, t);
    const double ta = 0.5 * [&] {
      const double e1[3] = {tri[3] - tri[0], tri[4] - tri[1], tri[5] - tri[2]};
      const double e2[3] = {tri[6] - tri[0], tri[7] - tri[1], tri[8] - tri[2]};
      const double c[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                           e1[0] * e2[1] - e1[1] * e2[0]};
      return norm3(c);
    }();
    SCOPED_TRACE(testing::Message() << "pose " << n);
    EXPECT_NEAR(r.area, ex.area, 1e-12 * ta);
    EXPECT_NEAR(r.phi_area, ex.phi_area, 1e-12 * ta);
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(r.phi_area * r.point[d], ex.phi_moment[d], 1e-12 * ta);
    if (ex.area > 0) ++overlapping;
    if (r.pieces >= 2) ++multi_piece;
  }
  // The poses exercise the clipping: many overlap, many span sub-tetrahedra.
  EXPECT_GT(overlapping, 60);
  EXPECT_GT(multi_piece, 30);
  RecordProperty("overlapping", overlapping);
  RecordProperty("multi_piece", multi_piece);
}

/// Phi and its first moment by brute force: T split into 4^levels similar
/// triangles, midpoint rule of max(0, 4 min lambda) (continuous, piecewise
/// linear: the error is O(h^2) from the triangles its kinks cross), lambda
/// from the inverse of t's edge matrix (not the kernel's face normals).
std::array<double, 4> brute_force(const Tri& tri, const Tet& t, int levels) {
  const double m[3][3] = {{t[3] - t[0], t[6] - t[0], t[9] - t[0]},
                          {t[4] - t[1], t[7] - t[1], t[10] - t[1]},
                          {t[5] - t[2], t[8] - t[2], t[11] - t[2]}};
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  double inv[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const int i1 = (j + 1) % 3, i2 = (j + 2) % 3, j1 = (i + 1) % 3, j2 = (i + 2) % 3;
      inv[i][j] = (m[i1][j1] * m[i2][j2] - m[i1][j2] * m[i2][j1]) / det;
    }
  auto phi = [&](const double* x) {
    const double r[3] = {x[0] - t[0], x[1] - t[1], x[2] - t[2]};
    double l[4], sum = 0;
    for (int i = 0; i < 3; ++i) {
      l[i + 1] = inv[i][0] * r[0] + inv[i][1] * r[1] + inv[i][2] * r[2];
      sum += l[i + 1];
    }
    l[0] = 1 - sum;
    return std::max(0.0, 4 * std::min({l[0], l[1], l[2], l[3]}));
  };
  const double e1[3] = {tri[3] - tri[0], tri[4] - tri[1], tri[5] - tri[2]};
  const double e2[3] = {tri[6] - tri[0], tri[7] - tri[1], tri[8] - tri[2]};
  const double c[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                       e1[0] * e2[1] - e1[1] * e2[0]};
  const int n = 1 << levels;
  const double da = 0.5 * norm3(c) / (double(n) * n);
  std::array<double, 4> out{}; // Phi, moment x y z
  for (int i = 0; i < n; ++i)
    for (int j = 0; i + j < n; ++j)
      for (int up = 0; up < 2; ++up) {
        if (up && i + j + 1 >= n) continue;
        // The small triangle's centroid in (u, v).
        const double u = (up ? i + 2.0 / 3 : i + 1.0 / 3) / n,
                     v = (up ? j + 2.0 / 3 : j + 1.0 / 3) / n;
        double x[3];
        for (int d = 0; d < 3; ++d) x[d] = tri[d] + u * e1[d] + v * e2[d];
        const double f = phi(x) * da;
        out[0] += f;
        for (int d = 0; d < 3; ++d) out[1 + d] += f * x[d];
      }
  return out;
}

TEST(Potential3D, ClippedIntegralsMatchBruteForceQuadrature) {
  // An oracle sharing nothing with the kernel or CGAL: 4^8 = 65536 midpoint
  // cells per triangle; the kinks of phi put O(h^2) ~ 2e-5 relative error
  // into Phi, tolerance 2e-4 of the triangle area (moments likewise).
  rubble::Random rng(7);
  int checked = 0;
  while (checked < 12) {
    const Tet t = random_tet(rng, 1.0);
    const Tri tri = random_triangle(rng, 0.8);
    const TriTetResult r = unit(tri, t);
    if (r.pieces < 2) continue; // poses that cross sub-tetrahedra
    ++checked;
    const auto bf = brute_force(tri, t, 8);
    const double e1[3] = {tri[3] - tri[0], tri[4] - tri[1], tri[5] - tri[2]};
    const double e2[3] = {tri[6] - tri[0], tri[7] - tri[1], tri[8] - tri[2]};
    const double c[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                         e1[0] * e2[1] - e1[1] * e2[0]};
    const double ta = 0.5 * norm3(c);
    EXPECT_NEAR(r.phi_area, bf[0], 2e-4 * ta);
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(r.phi_area * r.point[d], bf[1 + d], 2e-4 * ta);
  }
}

TEST(Potential3D, LoadsAreContinuousAsTheTriangleMoves) {
  // A triangle swept through the tetrahedron along a line, crossing its
  // faces and the sub-tetrahedra's planes: Phi (so the force) and the area
  // are Lipschitz in the position. A jump would make the largest increment
  // over a sample step independent of the step; continuity makes it shrink
  // with the step: at a tenth of the step, the largest increment per unit
  // length may not grow (beyond 1.5 times, the kinks' second differences).
  const Tet t = {0, 0, 0, 2, 0, 0, 0.3, 1.8, 0, 0.6, 0.7, 1.7};
  const Tri tri0 = {-0.9, 0.2, 0.1, -0.2, 0.5, 1.1, -0.5, 1.4, 0.4};
  const double w[3] = {2.5, 0.3, 0.2}; // sweep direction, over s in [0, 1]
  auto sweep = [&](int n) {
    double worst_phi = 0, worst_area = 0, prev_phi = 0, prev_area = 0;
    int loaded = 0;
    for (int i = 0; i <= n; ++i) {
      const double s = double(i) / n;
      Tri tri = tri0;
      for (int k = 0; k < 3; ++k)
        for (int d = 0; d < 3; ++d) tri[3 * k + d] += s * w[d];
      const TriTetResult r = unit(tri, t);
      if (r.phi_area > 0) ++loaded;
      if (i > 0) {
        worst_phi = std::max(worst_phi, std::abs(r.phi_area - prev_phi) * n);
        worst_area = std::max(worst_area, std::abs(r.area - prev_area) * n);
      }
      prev_phi = r.phi_area;
      prev_area = r.area;
    }
    EXPECT_GT(loaded, n / 4);
    return std::array<double, 2>{worst_phi, worst_area};
  };
  const auto coarse = sweep(2000), fine = sweep(20000);
  EXPECT_GT(coarse[0], 0.0);
  EXPECT_LT(fine[0], 1.5 * coarse[0]);
  EXPECT_LT(fine[1], 1.5 * coarse[1]);
}

// ---------------------------------------------------------------------------
// Pairs of blocks.

/// Two blocks in a random overlapping pose: b is a random tetrahedron or a
/// cuboid; both rotated and placed so that they overlap partly.
struct PairPose {
  Block a, b;
};

PairPose random_pair(rubble::Random& rng, int kind, int b_cells = 2) {
  PairPose p;
  auto rot = [&] {
    const rubble::rigid::Quat q =
        rubble::rigid::quat_normalized({rng.normal(), rng.normal(), rng.normal(), rng.normal()});
    return rubble::rigid::rotation_matrix(q);
  };
  if (kind == 0) {
    p.a = rubble::test3d::tetrahedron(random_tet(rng, 0.5));
    p.b = rubble::test3d::tetrahedron(random_tet(rng, 0.5));
  } else {
    p.a = rubble::test3d::cuboid(0.6, 0.4, 0.3, 6, 1, 1, 1);
    p.b = rubble::test3d::cuboid(0.5, 0.5, 0.2, 5, b_cells, 1, 1);
  }
  rubble::test3d::move(p.a, rot(), {0, 0, 0});
  const V3 shift = {rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)};
  rubble::test3d::move(p.b, rot(), shift);
  return p;
}

TEST(Potential3D, PairForceAndTorqueAreMinusTheEnergyGradient) {
  // E_AB from the energy shares of all units; f_A and the torque on A about
  // its centre against central differences of E under a rigid translation
  // and rotation of A (step 1e-5 of the block size). E is piecewise cubic in
  // the translation with continuous first derivative, so the difference
  // errs by (step/size)^2 ~ 1e-10 and round-off by 1e-16 E / step ~ 1e-11
  // of |f|: tolerance 1e-6 relative to the largest component (poses in
  // general position; a kink within the step would show as 1e-5).
  rubble::Random rng(99);
  int checked = 0;
  double worst_f = 0, worst_t = 0;
  for (int n = 0; checked < 16 && n < 200; ++n) {
    const int kind = n % 2;
    PairPose pp = random_pair(rng, kind);
    const BodyPairResult r0 = pair(pp.a, pp.b);
    if (r0.volume < 1e-4 || r0.units < 6) continue;
    ++checked;
    SCOPED_TRACE(testing::Message() << "pose " << n << " kind " << kind);
    const double h = 1e-5 * 0.5;
    const V3 ca = view(pp.a).centre;
    double fd_f[3], fd_t[3];
    for (int d = 0; d < 3; ++d) {
      V3 step = {0, 0, 0};
      step[d] = h;
      Block ap = pp.a, am = pp.a;
      rubble::test3d::move(ap, {1, 0, 0, 0, 1, 0, 0, 0, 1}, step);
      step[d] = -h;
      rubble::test3d::move(am, {1, 0, 0, 0, 1, 0, 0, 0, 1}, step);
      // The volume reference point must be common to the pair, not to the
      // pose: any point, as the sum over both orderings does not depend on
      // it; pair() takes the mean of the centres, which moves with A by h/2.
      fd_f[d] = -(pair(ap, pp.b).energy - pair(am, pp.b).energy) / (2 * h);
      V3 axis = {0, 0, 0};
      axis[d] = 1;
      const double ang = h / 0.5;
      Block rp = pp.a, rm = pp.a;
      rubble::test3d::rotate_about(
          rp, rubble::rigid::rotation_matrix(rubble::rigid::quat_from_axis_angle(axis, ang)), ca);
      rubble::test3d::rotate_about(
          rm, rubble::rigid::rotation_matrix(rubble::rigid::quat_from_axis_angle(axis, -ang)), ca);
      fd_t[d] = -(pair(rp, pp.b).energy - pair(rm, pp.b).energy) / (2 * ang);
    }
    const double fs =
        std::max({std::abs(r0.force[0]), std::abs(r0.force[1]), std::abs(r0.force[2])});
    const double ts =
        std::max({std::abs(r0.torque_a[0]), std::abs(r0.torque_a[1]), std::abs(r0.torque_a[2])});
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(r0.force[d], fd_f[d], 1e-6 * fs) << "force " << d;
      EXPECT_NEAR(r0.torque_a[d], fd_t[d], 1e-6 * std::max(ts, 0.1 * fs)) << "torque " << d;
      worst_f = std::max(worst_f, std::abs(r0.force[d] - fd_f[d]) / fs);
      worst_t = std::max(worst_t, std::abs(r0.torque_a[d] - fd_t[d]) / std::max(ts, 0.1 * fs));
    }
  }
  EXPECT_EQ(checked, 16);
  RecordProperty("worst_force_rel", sci(worst_f));
  RecordProperty("worst_torque_rel", sci(worst_t));
}

TEST(Potential3D, PairEnergyAndVolumeMatchExactCellIntegration) {
  // E_AB = s sum_{a, b} int_{a cap b} (phi_a + phi_b) dV and |A cap B| by
  // the oracle: every cell S^a_j cap S^b_k, bounded by CGAL's exact
  // clippings of the sub-tetrahedra's faces, integrated as a volume (not as
  // the kernel's boundary form). The kernel's energy cancels terms of the
  // order of s |T| size against each other, so it is held to 1e-12 of
  // s (overlap volume + size^3 / 100) and the volume to 1e-12 of size^3
  // (both measured near 1e-15 relative).
  rubble::Random rng(3);
  int checked = 0;
  double worst_v = 0, worst_e = 0;
  for (int n = 0; checked < 6 && n < 100; ++n) {
    const int kind = n % 2;
    PairPose pp = random_pair(rng, kind, 1); // 6 x 5 tetrahedra: the oracle is slow

    const BodyPairResult r = pair(pp.a, pp.b);
    if (r.volume < 1e-4) continue;
    ++checked;
    SCOPED_TRACE(testing::Message() << "pose " << n << " kind " << kind);
    double vol = 0, e = 0;
    for (std::size_t i = 0; i < pp.a.tets.size(); i += 4)
      for (std::size_t j = 0; j < pp.b.tets.size(); j += 4) {
        double ta[12], tb[12];
        for (int k = 0; k < 4; ++k)
          for (int d = 0; d < 3; ++d) {
            ta[3 * k + d] = pp.a.nodes[3 * pp.a.tets[i + k] + d];
            tb[3 * k + d] = pp.b.nodes[3 * pp.b.tets[j + k] + d];
          }
        const auto ex = rubble::test_oracle::tet_tet_exact(ta, tb);
        vol += ex.volume;
        e += s_pen * (ex.phi_a + ex.phi_b);
      }
    const double size3 = 0.125;
    EXPECT_NEAR(r.volume, vol, 1e-12 * size3);
    EXPECT_NEAR(r.energy, e, 1e-12 * s_pen * (vol + size3 / 100));
    EXPECT_GT(e, 0.0);
    worst_v = std::max(worst_v, std::abs(r.volume - vol) / vol);
    worst_e = std::max(worst_e, std::abs(r.energy - e) / e);
  }
  EXPECT_EQ(checked, 6);
  RecordProperty("worst_volume_rel", sci(worst_v));
  RecordProperty("worst_energy_rel", sci(worst_e));
}

TEST(Potential3D, ActionReactionAndVolumeOriginIndependence) {
  // Every unit's reaction acts at the unit's point, so the moments about any
  // common point balance: tau_A + tau_B + (c_A - c_B) x f_A = 0 to round-off.
  // The pair's volume and energy do not depend on the reference point o.
  rubble::Random rng(5);
  int checked = 0;
  for (int n = 0; checked < 10 && n < 100; ++n) {
    PairPose pp = random_pair(rng, n % 2);
    const RigidMeshView va = view(pp.a), vb = view(pp.b);
    const BodyPairResult r = rubble::contact::body_pair_contact(va, vb, V3{0, 0, 0}, s_pen);
    if (r.volume < 1e-4) continue;
    ++checked;
    const double dc[3] = {va.centre[0] - vb.centre[0], va.centre[1] - vb.centre[1],
                          va.centre[2] - vb.centre[2]};
    const double m[3] = {dc[1] * r.force[2] - dc[2] * r.force[1],
                         dc[2] * r.force[0] - dc[0] * r.force[2],
                         dc[0] * r.force[1] - dc[1] * r.force[0]};
    const double scale = norm3(r.force) * 0.5;
    for (int d = 0; d < 3; ++d)
      EXPECT_NEAR(r.torque_a[d] + r.torque_b[d] + m[d], 0.0, 1e-13 * scale);
    for (const V3& o : {V3{0.3, -0.2, 0.1}, V3{2.0, 1.0, -3.0}}) {
      const BodyPairResult r2 = rubble::contact::body_pair_contact(va, vb, o, s_pen);
      EXPECT_NEAR(r2.volume, r.volume, 1e-13 * 10);
      EXPECT_NEAR(r2.energy, r.energy, 1e-13 * 10 * s_pen);
      for (int d = 0; d < 3; ++d) EXPECT_EQ(r2.force[d], r.force[d]);
    }
  }
  EXPECT_EQ(checked, 10);
}

TEST(Potential3D, InvariantUnderARigidMotionOfTheWholePair) {
  // Moving both blocks (and o) by x -> R x + t turns the force, torques and
  // point with R and leaves the scalars: to round-off of coordinates of
  // order |t| = 100 m, 1e-11 relative.
  rubble::Random rng(11);
  int checked = 0;
  for (int n = 0; checked < 6 && n < 100; ++n) {
    PairPose pp = random_pair(rng, n % 2);
    const BodyPairResult r = pair(pp.a, pp.b);
    if (r.volume < 1e-4) continue;
    ++checked;
    const auto rm =
        rubble::rigid::rotation_matrix(rubble::rigid::quat_normalized({0.4, -0.7, 0.2, 0.5}));
    const V3 t = {100.0, -40.0, 75.0};
    Block a2 = pp.a, b2 = pp.b;
    rubble::test3d::move(a2, rm, t);
    rubble::test3d::move(b2, rm, t);
    const BodyPairResult r2 = pair(a2, b2);
    auto turned = [&](const double* v, int d) {
      return rm[3 * d] * v[0] + rm[3 * d + 1] * v[1] + rm[3 * d + 2] * v[2];
    };
    const double fs = norm3(r.force), ts = std::max(norm3(r.torque_a), 0.1 * fs);
    EXPECT_NEAR(r2.energy, r.energy, 1e-11 * s_pen * 0.125);
    EXPECT_NEAR(r2.volume, r.volume, 1e-11 * 0.125);
    EXPECT_NEAR(r2.phi_area, r.phi_area, 1e-11);
    EXPECT_EQ(r2.units, r.units);
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(r2.force[d], turned(r.force, d), 1e-11 * fs);
      EXPECT_NEAR(r2.torque_a[d], turned(r.torque_a, d), 1e-11 * ts);
      EXPECT_NEAR(r2.torque_b[d], turned(r.torque_b, d), 1e-11 * ts);
      EXPECT_NEAR(r2.point[d], turned(r.point, d) + t[d], 1e-11 * 100);
    }
  }
  EXPECT_EQ(checked, 6);
}

TEST(Potential3D, FaceContactStiffnessPeakAndDepth) {
  // A triangle covering the face z = 0 of hand_tet, parallel to it at depth
  // d: where lambda_3 is the smallest, phi = 4 d / H, so the pressure is
  // s phi = (4 s / H) d (stiffness per area 4 s / h); near the other faces
  // phi is smaller, over a strip of width O(d): Phi / (4 d |face| / H) = 1
  // - O(d / H).
  const double face = 2.0; // |face 3| = 2 x 2 / 2
  for (double d : {1e-3, 1e-4}) {
    const Tri tri = {-1, -1, d, 4, -1, d, -1, 4, d};
    const TriTetResult r = unit(tri, hand_tet);
    const double ratio = r.phi_area / (4 * d / H * face);
    EXPECT_LT(ratio, 1.0);
    EXPECT_GT(ratio, 1.0 - 20 * d / H);
    // depth: lambda h in the acting sub-tetrahedron, largest where sub-
    // tetrahedra 1 and 2 (h = 2) meet sub-tetrahedron 3: lambda = d / H there.
    EXPECT_NEAR(r.depth, 2 * d / H, 1e-15);
    EXPECT_NEAR(r.phi_max, 4 * d / H, 1e-14);
    EXPECT_NEAR(rubble::contact::face_stiffness(s_pen, H) * d * face, -r.force[2] / ratio,
                1e-9 * s_pen * d);
  }
  // The peak: the plane through the centroid (depth H/4) reaches phi = 1
  // there; at depth H/8, phi_max = 1/2 (the run's stop criterion).
  for (double frac : {0.25, 0.125}) {
    const double d = frac * H;
    const Tri tri = {-1, -1, d, 4, -1, d, -1, 4, d};
    const TriTetResult r = unit(tri, hand_tet);
    EXPECT_NEAR(r.phi_max, 4 * frac, 1e-14);
    EXPECT_NEAR(r.depth, 2 * frac, 1e-14);
  }
  const auto h = rubble::contact::tet_heights(hand_tet);
  EXPECT_NEAR(h[3], H, 1e-15);
  EXPECT_NEAR(h[1], 2.0, 1e-15);
  EXPECT_NEAR(h[2], 2.0, 1e-15);
  // Face 0 (x/2 + y/2 + z/H = 1): h_0 = 1 / |grad lambda_0|.
  EXPECT_NEAR(h[0], 1.0 / std::sqrt(0.25 + 0.25 + 1 / (H * H)), 1e-15);
}

TEST(Potential3D, StackedCubesOverlapVolumeAndForce) {
  // Cube B pressed into cube A face-on by d, offset sideways by 0.3: the
  // overlap is the slab of 0.7 x 1 x d (exact; the cubes' faces y = 0 and
  // y = 1 are flush, coplanar with equal normals, and count once), the
  // force on A is mostly along -z (the meshes' splits are not symmetric: the
  // x and y components are small, not zero).
  const double d = 0.01;
  Block a = rubble::test3d::cuboid(1, 1, 1, 6);
  Block b = rubble::test3d::cuboid(1, 1, 1, 5);
  rubble::test3d::move(b, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {0.3, 0, 1 - d});
  const BodyPairResult r = pair(a, b);
  EXPECT_NEAR(r.volume, 0.7 * d, 1e-14);
  EXPECT_LT(r.force[2], 0.0);
  EXPECT_LT(std::abs(r.force[0]), 0.1 * std::abs(r.force[2]));
  EXPECT_LT(std::abs(r.force[1]), 0.1 * std::abs(r.force[2]));
  // The tetrahedra on both faces have height h = 1 over them: each
  // ordering presses with at most (4 s / h) d over the 0.7 m^2 of overlap,
  // less in strips of width O(d) along the surface edges of the tetrahedra.
  const double bound = 2 * rubble::contact::face_stiffness(s_pen, 1.0) * d * 0.7;
  EXPECT_LT(-r.force[2], bound);
  EXPECT_GT(-r.force[2], (1 - 20 * d) * bound);
  RecordProperty("force_over_bound", sci(-r.force[2] / bound));
  EXPECT_GE(r.depth, d * (1 - 1e-12));
  EXPECT_LT(r.depth, 2 * d);
}

TEST(Potential3D, CoplanarFacesAreCountedConsistently) {
  // Faces in the plane of a face of the other block's tetrahedra lie where
  // that potential vanishes; their area counts half in the volume, so that
  // the exact coplanar pose gives the limit of the poses beside it.
  // (1) Cubes face on face, exactly touching: no overlap, no load.
  {
    Block a = rubble::test3d::cuboid(1, 1, 1, 6);
    Block b = rubble::test3d::cuboid(1, 1, 1, 5);
    rubble::test3d::move(b, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {0.3, 0.2, 1.0});
    const BodyPairResult r = pair(a, b);
    EXPECT_NEAR(r.volume, 0.0, 1e-15);
    EXPECT_NEAR(r.energy, 0.0, 1e-15 * s_pen);
    for (double f : r.force) EXPECT_EQ(f, 0.0);
  }
  // (2) A tetrahedron inside a cube with a face on the cube's interior
  // plane x = y (the faces of the 6-split's tetrahedra (0, 3, 7) and
  // (0, 4, 7)): the volume is the tetrahedron's, and the energy and volume
  // are continuous there (against the pose moved off the plane by 1e-10 m
  // either way: they change by O(1e-10) relative, the test allows 1e-8).
  {
    const Block a = rubble::test3d::cuboid(1, 1, 1, 6);
    const Tet tb = {0.2, 0.2, 0.3, 0.6, 0.6, 0.3, 0.4, 0.4, 0.7, 0.5, 0.3, 0.4};
    const Block b = rubble::test3d::tetrahedron(tb);
    const double vb = std::abs(rubble::test3d::volume6(b.nodes, b.tets.data())) / 6;
    const BodyPairResult r = pair(a, b);
    EXPECT_NEAR(r.volume, vb, 1e-15);
    for (double eps : {1e-10, -1e-10}) {
      Block b2 = b;
      rubble::test3d::move(b2, {1, 0, 0, 0, 1, 0, 0, 0, 1},
                           {eps / std::sqrt(2.0), -eps / std::sqrt(2.0), 0});
      const BodyPairResult r2 = pair(a, b2);
      EXPECT_NEAR(r2.volume, vb, 1e-15);
      EXPECT_NEAR(r2.energy, r.energy, 1e-8 * r.energy);
      for (int d = 0; d < 3; ++d) EXPECT_NEAR(r2.force[d], r.force[d], 1e-8 * norm3(r.force));
    }
  }
}

} // namespace
