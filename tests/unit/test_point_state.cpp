// The dimension-generic point state and its kernels (solve/point_state.h),
// and the energy ledger both explicit models close their balance with
// (solve/energy_ledger.h), against hand-computed values.
#include "rubble/solve/energy_ledger.h"
#include "rubble/solve/point_state.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace rubble::solve;

// Masses and their inverses; a point without mass has inverse 0 (a
// prescribed node: no force moves it).
TEST(PointState, MassesAndTheirInverses) {
  PointState<3> s;
  s.resize(3);
  EXPECT_EQ(s.size(), 3);
  EXPECT_EQ(s.x.size(), 9u);
  s.set_masses({2.0, 0.0, 0.5});
  EXPECT_EQ(s.inv_m[0], 0.5);
  EXPECT_EQ(s.inv_m[1], 0.0);
  EXPECT_EQ(s.inv_m[2], 2.0);
  s.x[3] = 1.5;
  EXPECT_EQ(s.xp(1)[0], 1.5);
}

// Under a constant acceleration the leapfrog started from v(-1/2) = v0 -
// a dt / 2 puts x(n) on the exact parabola x0 + v0 t + a t^2 / 2 (its
// error terms vanish for constant a): 1e-12 relative leaves only round-off
// of 1,000 additions.
TEST(PointState, TheLeapfrogIsExactUnderAConstantAcceleration) {
  const double dt = 1e-3, a[2] = {0.3, -9.81}, v0[2] = {2.0, 1.0};
  double x[2] = {0.1, 0.2}, v[2];
  for (int d = 0; d < 2; ++d) v[d] = v0[d] - 0.5 * dt * a[d];
  double sum = 0;
  for (int n = 0; n < 1000; ++n) sum = points::leapfrog<2>(x, v, a, dt);
  const double t = 1000 * dt;
  EXPECT_NEAR(x[0], 0.1 + v0[0] * t + 0.5 * a[0] * t * t, 1e-12 * 3);
  EXPECT_NEAR(x[1], 0.2 + v0[1] * t + 0.5 * a[1] * t * t, 1e-12 * 5);
  // v(n+1/2) after the last step, and the returned sum of its components.
  EXPECT_NEAR(v[1], v0[1] + a[1] * (t - 0.5 * dt), 1e-12 * 10);
  EXPECT_EQ(sum, v[0] + v[1]);
}

// kick, drift, accelerate and mass damping, component by component.
TEST(PointState, KernelsActOnEveryComponent) {
  double v[3] = {1, 2, 3}, x[3] = {0, 0, 0};
  const double f[3] = {4, -2, 1};
  points::kick<3>(v, f, 0.5);
  EXPECT_EQ(v[0], 3.0);
  EXPECT_EQ(v[1], 1.0);
  EXPECT_EQ(v[2], 3.5);
  points::drift<3>(x, v, 2.0);
  EXPECT_EQ(x[0], 6.0);
  EXPECT_EQ(x[2], 7.0);
  double acc[3];
  points::accelerate<3>(acc, f, 0.25);
  EXPECT_EQ(acc[0], 1.0);
  EXPECT_EQ(acc[1], -0.5);
  // c = alpha m = 2: f -= 2 v, dissipation rate 2 |v|^2 = 2 (9 + 1 + 12.25).
  double g[3] = {0, 0, 0};
  EXPECT_EQ(points::damp<3>(g, v, 2.0), 44.5);
  EXPECT_EQ(g[0], -6.0);
  EXPECT_EQ(g[2], -7.0);
  EXPECT_EQ(points::dot<2>(f, f), 20.0);
}

// The ledger: E(0) from the first state, work and dissipation summed, and
// the residual E - E(0) - W + D (+ the bonds' dissipation); a loss before
// E(0) is set is not counted (it is already missing from E(0)).
TEST(EnergyLedger, ClosesTheBalance) {
  EnergyLedger l;
  EXPECT_FALSE(l.started());
  l.add_loss(5.0); // before E(0): not counted
  EXPECT_EQ(l.dissipated(), 0.0);
  Energies e;
  e.kinetic = 10;
  e.gravity = -4;
  l.start(e.total());
  EXPECT_TRUE(l.started());
  EXPECT_EQ(l.reference(), 6.0);
  l.add_work(3.0);
  l.add_dissipation(1.0);
  l.add_loss(0.5);
  // The state after: kinetic 7.5, gravity -4: 3.5 - 6 - 3 + 1.5 = -4.
  e.kinetic = 7.5;
  EXPECT_EQ(l.residual(e), -4.0);
  e.bond_dissipated = 4.0;
  const Energies c = l.closed(e);
  EXPECT_EQ(c.work_in, 3.0);
  EXPECT_EQ(c.dissipated, 1.5);
  EXPECT_EQ(c.residual, 0.0);
  // A snapshot's state comes back; clear() forgets all of it.
  EnergyLedger r;
  r.restore(l.reference(), l.started(), l.work_in(), l.dissipated());
  EXPECT_EQ(r.residual(e), l.residual(e));
  r.clear();
  EXPECT_FALSE(r.started());
  EXPECT_EQ(r.work_in(), 0.0);
}
