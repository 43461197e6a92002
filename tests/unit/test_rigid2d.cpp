// The 2D rigid-body module (rigid/rigid2d.h) against hand-computed values:
// mass properties of a rectangle and a triangle, the reduction of nodal
// forces to force and torque, damping, the kinetic energy at the half kick,
// the leapfrog step and the placement of the nodes.
#include "rubble/rigid/rigid2d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

using namespace rubble::rigid;

namespace {

// A rectangle [x0, x0 + a] x [y0, y0 + b] of two triangles (nodes 0..3
// anticlockwise from the lower left), body 0; a second body (node 4, a
// point of another body) that is not rigid.
struct Rect {
  double x0 = 1.0, y0 = -2.0, a = 2.0, b = 0.5, rho = 900.0;
  std::vector<double> X{x0, y0, x0 + a, y0, x0 + a, y0 + b, x0, y0 + b, 10.0, 10.0};
  std::vector<std::int32_t> cells{0, 1, 2, 0, 2, 3};
  std::vector<std::int32_t> cell_body{0, 0};
  std::vector<double> density{rho, rho};
  std::vector<double> area{0.5 * a * b, 0.5 * a* b};
  std::vector<std::int32_t> node_body{0, 0, 0, 0, 1};
  std::vector<std::uint8_t> rigid{1, 0};
  RigidBodies2D bodies() const {
    return RigidBodies2D(rigid, cells, cell_body, density, area, node_body, X);
  }
};

} // namespace

TEST(Rigid2D, RectangleMassPropertiesAreExact) {
  const Rect r;
  const auto rb = r.bodies();
  ASSERT_EQ(rb.size(), 1u);
  EXPECT_EQ(rb.index_of(0), 0);
  EXPECT_EQ(rb.index_of(1), -1);
  const Body2D& b = rb[0];
  // m = rho a b; centre at the middle; I = m (a^2 + b^2) / 12. Tolerance:
  // a few ulps of the sums over two triangles.
  const double m = r.rho * r.a * r.b;
  EXPECT_NEAR(b.mass, m, 1e-12 * m);
  EXPECT_NEAR(b.c[0], r.x0 + r.a / 2, 1e-14);
  EXPECT_NEAR(b.c[1], r.y0 + r.b / 2, 1e-14);
  const double inertia = m * (r.a * r.a + r.b * r.b) / 12;
  EXPECT_NEAR(b.inertia, inertia, 1e-12 * inertia);
  // The nodes of the body, their offsets from the centre, and the largest
  // radius (a corner: (a/2)^2 + (b/2)^2).
  ASSERT_EQ(rb.nodes(0).size(), 4u);
  EXPECT_EQ(rb.nodes(0)[3], 3);
  EXPECT_NEAR(rb.offsets(0)[0], -r.a / 2, 1e-14);
  EXPECT_NEAR(rb.offsets(0)[5], r.b / 2, 1e-14);
  const double rmax2 = 0.25 * (r.a * r.a + r.b * r.b);
  EXPECT_NEAR(rb.max_radius2(0), rmax2, 1e-14);
  // I / r_max^2 = m / 3 < m.
  EXPECT_NEAR(rb.effective_mass(0), m / 3, 1e-12 * m);
}

TEST(Rigid2D, TrianglePolarMomentIsExact) {
  // Right triangle (0,0), (1,0), (0,1) about the origin: the integral of
  // x^2 + y^2 is 1/12 + 1/12 = 1/6; area 1/2, so the sum must be 2.
  const double p[3][2] = {{0, 0}, {1, 0}, {0, 1}};
  EXPECT_DOUBLE_EQ(0.5 / 6.0 * triangle_polar_sum(p), 1.0 / 6.0);
}

TEST(Rigid2D, ReduceGivesForceAndTorqueAboutTheCentre) {
  const Rect r;
  const auto rb = r.bodies();
  const Body2D& b = rb[0];
  // A unit upward force at the lower right corner and a unit leftward one
  // at the upper left: F = (-1, 1), T = (a/2)(1) - (b/2)(-1) = (a + b)/2.
  std::vector<double> f(10, 0.0);
  f[3] = 1.0;  // node 1, y
  f[6] = -1.0; // node 3, x
  f[9] = 5.0;  // node 4: another body, not counted
  const Wrench2D w = reduce(b, rb.nodes(0), r.X.data(), f.data());
  EXPECT_DOUBLE_EQ(w.f[0], -1.0);
  EXPECT_DOUBLE_EQ(w.f[1], 1.0);
  EXPECT_NEAR(w.torque, 0.5 * (r.a + r.b), 1e-14);
}

TEST(Rigid2D, DampingAndKineticEnergy) {
  Body2D b;
  b.mass = 2.0;
  b.inertia = 0.5;
  b.vc[0] = 3.0;
  b.vc[1] = -1.0;
  b.omega = 4.0;
  Wrench2D w;
  // alpha m v and alpha I omega; dissipation alpha (m |v|^2 + I omega^2).
  const double rate = damp(b, 0.1, w);
  EXPECT_DOUBLE_EQ(w.f[0], -0.6);
  EXPECT_DOUBLE_EQ(w.f[1], 0.2);
  EXPECT_DOUBLE_EQ(w.torque, -0.2);
  EXPECT_DOUBLE_EQ(rate, 0.1 * (2.0 * 10.0 + 0.5 * 16.0));
  // Kinetic energy at v + kick a: with kick 0 it is m|v|^2/2 + I omega^2/2.
  double k = 1.0; // added to
  add_kinetic(b, Wrench2D{}, 0.0, k);
  EXPECT_DOUBLE_EQ(k, 1.0 + 0.5 * 2.0 * 10.0 + 0.5 * 0.5 * 16.0);
  // With a force (2, 0) and kick 0.5: vx = 3 + 0.5 * 2 / 2 = 3.5.
  Wrench2D push;
  push.f[0] = 2.0;
  double k2 = 0;
  add_kinetic(b, push, 0.5, k2);
  EXPECT_DOUBLE_EQ(k2, 0.5 * 2.0 * (3.5 * 3.5 + 1.0) + 0.5 * 0.5 * 16.0);
}

TEST(Rigid2D, FreeSpinKeepsTheNodesOnTheirCircle) {
  // A free body spinning at omega without torque: after n steps of dt the
  // angle is n dt omega exactly in the leapfrog, the nodes on the circle
  // of their offset, and their velocities omega x r.
  const Rect r;
  auto rb = r.bodies();
  Body2D& b = rb[0];
  b.omega = 0.3;
  std::vector<double> x = r.X, v(10, 0.0);
  const double dt = 0.01;
  const int n = 1000;
  for (int k = 0; k < n; ++k) {
    advance(b, Wrench2D{}, dt);
    place_nodes(b, rb.nodes(0), rb.offsets(0), x.data(), v.data());
  }
  const double theta = n * dt * 0.3;
  EXPECT_NEAR(b.theta, theta, 1e-12);
  EXPECT_NEAR(b.c[0], r.x0 + r.a / 2, 1e-14); // the centre stays
  for (std::size_t i = 0; i < 4; ++i) {
    const double ox = rb.offsets(0)[2 * i], oy = rb.offsets(0)[2 * i + 1];
    const double rx = x[2 * i] - b.c[0], ry = x[2 * i + 1] - b.c[1];
    // Rotated by theta (to round-off of cos and sin, 1e-12 of the radius).
    EXPECT_NEAR(rx, std::cos(theta) * ox - std::sin(theta) * oy, 1e-12);
    EXPECT_NEAR(ry, std::sin(theta) * ox + std::cos(theta) * oy, 1e-12);
    EXPECT_NEAR(v[2 * i], -0.3 * ry, 1e-12);
    EXPECT_NEAR(v[2 * i + 1], 0.3 * rx, 1e-12);
  }
  EXPECT_EQ(x[8], 10.0); // the other body's node is not moved
}

TEST(Rigid2D, ConstantForceGivesTheLeapfrogTrajectory) {
  // F = m g down: v(n+1/2) = -(n+1) g dt, y(n) = y0 - g dt^2 n (n+1) / 2,
  // the leapfrog's exact discrete trajectory (and the parabola at the
  // half-step velocities).
  Body2D b;
  b.mass = 4.0;
  b.inertia = 1.0;
  Wrench2D w;
  const double g = 9.81, dt = 1e-3;
  w.f[1] = -b.mass * g;
  const int n = 500;
  for (int k = 0; k < n; ++k) advance(b, w, dt);
  EXPECT_NEAR(b.vc[1], -n * g * dt, 1e-12);
  EXPECT_NEAR(b.c[1], -g * dt * dt * n * (n + 1) / 2.0, 1e-12);
  EXPECT_EQ(b.omega, 0.0);
}
