// Tests of the 3D DEM model (rubble/dem3d/model3d.h) against analytical
// solutions and conservation laws: free fall, torque-free tumbling, a
// floating cuboid (equilibrium draft, heave period, righting arm), the
// terminal velocity under pressure drag, a block on an incline (stick and
// slide, both friction models), the restitution of a face-on drop against
// the Hunt-Crossley relation of Eq. 3.3, momentum and energy in a
// collision, restart bit for bit, the step bound and the live contacts'
// stiffness against central differences, plates and their holes, and bad
// input.

#include "rubble/common/error.h"
#include "rubble/dem3d/model3d.h"
#include "rubble/mesh/blocks3d.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>

namespace {

using rubble::dem3d::BodyKind;
using rubble::dem3d::BodySpec;
using rubble::dem3d::Model3D;
using rubble::dem3d::PlaneSpec;
using rubble::dem3d::Setup3D;
using rubble::dem3d::Vec3;
using FM = rubble::contact::law3d::FrictionModel;

constexpr double g0 = 9.81;

// A cuboid a x b x c centred at p (world axes).
BodySpec cuboid(double a, double b, double c, const Vec3& p, int n = 1) {
  BodySpec s;
  s.block = rubble::mesh::cuboid_block(a, b, c, 6, n, n, n);
  rubble::mesh::move_block(s.block, {1, 0, 0, 0, 1, 0, 0, 0, 1},
                           {p[0] - a / 2, p[1] - b / 2, p[2] - c / 2});
  return s;
}

Setup3D ice(double density = 917) {
  Setup3D s;
  s.material_names = {"ice"};
  s.density = {density};
  s.contact.penalty = 1e7;
  return s;
}

PlaneSpec floor_plane() {
  PlaneSpec p;
  p.name = "floor";
  p.normal = {0, 0, 1};
  return p;
}

double norm(const Vec3& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

// Free fall under gravity from rest with a sideways velocity: velocity
// Verlet is exact for a constant force (to round-off: 1e-12 m over 1 s);
// the energy balance closes to round-off of the energies (1e-9 J).
TEST(Model3D, FreeFallIsExact) {
  Setup3D s = ice();
  BodySpec b = cuboid(0.4, 0.3, 0.2, {1, 2, 3});
  b.velocity = {0.5, 0, 0};
  Model3D m({b}, {}, s);
  const double dt = 1e-3;
  for (int i = 0; i < 1000; ++i) m.step(dt);
  const double t = m.time();
  EXPECT_NEAR(t, 1.0, 1e-12);
  const Vec3 x = m.centre(0);
  EXPECT_NEAR(x[0], 1 + 0.5 * t, 1e-12);
  EXPECT_NEAR(x[1], 2, 1e-12);
  EXPECT_NEAR(x[2], 3 - 0.5 * g0 * t * t, 1e-12);
  EXPECT_NEAR(m.velocity(0)[2], -g0 * t, 1e-12);
  EXPECT_NEAR(m.energies().residual, 0, 1e-9);
}

// Torque-free tumbling of a 1.0 x 0.6 x 0.2 m cuboid, 10^4 steps at
// |omega| dt = 0.01: the world angular momentum is kept to 1e-11
// (NO_SQUISH keeps it per sub-rotation; round-off over 10^4 steps), the
// kinetic energy to 1e-4 (the scheme's O(dt^2) oscillation), and the
// centre moves uniformly.
TEST(Model3D, TorqueFreeTumblingKeepsAngularMomentum) {
  Setup3D s = ice();
  s.gravity = {0, 0, 0};
  BodySpec b = cuboid(1.0, 0.6, 0.2, {0, 0, 0});
  b.velocity = {0.1, -0.2, 0.3};
  b.omega = {0.3, 1.0, 0.2};
  Model3D m({b}, {}, s);
  const Vec3 l0 = m.angular_momentum(0);
  const double e0 = m.energies().kinetic;
  const double dt = 0.01 / norm(b.omega);
  for (int i = 0; i < 10000; ++i) m.step(dt);
  const Vec3 l1 = m.angular_momentum(0);
  EXPECT_LT(norm({l1[0] - l0[0], l1[1] - l0[1], l1[2] - l0[2]}) / norm(l0), 1e-11);
  EXPECT_LT(std::abs(m.energies().kinetic - e0) / e0, 1e-4);
  EXPECT_NEAR(m.centre(0)[2], 0.3 * m.time(), 1e-10);
}

// A floating 1.0 x 0.6 x 0.2 m cuboid of ice (917) in sea water (1025) at
// its draft T = r a, r = 917 / 1025: buoyancy equals weight to round-off
// (1e-12 of the weight) and has no moment; released 2 mm low without
// damping it heaves with the period 2 pi sqrt(T / g) (no added mass; the
// sides are vertical, so the restoring force is linear): within 0.5 %
// (the step's O((omega dt)^2) period error is 1e-5 here, the period is
// measured between zero crossings interpolated linearly).
TEST(Model3D, FloatingCuboidDraftAndHeavePeriod) {
  Setup3D s = ice();
  s.water = true;
  s.water_density = 1025;
  const double a = 0.2, r = 917.0 / 1025.0, draft = r * a;
  {
    Model3D m({cuboid(1.0, 0.6, a, {0, 0, a / 2 - draft})}, {}, s);
    const double w = m.mass(0) * g0;
    EXPECT_LT(std::abs(m.force(0)[2]) / w, 1e-12);
    EXPECT_LT(norm(m.torque(0)) / (w * a), 1e-12);
    EXPECT_NEAR(m.contact_stats().submerged_volume, 0.6 * draft, 1e-14);
  }
  Model3D m({cuboid(1.0, 0.6, a, {0, 0, a / 2 - draft - 0.002})}, {}, s);
  const double dt = 1e-3, z_eq = a / 2 - draft;
  std::vector<double> crossings;
  double prev = m.centre(0)[2] - z_eq;
  while (m.time() < 5.0) {
    m.step(dt);
    const double z = m.centre(0)[2] - z_eq;
    if (prev < 0 && z >= 0) crossings.push_back(m.time() - dt * z / (z - prev));
    prev = z;
  }
  ASSERT_GE(crossings.size(), 4u);
  const double period = (crossings.back() - crossings.front()) / (crossings.size() - 1);
  const double expected = 2 * M_PI * std::sqrt(draft / g0);
  EXPECT_NEAR(period / expected, 1.0, 0.005) << period << " s against " << expected << " s";
  // No dissipation: the balance holds to the step's O(dt^2) energy error.
  EXPECT_LT(std::abs(m.energies().residual), 1e-6 * m.mass(0) * g0 * 0.002);
}

// Dropped 5 cm above the water, turned by 3 degrees, and settled by mass
// damping (2 /s, the [settle] pass) with pressure drag: the cuboid comes
// to rest at the draft r a, level. The heave decays as e^-t (half the
// damping rate): from about 1 m/s at the water to below 1e-6 m/s after 16
// s, an amplitude of 1e-7 m. Draft within 1e-4 of r a (relative), the
// height of the lowest over the highest node within 1e-4 of a (level).
TEST(Model3D, FloatingCuboidSettlesToItsDraft) {
  Setup3D s = ice();
  s.water = true;
  s.water_density = 1025;
  s.drag_coefficient = 1;
  const double a = 0.2, r = 917.0 / 1025.0;
  BodySpec b = cuboid(1.0, 0.6, a, {0, 0, 0});
  const double t = 3 * M_PI / 180;
  rubble::mesh::move_block(b.block,
                           {1, 0, 0, 0, std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t)},
                           {0, 0, a / 2 + 0.05});
  Model3D m({b}, {}, s);
  m.set_mass_damping(2.0);
  while (m.time() < 16.0) m.step(1e-3);
  // The lowest node's depth is the draft when level.
  double bottom = 0, top = -1;
  for (std::int32_t n = m.node_begin(0); n < m.node_end(0); ++n) {
    bottom = std::min(bottom, m.nodes()[3 * n + 2]);
    top = std::max(top, m.nodes()[3 * n + 2]);
  }
  EXPECT_NEAR(-bottom / (r * a), 1.0, 1e-4);
  EXPECT_LT(std::abs(top - bottom - a), 1e-4 * a) << "heeled";
  EXPECT_LT(norm(m.velocity(0)), 1e-6);
}

// Model3D::memory counts at least the state and meshes it must hold (per
// body: centre, velocity, force, torque, inertia 3 each, quaternion and
// momentum 4 each, mass; per node: reference and world positions; 4 ints
// per tetrahedron), grows linearly with the blocks (per block within 25 %
// from 8 to 32 blocks: vector growth may round capacities up), and counts
// the contact arrays once the blocks touch.
TEST(Model3D, MemoryIsCountedPerBlock) {
  auto model = [](int n, double gap) {
    std::vector<BodySpec> b;
    for (int i = 0; i < n; ++i) b.push_back(cuboid(0.4, 0.3, 0.1, {i * (0.4 + gap), 0, 0.05}));
    return Model3D(std::move(b), {floor_plane()}, ice());
  };
  const Model3D m8 = model(8, 0.01), m32 = model(32, 0.01);
  const Model3D::Memory a = m8.memory(), b = m32.memory();
  const double need = 8 * (6 * 3 + 2 * 4 + 1) * 8.0 + 8 * 8 * 2 * 3 * 8.0 + 8 * 6 * 4 * 4.0;
  EXPECT_GE(static_cast<double>(a.bodies + a.meshes), need);
  const double per8 = static_cast<double>(a.bodies + a.meshes) / 8;
  const double per32 = static_cast<double>(b.bodies + b.meshes) / 32;
  EXPECT_NEAR(per32 / per8, 1.0, 0.25);
  EXPECT_EQ(a.num_bodies, 8);
  EXPECT_EQ(a.num_tets, 48);
  Model3D touching = model(8, -1e-4);
  touching.step(1e-5);
  EXPECT_GT(touching.memory().num_pairs, 0);
  EXPECT_GT(touching.memory().contact, a.contact);
}

// The righting arm of a 1.0 x 0.5 x 0.5 m cuboid heeled by 5 and 10
// degrees about its long axis, the waterline through the same centreline
// point: displacement unchanged (wall-sided; the deck edge and the bilge
// stay out of and in the water), and GZ = sin(theta) (GM + BM tan^2(theta)
// / 2), the wall-sided formula, exact for a box: within 1e-3 (relative;
// the integration is exact, so round-off only).
TEST(Model3D, FloatingCuboidRightingArmIsTheWallSidedFormula) {
  Setup3D s = ice();
  s.water = true;
  s.water_density = 1025;
  const double a = 0.5, beam = 0.5, r = 917.0 / 1025.0, draft = r * a;
  const double kb = draft / 2, bm = beam * beam / (12 * draft), kg = a / 2, gm = kb + bm - kg;
  for (const double deg : {5.0, 10.0}) {
    const double th = deg * M_PI / 180;
    ASSERT_LT(beam / 2 * std::tan(th), std::min(draft, a - draft)); // wall-sided
    BodySpec b;
    b.block = rubble::mesh::cuboid_block(1.0, beam, a, 6, 1, 2, 2);
    rubble::mesh::move_block(b.block, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {-0.5, -beam / 2, -draft});
    rubble::mesh::move_block(
        b.block, {1, 0, 0, 0, std::cos(th), -std::sin(th), 0, std::sin(th), std::cos(th)},
        {0, 0, 0});
    Model3D m({b}, {}, s);
    const double w = m.mass(0) * g0;
    EXPECT_LT(std::abs(m.force(0)[2]) / w, 1e-12) << deg;
    const double gz = std::sin(th) * (gm + bm * std::tan(th) * std::tan(th) / 2);
    // Heeled by +theta about x the righting moment is about -x.
    EXPECT_NEAR(-m.torque(0)[0] / w / gz, 1.0, 1e-3) << deg << " degrees";
  }
}

// A wholly submerged block denser than water sinking face-down reaches the
// terminal velocity of the pressure drag on its bottom face,
// v_t = sqrt(2 (m - rho_w V) g / (rho_w C_d A)) (the side faces move along
// themselves: v_n = 0): within 0.5 % after 20 relaxation times. The drag's
// dissipation closes the energy balance (1e-4 of the work of gravity:
// the trapezoid booking of the power is second order).
TEST(Model3D, TerminalVelocityUnderPressureDrag) {
  Setup3D s = ice(2000);
  s.water = true;
  s.water_level = 100;
  s.drag_coefficient = 1.0;
  Model3D m({cuboid(0.4, 0.4, 0.1, {0, 0, 0})}, {}, s);
  const double vol = 0.4 * 0.4 * 0.1, area = 0.16;
  const double vt = std::sqrt(2 * (2000 - 1025) * vol * g0 / (1025 * area));
  const double dt = 1e-3;
  while (m.time() < 3.0) m.step(dt);
  EXPECT_NEAR(-m.velocity(0)[2] / vt, 1.0, 0.005);
  const auto e = m.energies();
  const double fall = m.mass(0) * g0 * (-m.centre(0)[2]);
  const double net = (1 - 1025.0 / 2000.0) * fall - e.kinetic; // work of weight less buoyancy
  EXPECT_NEAR(e.dissipated / net, 1.0, 1e-3);
  EXPECT_LT(std::abs(e.residual), 1e-4 * fall) << e.residual << " J of " << fall << " J";
}

// A 0.4 x 0.4 x 0.1 m block on the floor under gravity tilted by beta
// (the same as an incline), placed at its equilibrium penetration
// m g cos(beta) / (k A), k = s / L_b. Friction mu = 0.5 (26.6 degrees).
struct Incline {
  double x_end = 0, v_end = 0, accel = 0;
  double creep = 0; ///< drift of the mean position from [0.2, 0.3] s to [0.4, 0.5] s [m/s]
};

Incline incline(double beta_deg, FM model, double dt = 1e-4) {
  Setup3D s = ice();
  const double beta = beta_deg * M_PI / 180;
  s.gravity = {g0 * std::sin(beta), 0, -g0 * std::cos(beta)};
  s.contact.friction = 0.5;
  s.contact.damping = 2e8;
  s.friction_model = model;
  // Probe for L_b, then place the block at the equilibrium depth.
  const double a = 0.4, c = 0.1;
  Model3D probe({cuboid(a, a, c, {0, 0, c / 2 + 0.01})}, {floor_plane()}, s);
  const double k = s.contact.penalty / probe.boundary_length();
  const double depth = probe.mass(0) * g0 * std::cos(beta) / (k * a * a);
  Model3D m({cuboid(a, a, c, {0, 0, c / 2 - depth})}, {floor_plane()}, s);
  Incline r;
  double v1 = 0, t1 = 0, early = 0, late = 0;
  int n_early = 0, n_late = 0;
  while (m.time() < 0.5 - 0.5 * dt) {
    m.step(dt);
    if (t1 == 0 && m.time() >= 0.2 - 0.5 * dt) {
      t1 = m.time();
      v1 = m.velocity(0)[0];
    }
    if (m.time() >= 0.2 && m.time() < 0.3) {
      early += m.centre(0)[0];
      ++n_early;
    } else if (m.time() >= 0.4) {
      late += m.centre(0)[0];
      ++n_late;
    }
  }
  r.creep = (late / n_late - early / n_early) / 0.2;
  r.x_end = m.centre(0)[0];
  r.v_end = m.velocity(0)[0];
  r.accel = (r.v_end - v1) / (m.time() - t1);
  return r;
}

// Below the friction angle (20 degrees) the stick-slip spring holds the
// block. Loaded from zero, the undamped tangential spring overshoots to
// twice the static force, above mu N, so the block slips a little in its
// first cycles (1e-5 m, ten elastic shifts m g sin(beta) / k_t) and then
// oscillates about a fixed point: its mean position does not creep
// (1e-6 m/s between the windows, against 1.7 m/s of sliding at 35
// degrees). The dynamic model (Eq. 3.5 without history) chatters about
// v_t = 0 in an explicit step, its friction reversing each step: it is
// bounded (1e-3 m over the run) but creeps; measured and reported.
TEST(Model3D, InclineBelowTheFrictionAngleSticks) {
  const Incline ss = incline(20, FM::stick_slip);
  EXPECT_LT(std::abs(ss.creep), 1e-6);
  EXPECT_LT(std::abs(ss.x_end), 1e-4);
  const Incline dy = incline(20, FM::dynamic); // measured: 4e-4 m/s, 2e-4 m
  EXPECT_LT(std::abs(dy.creep), 1e-3);
  EXPECT_LT(std::abs(dy.x_end), 1e-3);
}

// Above it (35 degrees) the block slides with g (sin(beta) - mu cos(beta))
// within 0.5 %, with both friction models (the acceleration from the
// velocity change between 0.2 and 0.5 s, after the spring has loaded).
TEST(Model3D, InclineAboveTheFrictionAngleSlidesAtTheCoulombRate) {
  const double beta = 35 * M_PI / 180;
  const double expected = g0 * (std::sin(beta) - 0.5 * std::cos(beta));
  for (const FM model : {FM::stick_slip, FM::dynamic}) {
    const Incline r = incline(35, model);
    EXPECT_NEAR(r.accel / expected, 1.0, 0.005)
        << (model == FM::dynamic ? "dynamic" : "stick-slip");
  }
}

// The coefficient of restitution e of a face-on drop on the floor (no
// gravity, velocity v0 towards it). Eq. 3.3 damping on the overlap volume
// A d makes the normal force k d (1 + alpha v), alpha = c A / k: the
// Hunt-Crossley model, whose e solves
//   alpha v0 (1 + e) = ln((1 + alpha v0) / (1 - alpha v0 e)).
double drop_restitution(double v0, double alpha, double* alpha_used = nullptr) {
  Setup3D s = ice();
  s.gravity = {0, 0, 0};
  const double a = 0.4, c = 0.1;
  Model3D probe({cuboid(a, a, c, {0, 0, 0.5})}, {floor_plane()}, s);
  const double k = s.contact.penalty / probe.boundary_length() * a * a;
  s.contact.damping = alpha * k / (a * a);
  if (alpha_used) *alpha_used = alpha;
  BodySpec b = cuboid(a, a, c, {0, 0, c / 2 + 1e-4});
  b.velocity = {0, 0, -v0};
  Model3D m({b}, {floor_plane()}, s);
  const double period = M_PI * std::sqrt(m.mass(0) / k);
  const double dt = period / 400;
  bool touched = false;
  for (int i = 0; i < 1000000; ++i) {
    m.step(dt);
    const bool in = m.contact_stats().plane_contacts > 0;
    touched |= in;
    if (touched && !in) break;
  }
  return m.velocity(0)[2] / v0;
}

double hunt_crossley(double v0, double alpha) {
  const double av = alpha * v0;
  double lo = 0, hi = 1;
  for (int i = 0; i < 200; ++i) {
    const double e = 0.5 * (lo + hi);
    const double f = av * (1 + e) - std::log((1 + av) / (1 - av * e));
    (f > 0 ? lo : hi) = e; // f decreases in e
  }
  return 0.5 * (lo + hi);
}

// e within 1e-3 of Hunt-Crossley at three speeds (issue 22 asks 2 %;
// measured 5e-6: the discrete contact of 400 steps per contact period);
// without damping e = 1 within 1e-3.
TEST(Model3D, DropRestitutionFollowsHuntCrossley) {
  EXPECT_NEAR(drop_restitution(1.0, 0.0), 1.0, 1e-3);
  for (const double v0 : {0.5, 1.0, 2.0}) {
    const double alpha = 0.2;
    const double e = drop_restitution(v0, alpha), expected = hunt_crossley(v0, alpha);
    EXPECT_NEAR(e / expected, 1.0, 1e-3)
        << "v0 = " << v0 << ": e = " << e << ", Hunt-Crossley " << expected;
  }
}

// Two blocks collide obliquely, one spinning, with friction and damping,
// no gravity: the total linear momentum is kept to 1e-12 and the angular
// momentum about the origin to 1e-10 (each contact load acts on both
// blocks at the same points: exact balance, round-off only).
TEST(Model3D, ACollisionKeepsLinearAndAngularMomentum) {
  Setup3D s = ice();
  s.gravity = {0, 0, 0};
  s.contact.friction = 0.4;
  s.contact.damping = 1e8;
  BodySpec a = cuboid(0.4, 0.3, 0.2, {0, 0, 0});
  BodySpec b = cuboid(0.5, 0.3, 0.25, {0.46, 0.1, 0.05});
  a.velocity = {1.0, 0.1, 0};
  a.omega = {0, 0, 2.0};
  b.velocity = {-0.5, 0, 0.05};
  Model3D m({a, b}, {}, s);
  auto momenta = [&](Vec3& p, Vec3& l) {
    p = {0, 0, 0};
    l = {0, 0, 0};
    for (int i = 0; i < 2; ++i) {
      const Vec3 v = m.velocity(i), x = m.centre(i), li = m.angular_momentum(i);
      const double mi = m.mass(i);
      p[0] += mi * v[0];
      p[1] += mi * v[1];
      p[2] += mi * v[2];
      l[0] += mi * (x[1] * v[2] - x[2] * v[1]) + li[0];
      l[1] += mi * (x[2] * v[0] - x[0] * v[2]) + li[1];
      l[2] += mi * (x[0] * v[1] - x[1] * v[0]) + li[2];
    }
  };
  Vec3 p0, l0;
  momenta(p0, l0);
  int touching = 0;
  for (int i = 0; i < 4000; ++i) {
    m.step(2e-5);
    touching += m.contact_stats().active_pairs;
  }
  EXPECT_GT(touching, 100); // the blocks did collide
  Vec3 p1, l1;
  momenta(p1, l1);
  EXPECT_LT(norm({p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]}) / norm(p0), 1e-12);
  EXPECT_LT(norm({l1[0] - l0[0], l1[1] - l0[1], l1[2] - l0[2]}) / norm(l0), 1e-10);
}

// A frictionless undamped collision: the energy residual stays within
// 1e-4 of the kinetic energy throughout (measured 4e-6: bounded, the
// kernel's energy is the potential of its force) and the blocks part.
TEST(Model3D, AnElasticCollisionKeepsEnergyBounded) {
  Setup3D s = ice();
  s.gravity = {0, 0, 0};
  BodySpec a = cuboid(0.4, 0.3, 0.2, {0, 0, 0});
  BodySpec b = cuboid(0.4, 0.3, 0.2, {0.45, 0.05, 0.03});
  a.velocity = {1.0, 0, 0};
  a.omega = {0.5, 0, 1.0};
  Model3D m({a, b}, {}, s);
  const double k0 = m.energies().kinetic;
  double worst = 0;
  int touching = 0;
  for (int i = 0; i < 5000; ++i) {
    m.step(2e-5);
    worst = std::max(worst, std::abs(m.energies().residual));
    touching += m.contact_stats().active_pairs;
  }
  EXPECT_GT(touching, 100);
  EXPECT_EQ(m.contact_stats().active_pairs, 0); // parted
  EXPECT_LT(worst / k0, 1e-4);
}

// A run restored from a snapshot continues bit for bit: two blocks sliding
// on the floor against each other with stick-slip friction.
TEST(Model3D, RestoreContinuesBitForBit) {
  Setup3D s = ice();
  s.contact.friction = 0.3;
  s.contact.damping = 1e8;
  auto build = [&] {
    BodySpec a = cuboid(0.4, 0.3, 0.2, {0, 0, 0.1});
    BodySpec b = cuboid(0.4, 0.3, 0.2, {0.41, 0.05, 0.1});
    a.velocity = {0.5, 0, 0};
    return Model3D({a, b}, {floor_plane()}, s);
  };
  Model3D m = build();
  for (int i = 0; i < 1500; ++i) m.step(5e-5);
  const Model3D::Snapshot snap = m.snapshot();
  for (int i = 0; i < 1500; ++i) m.step(5e-5);
  Model3D r = build();
  r.restore(snap);
  for (int i = 0; i < 1500; ++i) r.step(5e-5);
  const Model3D::Snapshot x = m.snapshot(), y = r.snapshot();
  EXPECT_GT(x.history_values.size() + x.plane_rows.size(), 0u);
  auto same = [](const std::vector<double>& u, const std::vector<double>& v) {
    return u.size() == v.size() &&
           (u.empty() || std::memcmp(u.data(), v.data(), u.size() * sizeof(double)) == 0);
  };
  EXPECT_TRUE(same(x.x, y.x));
  EXPECT_TRUE(same(x.v, y.v));
  EXPECT_TRUE(same(x.q, y.q));
  EXPECT_TRUE(same(x.p, y.p));
  EXPECT_TRUE(same(x.plane_rows, y.plane_rows));
  EXPECT_TRUE(same(x.history_values, y.history_values));
  EXPECT_EQ(x.dissipated, y.dissipated);
}

// The body-pair pass on two threads gives the same bits as on one: a pile
// of 18 spinning blocks on a floor with friction, 5,000 steps. (Without
// OpenMP set_threads keeps one thread and the test compares one with one.)
TEST(Model3D, TwoThreadsGiveTheSameBits) {
  Setup3D s = ice();
  s.contact.friction = 0.3;
  s.contact.damping = 1e8;
  auto run = [&](int threads) {
    std::vector<BodySpec> bodies;
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
          BodySpec b = cuboid(0.4, 0.3, 0.1, {0.405 * i + 0.05 * k, 0.305 * j, 0.0502 + 0.102 * k});
          b.omega = {0.1 * i, 0.2 * j, 0.3 * k};
          bodies.push_back(b);
        }
    Model3D m(bodies, {floor_plane()}, s);
    m.set_threads(threads);
    for (int i = 0; i < 5000; ++i) m.step(2e-5);
    return m.snapshot();
  };
  const Model3D::Snapshot a = run(1), b = run(2);
  ASSERT_EQ(a.x.size(), b.x.size());
  EXPECT_EQ(std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(a.p.data(), b.p.data(), a.p.size() * sizeof(double)), 0);
  EXPECT_EQ(a.history_values, b.history_values);
  EXPECT_EQ(a.dissipated, b.dissipated);
  EXPECT_GT(a.history_values.size(), 0u); // the blocks touched each other
}

// The step bound: a 0.4 x 0.4 x 0.1 m slab resting on a fixed one (the
// face contact the bound is written for), rocking a little, runs stably at
// 0.9 of the bound (its energy residual below 1e-3 of m g times its
// thickness over 2 x 10^4 steps) and fails (a blow-up or an energy error
// above 1e-2 of it) at 4 times it: the bound is safe, with a margin of 2.5
// to 4 (it counts the slab as pressed on both faces by free blocks, each
// contact twice, where the fixed slab below is one contact counted once;
// docs/theory/boundaries3d.md#the-step-bound).
// A 0.4 x 0.4 x 0.1 m slab of ice (friction 0.5) resting on a fixed one at
// the depth that carries its weight, rocking a little.
Model3D rocking_slab() {
  Setup3D s = ice();
  s.contact.friction = 0.5;
  const double a = 0.4, c = 0.1;
  BodySpec base = cuboid(a, a, c, {0, 0, -c / 2});
  base.kind = BodyKind::fixed;
  Model3D probe({cuboid(a, a, c, {0, 0, c / 2 + 0.01}), base}, {}, s);
  const double depth = probe.mass(0) * g0 / probe.face_stiffness(0, 1);
  BodySpec b = cuboid(a, a, c, {0, 0, c / 2 - depth});
  b.omega = {0.01, 0.02, 0};
  return Model3D({b, base}, {}, s);
}

// The largest |energy residual| of m over 2 x 10^4 steps of dt, over m g c
// of block 0 (infinite when the run fails).
double energy_error(Model3D& m, double dt, double c) {
  double worst = 0;
  try {
    for (int i = 0; i < 20000; ++i) {
      m.step(dt);
      worst = std::max(worst, std::abs(m.energies().residual));
    }
  } catch (const rubble::RunError&) {
    return std::numeric_limits<double>::infinity();
  }
  return worst / (m.mass(0) * g0 * c);
}

TEST(Model3D, TheStepBoundSeparatesStableFromUnstable) {
  const double c = 0.1;
  auto run = [&](double factor) {
    Model3D m = rocking_slab();
    return energy_error(m, factor * m.step_bound().dt, c);
  };
  // Measured: 1.4e-4 at 0.9, 6e-3 at 1.5, 2e-3 at 2, 0.14 at 2.5, 0.22 at 3,
  // 2.5 at 4.
  EXPECT_LT(run(0.9), 1e-3);
  EXPECT_GT(run(4.0), 1e-2);
}

// A step that changes (solve/step_control.h lowers and raises it between
// steps): the slab of the test above, rocking on the fixed one, stepped at
// 0.9 and 0.45 of the bound in turns of 16 and 48 steps keeps its energy
// balance to 1e-3 of m g c over 2 x 10^4 steps as a constant step does (the
// ledger's trapezoids take each step's own size; measured 6.5e-5, against
// 1.4e-4 at a constant 0.9 of the bound), and
// its time is the sum of the steps to rounding.
TEST(Model3D, AStepThatChangesKeepsTheEnergyBalance) {
  const double c = 0.1;
  Model3D m = rocking_slab();
  const double bound = m.step_bound().dt;
  double worst = 0, t = 0;
  for (int i = 0; i < 20000; ++i) {
    const double dt = (i % 64) < 16 ? 0.9 * bound : 0.45 * bound;
    m.step(dt);
    t += dt;
    worst = std::max(worst, std::abs(m.energies().residual));
  }
  EXPECT_LT(worst / (m.mass(0) * g0 * c), 1e-3);
  EXPECT_NEAR(m.time(), t, 1e-12 * t);
  EXPECT_GT(m.energies().dissipated, 0); // the damping acted
}

// A cuboid a x b x c turned by r about its centre, then moved so that its
// lowest point is `depth` below z = 0 (over x, y = 0).
BodySpec pressed_in(double a, double b, double c, const std::array<double, 9>& r, double depth) {
  BodySpec s = cuboid(a, b, c, {0, 0, 0});
  rubble::mesh::rotate_block(s.block, r, {0, 0, 0});
  double lowest = 1e300;
  for (std::size_t n = 2; n < s.block.nodes.size(); n += 3)
    lowest = std::min(lowest, s.block.nodes[n]);
  rubble::mesh::move_block(s.block, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, -depth - lowest});
  return s;
}

std::array<double, 9> turned(double about_x, double about_y) {
  const double cx = std::cos(about_x), sx = std::sin(about_x);
  const double cy = std::cos(about_y), sy = std::sin(about_y);
  // R_y R_x
  return {cy, sy * sx, sy * cx, 0, cx, -sx, -sy, cy * sx, cy * cx};
}

// The live contacts' normal stiffness (laws3d.h live_normal_stiffness,
// min(k_face, F^2 / E)) bounds each contact's tangent stiffness dF/dd,
// measured by central differences (+-1e-3 of the depth: their error is
// O(1e-6) of dF/dd): a 0.4 x 0.3 x 0.1 m block pressed 0.2 mm into a fixed
// 1 x 1 x 0.2 m one face on face (F^2 / E = 2 dF/dd, so k_face, measured
// 1.014 dF/dd: the face's edge strips carry less), with one edge (turned
// 10 degrees: p = 2, 1.5 dF/dd), with one corner (turned 10 and 10
// degrees: p = 3, 4/3 dF/dd), a 0.8 x 0.1 x 0.1 m beam across a fixed one
// (an eighth of its largest face in contact: 2 dF/dd, a quarter of
// k_face), and the corner against the floor plane. In every case dF/dd is
// at least 0.49 of the live stiffness: F^2 / E is at most twice dF/dd for
// p >= 1, and the edge strips, whose force grows a little slower than d,
// take it to 2.009 (face on face) and 2.007 (the beams). For the edge, the
// corner and the crossed beams the live stiffness is below half of k_face:
// the contacts the bound no longer counts as whole faces.
TEST(Model3D, TheLiveStiffnessBoundsEachContactsTangent) {
  using rubble::contact::law3d::live_normal_stiffness;
  Setup3D s = ice();
  s.gravity = {0, 0, 0};
  s.boundary_length = 0.05;
  const double d = 2e-4, h = 1e-3 * d;
  struct Case {
    const char* name;
    double a, b, c;
    std::array<double, 9> r;
    bool beam_base, plane;
    bool partial; // expect the live stiffness below half of k_face
  };
  const Case cases[] = {
      {"face", 0.4, 0.3, 0.1, turned(0, 0), false, false, false},
      {"edge", 0.4, 0.3, 0.1, turned(0.1745, 0), false, false, true},
      {"corner", 0.4, 0.3, 0.1, turned(0.1745, 0.1745), false, false, true},
      {"crossed beams", 0.8, 0.1, 0.1, turned(0, 0), true, false, true},
      {"corner on the floor", 0.4, 0.3, 0.1, turned(0.1745, 0.1745), false, true, true},
  };
  for (const Case& k : cases) {
    auto model = [&](double depth) {
      std::vector<BodySpec> bodies{pressed_in(k.a, k.b, k.c, k.r, depth)};
      std::vector<PlaneSpec> planes;
      if (k.plane) {
        planes.push_back(floor_plane());
      } else {
        BodySpec base =
            k.beam_base ? cuboid(0.1, 0.8, 0.1, {0, 0, -0.05}) : cuboid(1, 1, 0.2, {0, 0, -0.1});
        base.kind = BodyKind::fixed;
        bodies.push_back(base);
      }
      return Model3D(bodies, planes, s);
    };
    const Model3D m = model(d);
    const double f = norm(m.force(0)), e = m.energies().contact;
    const double k_face =
        k.plane ? s.contact.penalty / s.boundary_length * 0.4 * 0.3 : m.face_stiffness(0, 1);
    const double live = live_normal_stiffness(k_face, f, e);
    const double tangent = (model(d + h).force(0)[2] - model(d - h).force(0)[2]) / (2 * h);
    ASSERT_GT(f, 0) << k.name;
    EXPECT_LE(tangent, live) << k.name;
    EXPECT_GE(tangent, 0.49 * live) << k.name;
    std::printf("%s: dF/dd = %.4g N/m, F^2 / E = %.4g dF/dd, live = %.4g k_face\n", k.name, tangent,
                f * f / e / tangent, live / k_face);
    if (k.partial)
      EXPECT_LT(live, 0.5 * k_face) << k.name;
    else
      EXPECT_EQ(live, k_face) << k.name;
  }
}

// The live bound on a block that rests on partial faces: a 0.4 x 0.4 x
// 0.1 m slab over the joint of four fixed ones (a quarter of its face on
// each) at the depth that carries its weight, rocking a little. Each
// contact counts F^2 / E = 2 dF/dd = k_face / 2 (not k_face): every
// contact's stiffness halves, so the live bound is sqrt(2) times the one
// that counted whole faces; the slab still
// runs stably at 0.9 of it (energy residual below 1e-3 of m g c over 2 x
// 10^4 steps) and fails at 4 times it.
TEST(Model3D, TheLiveBoundOnPartialFacesSeparatesStableFromUnstable) {
  const double a = 0.4, c = 0.1;
  auto slab = [&] {
    Setup3D s = ice();
    s.contact.friction = 0.5;
    std::vector<BodySpec> bases;
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        BodySpec base = cuboid(a, a, c, {(i - 0.5) * a, (j - 0.5) * a, -c / 2});
        base.kind = BodyKind::fixed;
        bases.push_back(base);
      }
    std::vector<BodySpec> probe_bodies{cuboid(a, a, c, {0, 0, c / 2 + 0.01}), bases[0]};
    Model3D probe(probe_bodies, {}, s);
    // Four quarters of the face carry the weight: together one face.
    const double depth = probe.mass(0) * g0 / probe.face_stiffness(0, 1);
    BodySpec b = cuboid(a, a, c, {0, 0, c / 2 - depth});
    b.omega = {0.01, 0.02, 0};
    std::vector<BodySpec> bodies{b};
    bodies.insert(bodies.end(), bases.begin(), bases.end());
    return Model3D(bodies, {}, s);
  };
  {
    const Model3D m = slab();
    EXPECT_EQ(m.contact_stats().active_pairs, 4);
    const rubble::dem3d::StepBound3D live = m.live_step_bound();
    EXPECT_EQ(live.body, 0);
    EXPECT_EQ(live.contacts, 4);
    EXPECT_TRUE(std::isfinite(live.dt));
  }
  auto run = [&](double factor) {
    Model3D m = slab();
    return energy_error(m, factor * m.live_step_bound().dt, c);
  };
  const double stable = run(0.9), unstable = run(4.0);
  std::printf("partial faces: energy error %.3g at 0.9 of the live bound, %.3g at 4\n", stable,
              unstable);
  EXPECT_LT(stable, 1e-3);
  EXPECT_GT(unstable, 1e-2);
}

// Plates carry a block over their area only: a 2 x 2 x 0.2 m block at the
// depth d where a support of area A carries its weight, m g / ((s / L_b) A),
// on a disc plate of diameter 1 m (A = pi / 4: the disc's 64-gon has its
// area) and on a 4 x 4 m plate with a disc hole of diameter 1 m under the
// block's centre (A = 4 - pi / 4). phi = min(d, e) / L_b falls to zero
// across the band of width d along the outline or rim (e the distance
// inside it), which takes (d - e)^2 / 2 per area from the depth integral
// d^2 / 2: the force is (s / L_b)(A d - P d^2 / 2), P the 64-gon's
// perimeter, to O(P d^3 / r) (the band's strips narrow or widen by e / r):
// within 1e-8 of the weight (the term is 3e-9 here; the integrals are
// exact).
TEST(Model3D, PlatesCarryABlockOverTheirArea) {
  Setup3D s = ice();
  s.boundary_length = 0.05;
  const double k = s.contact.penalty / 0.05, mass = 917 * 0.8;
  PlaneSpec disc = floor_plane();
  disc.shape = rubble::dem3d::PlateShape::disc;
  disc.size[0] = 1.0;
  PlaneSpec holed = floor_plane();
  holed.shape = rubble::dem3d::PlateShape::rectangle;
  holed.size[0] = holed.size[1] = 4.0;
  holed.hole = rubble::dem3d::PlateShape::disc;
  holed.hole_size[0] = 1.0;
  const std::pair<PlaneSpec, double> cases[] = {{disc, M_PI / 4}, {holed, 4 - M_PI / 4}};
  const double perimeter = 2 * std::sqrt(M_PI / 4 * 64 * std::tan(M_PI / 64));
  for (const auto& [plate, area] : cases) {
    const double depth = mass * g0 / (k * area);
    const double carried = k * (area * depth - perimeter * depth * depth / 2);
    BodySpec b = cuboid(2, 2, 0.2, {0, 0, 0.1 - depth});
    b.block = rubble::mesh::cuboid_block(2, 2, 0.2, 6, 4, 4, 1);
    rubble::mesh::move_block(b.block, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {-1, -1, -depth});
    Model3D m({b}, {plate}, s);
    EXPECT_NEAR(m.mass(0), mass, 1e-9);
    EXPECT_NEAR(-m.plane_force(0)[2] / carried, 1.0, 1e-8) << area;
    EXPECT_LT(norm(m.torque(0)), 1e-9 * mass * g0);
  }
}

// A block inside a plate's hole touches nothing: a 7.2 x 7.2 m plate with
// a disc hole of 4.2 m (the full-scale sheet's), its surface at z = 0,
// and a 0.9 x 0.7 x 0.35 m block reaching 5 cm below it inside the hole,
// at 16 places around it, its corners 1 cm inside the rim (so that the
// band along the rim is integrated), and at 9 places about the hole's
// centre. The band's pieces or the outline's part less the hole's cancel
// to rounding there, whose centroid lay hundreds of metres away: counted
// as a contact it set the live step bound 50 times lower (blocks under the
// full-scale sheet's hole). No plane contact, no plane force, and no live
// bound.
TEST(Model3D, ABlockInsideAPlatesHoleTouchesNothing) {
  Setup3D s = ice();
  s.boundary_length = 0.1;
  PlaneSpec holed = floor_plane();
  holed.shape = rubble::dem3d::PlateShape::rectangle;
  holed.size[0] = holed.size[1] = 7.2;
  holed.hole = rubble::dem3d::PlateShape::disc;
  holed.hole_size[0] = 4.2;
  // The hole's 64-gon has the disc's area; its inscribed radius.
  const double r_poly = 2.1 * std::sqrt(M_PI / (32 * std::sin(M_PI / 32)));
  const double r_in = r_poly * std::cos(M_PI / 64);
  const double rho = std::sqrt((r_in - 0.01) * (r_in - 0.01) - 0.35 * 0.35) - 0.45;
  auto check = [&](double x, double y, double turn, const std::string& where) {
    const double c = std::cos(turn), sn = std::sin(turn);
    BodySpec b = pressed_in(0.9, 0.7, 0.35, {c, -sn, 0, sn, c, 0, 0, 0, 1}, 0.05);
    rubble::mesh::move_block(b.block, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {x, y, 0});
    const Model3D m({b}, {holed}, s);
    EXPECT_EQ(m.contact_stats().plane_contacts, 0) << where;
    EXPECT_EQ(norm(m.plane_force(0)), 0.0) << where;
    EXPECT_FALSE(std::isfinite(m.live_step_bound().dt)) << where;
  };
  for (int k = 0; k < 16; ++k) {
    const double a = k * M_PI / 8 + 0.1;
    check(rho * std::cos(a), rho * std::sin(a), a, "at the rim, " + std::to_string(k));
  }
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      check(0.3 * i, 0.2 * j, 0.4 * i + 0.3 * j, "inside, " + std::to_string(3 * i + j));
}

// A block whose centre of mass lies 0.1 m inside the edge of a plate stays
// on it; 0.1 m beyond the edge it tips over the edge (turns by more than 10
// degrees in 0.12 s), while on an infinite plane it would not move; then
// it slides off past the edge, pushed out of the plate's side where it
// reaches under it, and falls (its centre 0.3 m down after 0.6 s, no stop).
TEST(Model3D, ABlockTipsOverAPlateEdgeOnlyWhenItsCentreIsBeyondIt) {
  Setup3D s = ice();
  s.contact.friction = 0.5;
  s.contact.damping = 1e7;
  s.boundary_length = 0.05;
  PlaneSpec plate = floor_plane();
  plate.shape = rubble::dem3d::PlateShape::rectangle;
  plate.size[0] = 2.0;
  plate.size[1] = 2.0; // the edge at x = 1
  const double a = 0.4, c = 0.1;
  const double depth = 917 * a * a * c * g0 / (s.contact.penalty / 0.05 * a * a / 2);
  // The block's vertical extent: c upright, a sin(t) + c cos(t) tilted by t
  // (0.168 m at 10 degrees).
  double centre_z = 0;
  auto extent_after = [&](double x, double t_end = 0.12) {
    Model3D m({cuboid(a, a, c, {x, 0, c / 2 - 0.5 * depth})}, {plate}, s);
    const double dt = 0.5 * m.step_bound().dt;
    try {
      while (m.time() < t_end) m.step(dt);
    } catch (const rubble::RunError& e) {
      ADD_FAILURE() << "x = " << x << ": " << e.what();
    }
    centre_z = m.centre(0)[2];
    double lo = 1e300, hi = -1e300;
    for (std::size_t n = 2; n < m.nodes().size(); n += 3) {
      lo = std::min(lo, m.nodes()[n]);
      hi = std::max(hi, m.nodes()[n]);
    }
    return hi - lo;
  };
  EXPECT_LT(extent_after(0.9), 0.102);
  EXPECT_GT(extent_after(1.1), 0.168);
  extent_after(1.1, 0.6);
  EXPECT_LT(centre_z, -0.3);
}

// The solid volume of the blocks inside a control box (porosity) is exact:
// a unit cube [0, 1]^3 in the box [0.5, 2] x [-1, 2] x [0.25, 0.75] has 0.25
// m^3 in it, whatever its split; a box holding the whole of a tilted block
// has its whole volume; 1e-14 (round-off).
TEST(Model3D, TheSolidVolumeInABoxIsExact) {
  Setup3D s = ice();
  s.gravity = {0, 0, 0};
  BodySpec b;
  b.block = rubble::mesh::cuboid_block(1, 1, 1, 5, 3, 3, 2);
  Model3D m({b}, {}, s);
  EXPECT_NEAR(m.solid_volume_in_box({0.5, -1, 0.25}, {2, 2, 0.75}), 0.25, 1e-14);
  BodySpec t = cuboid(0.4, 0.3, 0.2, {0, 0, 0});
  rubble::mesh::rotate_block(t.block, {0.8, -0.6, 0, 0.6, 0.8, 0, 0, 0, 1}, {0, 0, 0});
  Model3D n({t}, {}, s);
  EXPECT_NEAR(n.solid_volume_in_box({-1, -1, -1}, {1, 1, 1}), 0.4 * 0.3 * 0.2, 1e-14);
}

// Outlines for drawing: a 4 x 4 m plate with a round hole is its four
// corners and the hole's 64-gon (of the disc's area, centred on the hole);
// an infinite plane a square of the given half side about the projection
// of the given centre.
TEST(Model3D, PlaneOutlinesForDrawing) {
  Setup3D s = ice();
  PlaneSpec plate = floor_plane();
  plate.shape = rubble::dem3d::PlateShape::rectangle;
  plate.size[0] = plate.size[1] = 4.0;
  plate.hole = rubble::dem3d::PlateShape::disc;
  plate.hole_size[0] = 1.0;
  plate.hole_centre[0] = 0.5;
  PlaneSpec wall;
  wall.name = "wall";
  wall.point = {3, 0, 0};
  wall.normal = {-1, 0, 0};
  Model3D m({cuboid(0.4, 0.4, 0.1, {0, 0, 0.5})}, {plate, wall}, s);
  std::vector<double> outer, hole;
  m.plane_outline(0, {0, 0, 0}, 1.0, outer, hole);
  ASSERT_EQ(outer.size(), 12u);
  for (std::size_t k = 0; k < 12; k += 3) {
    EXPECT_NEAR(std::abs(outer[k]), 2, 1e-15);
    EXPECT_NEAR(std::abs(outer[k + 1]), 2, 1e-15);
    EXPECT_EQ(outer[k + 2], 0);
  }
  ASSERT_EQ(hole.size(), 3u * 64);
  double cx = 0, area = 0;
  for (std::size_t k = 0; k < 64; ++k) {
    const std::size_t j = (k + 1) % 64;
    cx += hole[3 * k] / 64;
    area += 0.5 * (hole[3 * k] * hole[3 * j + 1] - hole[3 * j] * hole[3 * k + 1]);
  }
  EXPECT_NEAR(cx, 0.5, 1e-12);
  EXPECT_NEAR(area, M_PI / 4, 1e-12);
  m.plane_outline(1, {0, 1, 2}, 1.5, outer, hole);
  ASSERT_EQ(outer.size(), 12u);
  EXPECT_TRUE(hole.empty());
  for (std::size_t k = 0; k < 12; k += 3) {
    EXPECT_NEAR(outer[k], 3, 1e-15);
    EXPECT_NEAR(std::abs(outer[k + 1] - 1) + std::abs(outer[k + 2] - 2), 3, 1e-12);
  }
}

// Bad input is refused with a message naming what is wrong.
TEST(Model3D, BadInputIsRefusedByName) {
  Setup3D s = ice();
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const rubble::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // Overlapping blocks at the start.
  EXPECT_NE(
      message([&] {
        Model3D({cuboid(0.4, 0.4, 0.4, {0, 0, 0}), cuboid(0.4, 0.4, 0.4, {0.3, 0, 0})}, {}, s);
      }).find("blocks 0 and 1 overlap"),
      std::string::npos);
  // A block deep in a plane.
  EXPECT_NE(message([&] {
              Model3D({cuboid(0.4, 0.4, 0.4, {0, 0, 0})}, {floor_plane()}, s);
            }).find("deep in plane 'floor'"),
            std::string::npos);
  // A non-convex block: the middle top nodes of a 2 x 1 x 1 grid lowered.
  BodySpec nc;
  nc.block = rubble::mesh::cuboid_block(2, 1, 1, 6, 2, 1, 1);
  for (std::size_t n = 0; n < nc.block.nodes.size(); n += 3)
    if (nc.block.nodes[n] == 1 && nc.block.nodes[n + 2] == 1) nc.block.nodes[n + 2] = 0.8;
  EXPECT_NE(message([&] { Model3D({nc}, {}, s); }).find("is not convex"), std::string::npos);
  // An inverted tetrahedron.
  BodySpec inv = cuboid(0.4, 0.4, 0.4, {0, 0, 0});
  std::swap(inv.block.tets[0], inv.block.tets[1]);
  EXPECT_NE(message([&] { Model3D({inv}, {}, s); }).find("block 0"), std::string::npos);
  // A free block without density, a bad penalty, an unknown material.
  EXPECT_NE(message([&] {
              Model3D({cuboid(0.4, 0.4, 0.4, {0, 0, 0})}, {}, ice(0));
            }).find("needs a density > 0"),
            std::string::npos);
  Setup3D bad = ice();
  bad.contact.penalty = -1;
  EXPECT_NE(message([&] {
              Model3D({cuboid(0.4, 0.4, 0.4, {0, 0, 0})}, {}, bad);
            }).find("penalty"),
            std::string::npos);
  BodySpec other = cuboid(0.4, 0.4, 0.4, {0, 0, 0});
  other.material = 3;
  EXPECT_NE(message([&] { Model3D({other}, {}, s); }).find("material 3"), std::string::npos);
}

// A penetration past h/8 (phi > 1/2) stops the run naming the two blocks
// and the time: a fast block into another with a soft penalty.
TEST(Model3D, APenetrationPastAnEighthOfTheHeightStopsTheRun) {
  Setup3D s = ice();
  s.gravity = {0, 0, 0};
  s.contact.penalty = 1e3;
  BodySpec a = cuboid(0.4, 0.4, 0.4, {0, 0, 0});
  BodySpec b = cuboid(0.4, 0.4, 0.4, {0.41, 0, 0});
  a.velocity = {5, 0, 0};
  Model3D m({a, b}, {}, s);
  try {
    for (int i = 0; i < 10000; ++i) m.step(1e-4);
    FAIL() << "no error";
  } catch (const rubble::RunError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("blocks 0 and 1"), std::string::npos) << w;
    EXPECT_NE(w.find("h/8"), std::string::npos) << w;
  }
}

} // namespace

// The load passes are listed once from what the scene has, in their
// order, and only those run: a lone block in vacuum has gravity alone;
// two blocks on a floor in water have gravity, water, block pairs and
// planes, with mass damping in second place while it is set; without
// gravity a lone block has no pass and keeps its velocity exactly.
TEST(Model3D, LoadPassesFollowWhatTheSceneHas) {
  using P = Model3D::LoadPass;
  auto list = [](const Model3D& m) { return std::vector<P>(m.passes().begin(), m.passes().end()); };
  Setup3D s = ice();
  {
    const Model3D m({cuboid(0.4, 0.3, 0.2, {0, 0, 1})}, {}, s);
    EXPECT_EQ(list(m), (std::vector<P>{P::gravity}));
    EXPECT_EQ(m.describe_passes(), "gravity");
  }
  Setup3D w = s;
  w.water = true;
  Model3D m({cuboid(0.4, 0.3, 0.2, {0, 0, 0.5}), cuboid(0.4, 0.3, 0.2, {1, 0, 0.5})},
            {floor_plane()}, w);
  EXPECT_EQ(list(m), (std::vector<P>{P::gravity, P::water, P::block_pairs, P::planes}));
  m.set_mass_damping(2.0);
  EXPECT_EQ(list(m),
            (std::vector<P>{P::gravity, P::mass_damping, P::water, P::block_pairs, P::planes}));
  EXPECT_NE(m.describe_passes().find("mass damping (2 1/s)"), std::string::npos)
      << m.describe_passes();
  m.set_mass_damping(0);
  EXPECT_EQ(list(m), (std::vector<P>{P::gravity, P::water, P::block_pairs, P::planes}));
  Setup3D vacuum = s;
  vacuum.gravity = {0, 0, 0};
  BodySpec b = cuboid(0.4, 0.3, 0.2, {0, 0, 1});
  b.velocity = {0.25, -0.5, 1.0};
  Model3D free({b}, {}, vacuum);
  EXPECT_TRUE(free.passes().empty());
  EXPECT_EQ(free.describe_passes(), "none");
  for (int i = 0; i < 100; ++i) free.step(1e-3);
  EXPECT_EQ(free.velocity(0)[0], 0.25);
  EXPECT_EQ(free.velocity(0)[2], 1.0);
}
