// Tests of a plate's potential near its outline and its hole's rim
// (rubble/contact/plate_band3d.h through dem3d::Model3D): phi = min(d, e,
// h) / L_b vanishes on the outline and the rim, so a block reaching there
// feels the gradient of one continuous energy. Checked against finite
// differences of the model's own energy (force and moment; a potential
// acting along the normal only fails them), and for the energy balance of
// a block that runs into a plate's side from beside it.

#include "rubble/dem3d/model3d.h"
#include "rubble/mesh/blocks3d.h"
#include "rubble/rigid/rotation3d.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace {

using rubble::dem3d::BodySpec;
using rubble::dem3d::Model3D;
using rubble::dem3d::PlaneSpec;
using rubble::dem3d::PlateShape;
using rubble::dem3d::Setup3D;
using rubble::dem3d::Vec3;

// Ice, penalty 1e6 Pa, L_b 0.1 m, no gravity, damping or friction: the
// plate's penalty alone acts.
Setup3D quiet() {
  Setup3D s;
  s.material_names = {"ice"};
  s.density = {917};
  s.contact.penalty = 1e6;
  s.boundary_length = 0.1;
  s.gravity = {0, 0, 0};
  return s;
}

// A plate in z = 0 facing down (blocks below it; a block reaching above
// z = 0 within the outline is inside).
PlaneSpec cover(PlateShape shape, double size, PlateShape hole = PlateShape::none,
                double hole_size = 0) {
  PlaneSpec p;
  p.name = "cover";
  p.normal = {0, 0, -1};
  p.shape = shape;
  p.size[0] = p.size[1] = size;
  p.hole = hole;
  p.hole_size[0] = p.hole_size[1] = hole_size;
  return p;
}

// A 0.2 x 0.15 x 0.1 m cuboid centred at c, turned by the rotation vector
// w [rad] about its centre.
BodySpec block(const Vec3& c, const Vec3& w) {
  BodySpec b;
  const double a = 0.2, bb = 0.15, h = 0.1;
  b.block = rubble::mesh::cuboid_block(a, bb, h, 6, 2, 2, 1);
  rubble::mesh::move_block(b.block, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {-a / 2, -bb / 2, -h / 2});
  const double wn = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  std::array<double, 9> r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  if (wn > 0)
    r = rubble::rigid::rotation_matrix(
        rubble::rigid::quat_from_axis_angle({w[0] / wn, w[1] / wn, w[2] / wn}, wn));
  rubble::mesh::move_block(b.block, r, {c[0], c[1], c[2]});
  return b;
}

struct Loads {
  double energy;
  Vec3 force, torque;
};

Loads loads_at(const PlaneSpec& plate, const Vec3& c, const Vec3& w) {
  Model3D m({block(c, w)}, {plate}, quiet());
  return {m.energies().contact, m.force(0), m.torque(0)};
}

// Force and moment against central differences of the energy in the
// three translations and the three rotations (about the block's centre,
// the rotation vector composed with the pose's). The energy is C1 (phi
// is continuous) and piecewise smooth, so the differences at step 1e-7
// m (rad) agree to 1e-5 of the largest component (measured 1e-8 to 1e-7).
void expect_gradient(const PlaneSpec& plate, const Vec3& c, const Vec3& w) {
  const Loads at = loads_at(plate, c, w);
  ASSERT_GT(at.energy, 0);
  const double f_scale =
      std::max({std::abs(at.force[0]), std::abs(at.force[1]), std::abs(at.force[2])});
  const double m_scale = std::max(
      {std::abs(at.torque[0]), std::abs(at.torque[1]), std::abs(at.torque[2]), 0.1 * f_scale});
  const double h = 1e-7;
  for (int k = 0; k < 3; ++k) {
    Vec3 cp = c, cm = c;
    cp[k] += h;
    cm[k] -= h;
    const double dE = (loads_at(plate, cp, w).energy - loads_at(plate, cm, w).energy) / (2 * h);
    EXPECT_NEAR(-dE, at.force[k], 1e-5 * f_scale) << "translation " << k;
  }
  // A small rotation dq about axis k applied after the pose's: w' from
  // composing the quaternions.
  const rubble::rigid::Quat q0 = [&] {
    const double wn = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    return wn > 0 ? rubble::rigid::quat_from_axis_angle({w[0] / wn, w[1] / wn, w[2] / wn}, wn)
                  : rubble::rigid::Quat{1, 0, 0, 0};
  }();
  auto rotated = [&](int k, double angle) {
    Vec3 axis{0, 0, 0};
    axis[k] = 1;
    const rubble::rigid::Quat q =
        rubble::rigid::quat_mul(rubble::rigid::quat_from_axis_angle(axis, angle), q0);
    const double s = std::sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    const double ang = 2 * std::atan2(s, q[0]);
    return s > 0 ? Vec3{ang * q[1] / s, ang * q[2] / s, ang * q[3] / s} : Vec3{0, 0, 0};
  };
  for (int k = 0; k < 3; ++k) {
    const double dE =
        (loads_at(plate, c, rotated(k, h)).energy - loads_at(plate, c, rotated(k, -h)).energy) /
        (2 * h);
    EXPECT_NEAR(-dE, at.torque[k], 1e-5 * m_scale) << "rotation " << k;
  }
}

// Straddling a rectangle's side (x = 0.5), its top 3 mm above the plate's
// face, turned a little: the force has the in-plane part that pushes the
// block out across the side.
TEST(PlateBand3D, ForceAndMomentAreTheEnergysGradientAtASide) {
  const PlaneSpec plate = cover(PlateShape::rectangle, 1.0);
  const Vec3 c{0.52, 0.1, -0.047}, w{0.02, -0.03, 0.1};
  expect_gradient(plate, c, w);
  EXPECT_GT(loads_at(plate, c, w).force[0], 0) << "pushed out across the side";
}

// Over a rectangle's corner (0.5, 0.5).
TEST(PlateBand3D, ForceAndMomentAreTheEnergysGradientAtACorner) {
  expect_gradient(cover(PlateShape::rectangle, 1.0), {0.49, 0.51, -0.048}, {0.03, 0.02, 0.4});
}

// Across the rim of a round hole (diameter 0.6 m) in a round plate, and
// across a disc plate's outline.
TEST(PlateBand3D, ForceAndMomentAreTheEnergysGradientAtRoundRims) {
  expect_gradient(cover(PlateShape::disc, 3.0, PlateShape::disc, 0.6), {0.31, 0.05, -0.048},
                  {0.02, 0.03, 0.7});
  expect_gradient(cover(PlateShape::disc, 1.0), {0.33, 0.33, -0.048}, {-0.02, 0.01, 0.2});
  // Across a square hole's corner.
  expect_gradient(cover(PlateShape::rectangle, 3.0, PlateShape::rectangle, 0.6),
                  {0.3, -0.31, -0.048}, {0.01, 0.03, -0.3});
}

// A block running into a plate's side from beside it, its top 3 mm above
// the face, at 0.05 m/s, no damping or friction: it is pushed back out (or
// under) by the band's force, and the energy stays balanced: the residual
// below 1e-6 of its kinetic energy over the passage (a conservative
// potential under the step's O(dt^2) error).
TEST(PlateBand3D, ABlockRunningIntoASideKeepsItsEnergy) {
  const PlaneSpec plate = cover(PlateShape::rectangle, 1.0);
  BodySpec b = block({0.62, 0, -0.047}, {0, 0, 0.05});
  b.velocity = {-0.05, 0, 0};
  Model3D m({b}, {plate}, quiet());
  const double e0 = m.energies().kinetic;
  double peak = 0, worst = 0;
  const double dt = 2e-5;
  while (m.time() < 1.0) {
    m.step(dt);
    peak = std::max(peak, m.energies().contact);
    worst = std::max(worst, std::abs(m.energies().residual));
  }
  EXPECT_GT(peak, 1e-3 * e0) << "the block met the side";
  EXPECT_LT(worst, 1e-6 * e0);
}

} // namespace
