// Stability of the 3D DEM at its step bound (issue 22): a stack of five
// slabs resting on a floor, stepped at safety 1 (dt = the bound) for 10^5
// steps, neither gains energy nor falls apart.

#include "rubble/common/error.h"
#include "rubble/dem3d/model3d.h"
#include "rubble/mesh/blocks3d.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace rubble;

// Five 0.4 x 0.4 x 0.1 m slabs of ice, each 0.1 mm above the one below
// (the lowest 0.1 mm above the floor), turned by a few tenths of a degree,
// with Eq. 3.3 damping and friction: at dt = the bound for 10^5 steps (2 s)
// the energy balance holds to 1e-3 of the stack's potential scale m g c
// (5 blocks: a growing instability would take it far beyond), every slab
// stays on the one below (its centre within 1 cm of the axis, the order
// kept) and the stack comes to rest (E_kin below 1e-3 m g c).
TEST(Dem3DStability, AFiveSlabStackAtSafetyOneKeepsItsEnergy) {
  dem3d::Setup3D s;
  s.material_names = {"ice"};
  s.density = {917};
  s.contact.penalty = 1e7;
  s.contact.damping = 1e8;
  s.contact.friction = 0.5;
  std::vector<dem3d::BodySpec> bodies;
  for (int k = 0; k < 5; ++k) {
    dem3d::BodySpec b;
    b.block = mesh::cuboid_block(0.4, 0.4, 0.1);
    const double t = 0.004 * (k % 2 ? 1 : -1);
    mesh::move_block(b.block, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {-0.2, -0.2, -0.05});
    mesh::move_block(b.block, {std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t), 0, 0, 0, 1},
                     {0.0, 0.0, 0.05 + 0.1001 * k + 1e-4});
    bodies.push_back(b);
  }
  dem3d::PlaneSpec floor;
  floor.name = "floor";
  dem3d::Model3D m(bodies, {floor}, s);
  const double dt = m.step_bound().dt;
  const double scale = m.mass(0) * 9.81 * 0.1;
  double worst = 0;
  for (int i = 0; i < 100000; ++i) {
    m.step(dt);
    worst = std::max(worst, std::abs(m.energies().residual));
  }
  EXPECT_LT(worst, 1e-3 * scale);
  for (int k = 0; k < 5; ++k) {
    const auto c = m.centre(k);
    EXPECT_LT(std::hypot(c[0], c[1]), 0.01) << k;
    if (k > 0) {
      EXPECT_GT(c[2], m.centre(k - 1)[2] + 0.09) << k;
    }
  }
  EXPECT_LT(m.energies().kinetic, 1e-3 * scale);
}

} // namespace
