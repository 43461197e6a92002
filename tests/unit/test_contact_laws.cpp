// The contact laws at one point (contact/laws.h) against hand-computed
// values: Eq. 3.3 damping shared by penalty load, the no-tension rule
// (Eq. 3.4), regularised friction with its stability bound, and the
// stick-slip spring with its energy bookkeeping.
#include "rubble/contact/laws.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace rubble::contact::law;

TEST(ContactLaws, DampingIsSharedByPenaltyLoad) {
  // c Gamma_o / sum q: 2e3 N s/m^4 x 1e-4 m^2 / 40 N/m = 5e-3 s/m.
  EXPECT_DOUBLE_EQ(damping_per_load(2e3, 1e-4, 40.0), 5e-3);
  EXPECT_EQ(damping_per_load(0.0, 1e-4, 40.0), 0.0); // no damping
  EXPECT_EQ(damping_per_load(2e3, 1e-4, 0.0), 0.0);  // no load: nothing to share
}

TEST(ContactLaws, NormalLoadPushesAndNeverPulls) {
  const double q = 100.0, cq = 0.01; // N/m, s/m
  // Still: the penalty alone.
  EXPECT_DOUBLE_EQ(normal_load(q, cq, 0.0), -100.0);
  // Approaching at 2 m/s: damping adds cq q vn = 2 N/m to the push.
  EXPECT_DOUBLE_EQ(normal_load(q, cq, 2.0), -102.0);
  // Separating at 50 m/s: damping would cut the push by 50 N/m.
  EXPECT_DOUBLE_EQ(normal_load(q, cq, -50.0), -50.0);
  // Separating at 200 m/s: penalty plus damping would pull (+100 N/m):
  // the total is zero (Eq. 3.4), not a pull.
  EXPECT_EQ(normal_load(q, cq, -200.0), 0.0);
  EXPECT_EQ(normal_load(0.0, cq, 5.0), 0.0); // no penalty load, no force
}

TEST(ContactLaws, RegularizedFrictionOpposesSlidingAndStaysStable) {
  // |f_t| = mu N |v_t| / sqrt(|v_t|^2 + v_reg^2): mu = 0.5, N = 10 N/m,
  // v_t = 3 m/s, v_reg = 4 m/s: c = -5 / 5 = -1 N s/m^2, |f_t| = 3 N/m.
  double c = 1;
  ASSERT_TRUE(regularized_friction(0.5, 10.0, 9.0, 16.0, 0.0, c));
  EXPECT_DOUBLE_EQ(c, -1.0);
  // Far above v_reg the force approaches mu N: v_t = 1e3 m/s.
  ASSERT_TRUE(regularized_friction(0.5, 10.0, 1e6, 16.0, 0.0, c));
  EXPECT_NEAR(-c * 1e3, 5.0, 5.0 * 1e-5); // mu N (1 - 8e-6)
  // The stability bound: the rate mu N / den never exceeds m / dt
  // (dt_over_mass = 1 s m/kg here, mu N dt / m = 5 m/s > sqrt(25)).
  ASSERT_TRUE(regularized_friction(0.5, 10.0, 9.0, 16.0, 2.0, c));
  EXPECT_DOUBLE_EQ(c, -0.5); // den = mu N dt/m = 10
  // No load, no regularisation, no motion: nothing to divide by.
  EXPECT_FALSE(regularized_friction(0.5, 0.0, 0.0, 0.0, 0.0, c));
}

TEST(ContactLaws, StickSlipSticksBelowTheCapAndSlipsAtIt) {
  const double mu = 0.3, k = 1e6, n = 1000.0; // cap 300 N/m
  double spring = 0, slip = 0;
  // A 1e-4 m increment: trial -100 N/m, within the cap: it sticks.
  double f = stick_slip(0.0, n, 1e-4, mu, k, spring, slip);
  EXPECT_DOUBLE_EQ(f, -100.0);
  EXPECT_DOUBLE_EQ(spring, 100.0 * 100.0 / (2 * k));
  EXPECT_EQ(slip, 0.0);
  // A further 5e-4 m: trial -600, capped at -300; the slip dissipates
  // (trial - f)(f_old + f) / (2 k) = (-300)(-400) / 2e6 = 0.06 J/m.
  spring = 0;
  f = stick_slip(f, n, 5e-4, mu, k, spring, slip);
  EXPECT_DOUBLE_EQ(f, -300.0);
  EXPECT_DOUBLE_EQ(slip, 0.06);
  // The energy identity of the increment: the friction force's work on
  // the contactor with the trapezoid force (f_old + f) / 2 over du equals
  // -(spring energy change) - slip.
  const double f_old = -100.0, du = 5e-4;
  const double work = 0.5 * (f_old + f) * du;
  EXPECT_NEAR(work, -(spring_energy(f, k) - spring_energy(f_old, k)) - slip, 1e-15);
  // A reversed increment unloads elastically: 2e-4 m back gives -100.
  double s2 = 0, d2 = 0;
  EXPECT_DOUBLE_EQ(stick_slip(f, n, -2e-4, mu, k, s2, d2), -100.0);
  EXPECT_EQ(d2, 0.0);
  // The normal load gone: the force drops to zero, its energy dissipated.
  double s3 = 0, d3 = 0;
  EXPECT_EQ(stick_slip(-100.0, 0.0, 0.0, mu, k, s3, d3), 0.0);
  EXPECT_DOUBLE_EQ(d3, spring_energy(-100.0, k));
  EXPECT_EQ(s3, 0.0);
}
