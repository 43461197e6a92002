// Tests of the half-space kernel (rubble/contact/halfspace3d.h) and the
// pressure-drag kernel (rubble/loads/drag3d.h) against closed forms: the
// submerged volume, the depth integral and the buoyancy moment of a cuboid
// summed over its surface triangles, and the drag of a face moving into the
// water, of a spinning plate and of a partly submerged face.

#include "rubble/contact/halfspace3d.h"
#include "rubble/loads/drag3d.h"
#include "rubble/mesh/blocks3d.h"
#include "rubble/rigid/rotation3d.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

namespace {

using rubble::contact::halfspace_moments;
using rubble::contact::HalfspaceMoments;

struct Sums {
  double volume = 0, depth_volume = 0, force[3] = {0, 0, 0}, moment[3] = {0, 0, 0};
};

// Sums over a block's surface for a pressure of 1 per unit depth.
Sums surface_sums(const rubble::mesh::Block& b, const double* o, const double* n, const double* c) {
  Sums s;
  for (int t = 0; t < b.num_triangles(); ++t) {
    HalfspaceMoments m;
    const double* x0 = &b.nodes[3 * b.surface[3 * t]];
    const double* x1 = &b.nodes[3 * b.surface[3 * t + 1]];
    const double* x2 = &b.nodes[3 * b.surface[3 * t + 2]];
    if (!halfspace_moments(x0, x1, x2, o, n, m)) continue;
    const double nn = n[0] * m.normal[0] + n[1] * m.normal[1] + n[2] * m.normal[2];
    s.volume -= nn * m.d;
    s.depth_volume -= nn * m.d2 / 2;
    double arm[3];
    for (int d = 0; d < 3; ++d) {
      s.force[d] -= m.d * m.normal[d];
      arm[d] = m.dy[d] + (o[d] - c[d]) * m.d;
    }
    s.moment[0] -= arm[1] * m.normal[2] - arm[2] * m.normal[1];
    s.moment[1] -= arm[2] * m.normal[0] - arm[0] * m.normal[2];
    s.moment[2] -= arm[0] * m.normal[1] - arm[1] * m.normal[0];
  }
  return s;
}

// A cuboid a x b x c, half sunk (depth t of its bottom under z = 0): the
// volume a b t, int d dV = a b t^2 / 2, the force a b t up, and no moment
// about the point above the centre of buoyancy. Sums of exact integrals:
// to round-off (1e-13 of the scales).
TEST(Halfspace3D, CuboidSubmergedVolumeDepthAndForce) {
  for (int split : {5, 6}) {
    rubble::mesh::Block b = rubble::mesh::cuboid_block(1.0, 0.6, 0.2, split, 2, 2, 1);
    const double t = 0.13;
    rubble::mesh::move_block(b, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {-0.5, -0.3, -t});
    const double o[3] = {0, 0, 0}, n[3] = {0, 0, 1}, c[3] = {0, 0, 0.2 - t - 0.1};
    const Sums s = surface_sums(b, o, n, c);
    EXPECT_NEAR(s.volume, 0.6 * t, 1e-14);
    EXPECT_NEAR(s.depth_volume, 0.6 * t * t / 2, 1e-14);
    EXPECT_NEAR(s.force[0], 0, 1e-14);
    EXPECT_NEAR(s.force[1], 0, 1e-14);
    EXPECT_NEAR(s.force[2], 0.6 * t, 1e-14);
    // Moment about the centre of mass (on the vertical through the centre of
    // buoyancy): zero.
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(s.moment[d], 0, 1e-14) << d;
  }
}

// A tilted cube: the unit cube rotated 30 degrees about x, its centre at
// depth h = 0.1. It is prismatic along x, so the volume below the plane is
// its (y, z) section's area below the line: while the line crosses the two
// faces tilted 30 degrees from the vertical (|h| < (cos 30 - sin 30) / 2),
// 1/2 + h / cos(30) (half the square plus a parallelogram of height h and
// width 1 / cos 30). To round-off.
TEST(Halfspace3D, TiltedCubeVolumeByTheWallSidedSection) {
  rubble::mesh::Block b = rubble::mesh::cuboid_block(1, 1, 1, 6, 2, 2, 2);
  const double th = M_PI / 6;
  const std::array<double, 9> r = {
      1, 0, 0, 0, std::cos(th), -std::sin(th), 0, std::sin(th), std::cos(th)};
  rubble::mesh::move_block(b, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {-0.5, -0.5, -0.5});
  const double h = 0.1;
  ASSERT_LT(h, (std::cos(th) - std::sin(th)) / 2); // the line meets the tilted faces
  rubble::mesh::move_block(b, r, {0, 0, -h});
  const double o[3] = {0, 0, 0}, n[3] = {0, 0, 1}, c[3] = {0, 0, -h};
  const Sums s = surface_sums(b, o, n, c);
  const double area = 0.5 + h / std::cos(th);
  EXPECT_NEAR(s.volume, area, 1e-13);
  EXPECT_NEAR(s.force[2], area, 1e-13);
  EXPECT_NEAR(s.force[0], 0, 1e-13);
  EXPECT_NEAR(s.force[1], 0, 1e-13);
}

// Nothing under the plane: false and zeros.
TEST(Halfspace3D, ATriangleAboveThePlaneGivesNothing) {
  const double x0[3] = {0, 0, 1}, x1[3] = {1, 0, 1}, x2[3] = {0, 1, 0};
  const double o[3] = {0, 0, 0}, n[3] = {0, 0, 1};
  HalfspaceMoments m;
  EXPECT_FALSE(halfspace_moments(x0, x1, x2, o, n, m));
  EXPECT_EQ(m.d, 0);
  EXPECT_EQ(m.area, 0);
}

// A square face of area A, normal +x, moving at +u into still water and
// wholly submerged: int v_n^2 = u^2 A, the moment arm its centre, the
// power u^3 A. Exact (to round-off).
TEST(Drag3D, AFaceMovingIntoTheWater) {
  const double u = 0.7;
  const double nt[3] = {1, 0, 0}, c[3] = {0, 0, 0}, v[3] = {u, 0, 0}, w[3] = {0, 0, 0};
  const double o[3] = {0, 0, 5}, n[3] = {0, 0, 1};
  const double p0[3] = {0.5, -0.5, -0.5}, p1[3] = {0.5, 0.5, -0.5}, p2[3] = {0.5, 0.5, 0.5},
               p3[3] = {0.5, -0.5, 0.5};
  rubble::loads::DragMoments a, b;
  ASSERT_TRUE(rubble::loads::drag_moments(p0, p1, p2, nt, c, v, w, o, n, a));
  ASSERT_TRUE(rubble::loads::drag_moments(p0, p2, p3, nt, c, v, w, o, n, b));
  EXPECT_NEAR(a.v2 + b.v2, u * u, 1e-15);
  EXPECT_NEAR(a.v3 + b.v3, u * u * u, 1e-15);
  EXPECT_NEAR(a.v2r[0] + b.v2r[0], 0.5 * u * u, 1e-15);
  EXPECT_NEAR(a.v2r[1] + b.v2r[1], 0, 1e-15);
  EXPECT_NEAR(a.v2r[2] + b.v2r[2], 0, 1e-15);
  // Moving away from the water it feels nothing; above the water too.
  const double back[3] = {-u, 0, 0};
  EXPECT_FALSE(rubble::loads::drag_moments(p0, p1, p2, nt, c, back, w, o, n, a));
  const double low[3] = {0, 0, -5};
  EXPECT_FALSE(rubble::loads::drag_moments(p0, p1, p2, nt, c, v, w, low, n, a));
}

// A plate x in [-L, L] (y in [0, 1]) with normal +z spinning about y at w:
// v_n = -w x, positive for x < 0: int v_n^2 = w^2 L^3 / 3, int v_n^3 =
// w^3 L^4 / 4, the arm int v_n^2 x = -w^2 L^4 / 4; half submerged (water
// at y = 0.5, gravity along y) halves them.
TEST(Drag3D, ASpinningPlateClippedAtZeroNormalVelocityAndAtTheWater) {
  const double wy = 1.3, L = 0.8;
  const double nt[3] = {0, 0, 1}, c[3] = {0, 0, 0}, v[3] = {0, 0, 0}, w[3] = {0, wy, 0};
  const double o[3] = {0, 0.5, 0}, n[3] = {0, 1, 0};
  const double p0[3] = {-L, 0, 0}, p1[3] = {L, 0, 0}, p2[3] = {L, 1, 0}, p3[3] = {-L, 1, 0};
  rubble::loads::DragMoments a, b;
  rubble::loads::drag_moments(p0, p1, p2, nt, c, v, w, o, n, a);
  rubble::loads::drag_moments(p0, p2, p3, nt, c, v, w, o, n, b);
  const double half = 0.5;
  EXPECT_NEAR(a.v2 + b.v2, half * wy * wy * L * L * L / 3, 1e-14);
  EXPECT_NEAR(a.v3 + b.v3, half * wy * wy * wy * L * L * L * L / 4, 1e-14);
  EXPECT_NEAR(a.v2r[0] + b.v2r[0], -half * wy * wy * L * L * L * L / 4, 1e-14);
  EXPECT_NEAR(a.v2r[1] + b.v2r[1], half * 0.25 * wy * wy * L * L * L / 3, 1e-14);
}

} // namespace

namespace {

using rubble::contact::LateralCut;
using rubble::contact::region_moments;

// The volume of a block inside a plate region (the half-space z < 0
// bounded laterally by cuts), from the block's surface by the flux of
// -d n: V = -sum (n . n_T) int d dA; and its first moment's x component.
struct RegionSums {
  double volume = 0, xmoment = 0;
};
RegionSums region_sums(const rubble::mesh::Block& b, const std::vector<LateralCut>& cuts) {
  const double o[3] = {0, 0, 0}, n[3] = {0, 0, 1};
  RegionSums s;
  for (int t = 0; t < b.num_triangles(); ++t) {
    HalfspaceMoments m;
    const double* x0 = &b.nodes[3 * b.surface[3 * t]];
    const double* x1 = &b.nodes[3 * b.surface[3 * t + 1]];
    const double* x2 = &b.nodes[3 * b.surface[3 * t + 2]];
    if (!region_moments(x0, x1, x2, o, n, cuts.data(), static_cast<int>(cuts.size()), m)) continue;
    const double nn = m.normal[2];
    s.volume -= nn * m.d;
    s.xmoment -= nn * m.dy[0];
  }
  return s;
}

LateralCut cut(double qx, double qy, double wx, double wy) {
  LateralCut c;
  c.q[0] = qx;
  c.q[1] = qy;
  c.w[0] = wx;
  c.w[1] = wy;
  return c;
}

// A 1 x 1 x 1 block 0.2 deep in the half-space, over the edge x = 0.5 of a
// plate x <= 0.5: the part inside is 0.5 x 1 x 0.2 (volume 0.1, its
// centroid at x = 0.25), whichever way the block is split into
// tetrahedra; wholly inside, the plate gives the half-space's moments.
// Exact integrals: round-off (1e-14).
TEST(Halfspace3D, APlateEdgeCutsTheVolumeExactly) {
  for (int split : {5, 6}) {
    rubble::mesh::Block b = rubble::mesh::cuboid_block(1, 1, 1, split, 3, 2, 1);
    rubble::mesh::move_block(b, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, -0.5, -0.2});
    const RegionSums half = region_sums(b, {cut(0.5, 0, -1, 0)});
    EXPECT_NEAR(half.volume, 0.1, 1e-14);
    EXPECT_NEAR(half.xmoment / half.volume, 0.25, 1e-13);
    const RegionSums whole = region_sums(b, {cut(2, 0, -1, 0)});
    EXPECT_NEAR(whole.volume, 0.2, 1e-14);
  }
}

} // namespace
