// Tests of the NO_SQUISH rigid-body rotation (rubble/rigid/rotation3d.h):
// conservation in free rotation, Euler's precession of a symmetric top, the
// growth rate of the intermediate-axis instability, second-order
// convergence, time reversibility, and the torque kick.

#include "rubble/rigid/rotation3d.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

namespace {

/// A value for RecordProperty, in scientific notation.
std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

using namespace rubble::rigid;

double norm(const Vec3& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}
Vec3 sub(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}

/// Principal moments of a 1.0 x 0.6 x 0.2 m ice cuboid (917 kg/m^3).
Vec3 cuboid_moments() {
  const double a = 1.0, b = 0.6, c = 0.2, m = 917 * a * b * c;
  return {m / 12 * (b * b + c * c), m / 12 * (a * a + c * c), m / 12 * (a * a + b * b)};
}

/// A generic orientation.
Quat q_start() {
  return quat_normalized({0.8, 0.3, -0.4, 0.2});
}

TEST(Rotation3D, QuaternionAlgebra) {
  const Quat q = q_start();
  const auto r = rotation_matrix(q);
  // R orthonormal, rotate() agrees with R, rotate_back() inverts it.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += r[3 * k + i] * r[3 * k + j];
      EXPECT_NEAR(s, i == j ? 1.0 : 0.0, 1e-15);
    }
  const Vec3 v = {0.3, -1.2, 2.5};
  const Vec3 w = rotate(q, v);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(w[i], r[3 * i] * v[0] + r[3 * i + 1] * v[1] + r[3 * i + 2] * v[2], 1e-15);
  const Vec3 back = rotate_back(q, w);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(back[i], v[i], 1e-15);
  // Matrix -> quaternion -> matrix, in all four branches of Shepperd's method.
  for (const Quat& qq :
       {q, quat_from_axis_angle({1, 0, 0}, 3.0), quat_from_axis_angle({0, 1, 0}, 3.0),
        quat_from_axis_angle({0, 0, 1}, 3.0), Quat{1, 0, 0, 0}}) {
    const Quat q2 = quat_from_matrix(rotation_matrix(qq));
    const double sgn = quat_dot(q2, qq) < 0 ? -1 : 1;
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(q2[i], sgn * qq[i], 1e-15);
  }
  // P_k q = q (0, e_k); the momentum of L_b gives back L_b, in the body and
  // (rotated) in the world.
  for (int k = 0; k < 3; ++k) {
    Quat ek = {0, 0, 0, 0};
    ek[k + 1] = 1;
    const Quat a = quat_permute(k, q), b = quat_mul(q, ek);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(a[i], b[i]);
  }
  const Vec3 lb = {1.5, -0.5, 0.25};
  const Quat p = conjugate_momentum(q, lb);
  const Vec3 l2 = body_angular_momentum(q, p), lw = angular_momentum(q, p), lr = rotate(q, lb);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(l2[i], lb[i], 1e-15);
    EXPECT_NEAR(lw[i], lr[i], 1e-15);
  }
  EXPECT_NEAR(quat_dot(p, q), 0.0, 1e-15);
  // Angular velocity and energy.
  const Vec3 inertia = {2, 3, 5};
  const Vec3 omega = {0.4, -0.7, 1.1};
  const Quat p2 = conjugate_momentum_from_velocity(q, inertia, omega);
  const Vec3 om2 = angular_velocity(q, p2, inertia);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(om2[i], omega[i], 1e-15);
  const Vec3 wb = rotate_back(q, omega);
  EXPECT_NEAR(rotational_energy(q, p2, inertia),
              0.5 * (2 * wb[0] * wb[0] + 3 * wb[1] * wb[1] + 5 * wb[2] * wb[2]), 1e-14);
}

TEST(Rotation3D, FreeAsymmetricTopConservesMomentumEnergyBoundedNoDrift) {
  // 10^5 steps of the 1.0 x 0.6 x 0.2 m cuboid at |omega| dt = 0.01.
  // - World angular momentum: every sub-rotation keeps it exactly, so only
  //   round-off accumulates (a random walk of 5 x 10^5 rotations, each
  //   rounding at 1e-16: about 1e-13); tolerance 1e-11 relative.
  // - |q| = 1: each sub-rotation is a rotation in the (q, P_k q) plane, so
  //   |q| also only random-walks: 1e-12.
  // - Kinetic energy: not a conserved quantity of the splitting, but a
  //   symplectic scheme keeps a modified energy within O((omega dt)^2) of it
  //   for all time: |dE|/E < 1e-4, and no drift: the mean error over the
  //   last 10^4 steps equals that over the first 10^4 steps to a tenth of the
  //   oscillation's amplitude (a drift as small as 1e-3 of the amplitude per
  //   10^4 steps would fail it).
  const Vec3 inertia = cuboid_moments();
  Quat q = q_start();
  const Vec3 omega_body = {0.6, 0.5, 0.62};
  const double om = norm(omega_body), dt = 0.01 / om;
  Quat p = conjugate_momentum(
      q, {inertia[0] * omega_body[0], inertia[1] * omega_body[1], inertia[2] * omega_body[2]});
  const Vec3 l0 = angular_momentum(q, p);
  const double e0 = rotational_energy(q, p, inertia);
  const int steps = 100000, window = 10000;
  double max_dl = 0, max_dq = 0, max_de = 0, mean_first = 0, mean_last = 0;
  for (int n = 1; n <= steps; ++n) {
    free_rotation(q, p, inertia, dt);
    const double de = (rotational_energy(q, p, inertia) - e0) / e0;
    max_de = std::max(max_de, std::abs(de));
    if (n <= window) mean_first += de / window;
    if (n > steps - window) mean_last += de / window;
    if (n % 100 == 0) {
      max_dl = std::max(max_dl, norm(sub(angular_momentum(q, p), l0)) / norm(l0));
      max_dq = std::max(max_dq, std::abs(quat_norm(q) - 1));
    }
  }
  RecordProperty("max_dL_over_L", sci(max_dl));
  RecordProperty("max_dE_over_E", sci(max_de));
  RecordProperty("mean_dE_first_last", sci(mean_first) + " " + sci(mean_last));
  RecordProperty("max_dq", sci(max_dq));
  EXPECT_LT(max_dl, 1e-11);
  EXPECT_LT(max_dq, 1e-12);
  EXPECT_LT(max_de, 1e-4);
  EXPECT_GT(max_de, 0.0);
  EXPECT_LT(std::abs(mean_last - mean_first), 0.1 * max_de)
      << "first " << mean_first << " last " << mean_last << " amplitude " << max_de;
}

/// Precession rate of the body-frame angular velocity of a symmetric top
/// (I_1 = I_2) measured over time t_end with step dt.
double precession_rate(const Vec3& inertia, const Vec3& omega_body, double dt, double t_end) {
  Quat q = q_start();
  Quat p = conjugate_momentum(
      q, {inertia[0] * omega_body[0], inertia[1] * omega_body[1], inertia[2] * omega_body[2]});
  const int steps = static_cast<int>(std::lround(t_end / dt));
  Vec3 l = body_angular_momentum(q, p);
  double angle = 0, prev = std::atan2(l[1], l[0]);
  for (int n = 0; n < steps; ++n) {
    free_rotation(q, p, inertia, dt);
    l = body_angular_momentum(q, p);
    const double a = std::atan2(l[1], l[0]);
    double da = a - prev;
    if (da > std::numbers::pi) da -= 2 * std::numbers::pi;
    if (da < -std::numbers::pi) da += 2 * std::numbers::pi;
    angle += da;
    prev = a;
  }
  return angle / (steps * dt);
}

TEST(Rotation3D, SymmetricTopPrecessesAtEulersRateWithSecondOrderError) {
  // Euler's equations for I_1 = I_2: omega_3 is constant and (omega_1,
  // omega_2) turns about body axis 3 at Omega = (I_3 - I_1) / I_1 omega_3.
  // The splitting's error in the rate is O(dt^2): it must fall by 4 (3.6 to
  // 4.4) when dt halves, and be small at omega dt = 0.01.
  const double a = 0.4, c = 0.1, m = 917 * a * a * c; // a square slab
  const Vec3 inertia = {m / 12 * (a * a + c * c), m / 12 * (a * a + c * c), m / 12 * 2 * a * a};
  const Vec3 omega_body = {0.3, 0.0, 1.0};
  const double rate = (inertia[2] - inertia[0]) / inertia[0] * omega_body[2];
  const double t_end = 4 * 2 * std::numbers::pi / rate; // four precession periods
  const double om = norm(omega_body);
  const double e1 = precession_rate(inertia, omega_body, 0.01 / om, t_end) / rate - 1;
  const double e2 = precession_rate(inertia, omega_body, 0.005 / om, t_end) / rate - 1;
  RecordProperty("rate_error_dt", sci(e1));
  RecordProperty("rate_error_dt_half", sci(e2));
  EXPECT_LT(std::abs(e1), 1e-4);
  EXPECT_GT(std::abs(e2), 0.0);
  EXPECT_NEAR(e1 / e2, 4.0, 0.4) << e1 << " " << e2;
}

TEST(Rotation3D, IntermediateAxisGrowthRateAndStableAxes) {
  // Spin omega_0 about the intermediate axis with a 1e-6 rad/s perturbation
  // about the others: the perturbation grows as exp(sigma t),
  // sigma = omega_0 sqrt((I_2 - I_1)(I_3 - I_2) / (I_1 I_3)). Measured from
  // 1e-5 to 1e-3 rad/s (linear regime, the decaying mode gone): within 1%.
  // About the smallest and the largest axes it stays below 10 times its
  // start over 10^4 steps (about 16 turns).
  const Vec3 inertia = cuboid_moments();
  const double w0 = 1.0, dt = 0.01 / w0, eps = 1e-6;
  const double sigma = w0 * std::sqrt((inertia[1] - inertia[0]) * (inertia[2] - inertia[1]) /
                                      (inertia[0] * inertia[2]));
  auto perturbation = [&](const Quat& q, const Quat& p, int axis) {
    const Vec3 l = body_angular_momentum(q, p);
    double s = 0;
    for (int k = 0; k < 3; ++k)
      if (k != axis) s += (l[k] / inertia[k]) * (l[k] / inertia[k]);
    return std::sqrt(s);
  };
  {
    Quat q = q_start();
    Quat p = conjugate_momentum(q, {inertia[0] * eps, inertia[1] * w0, inertia[2] * eps});
    double t = 0, t1 = -1, d1 = 0, t2 = -1, d2 = 0;
    for (int n = 0; n < 200000 && t2 < 0; ++n) {
      free_rotation(q, p, inertia, dt);
      t += dt;
      const double d = perturbation(q, p, 1);
      if (t1 < 0 && d >= 1e-5) t1 = t, d1 = d;
      if (t2 < 0 && d >= 1e-3) t2 = t, d2 = d;
    }
    ASSERT_GT(t1, 0);
    ASSERT_GT(t2, t1);
    const double measured = std::log(d2 / d1) / (t2 - t1);
    RecordProperty("growth_rate_ratio", sci(measured / sigma));
    EXPECT_NEAR(measured / sigma, 1.0, 0.01);
  }
  for (int axis : {0, 2}) {
    Quat q = q_start();
    Vec3 lb = {inertia[0] * eps, inertia[1] * eps, inertia[2] * eps};
    lb[axis] = inertia[axis] * w0;
    Quat p = conjugate_momentum(q, lb);
    double worst = 0;
    for (int n = 0; n < 10000; ++n) {
      free_rotation(q, p, inertia, dt);
      worst = std::max(worst, perturbation(q, p, axis));
    }
    EXPECT_LT(worst, 10 * eps * std::sqrt(2.0)) << "axis " << axis;
  }
}

TEST(Rotation3D, SecondOrderConvergence) {
  // Orientation after t = 5 s against a run at dt / 16: the error falls by
  // 4 (3.5 to 4.5) per halving of dt. Error measure: the rotation angle
  // between the two orientations, 2 asin |vec(q_ref* q)|.
  const Vec3 inertia = cuboid_moments();
  const Vec3 omega_body = {0.6, 0.5, 0.62};
  const double t_end = 5.0;
  auto run = [&](double dt) {
    Quat q = q_start();
    Quat p = conjugate_momentum(
        q, {inertia[0] * omega_body[0], inertia[1] * omega_body[1], inertia[2] * omega_body[2]});
    const int steps = static_cast<int>(std::lround(t_end / dt));
    for (int n = 0; n < steps; ++n) free_rotation(q, p, inertia, dt);
    return q;
  };
  auto angle = [](const Quat& a, const Quat& b) {
    const Quat d = quat_mul(quat_conj(a), b);
    return 2 * std::asin(std::min(1.0, std::sqrt(d[1] * d[1] + d[2] * d[2] + d[3] * d[3])));
  };
  const Quat ref = run(0.05 / 16);
  const double e1 = angle(ref, run(0.05)), e2 = angle(ref, run(0.025)),
               e3 = angle(ref, run(0.0125));
  RecordProperty("errors", sci(e1) + " " + sci(e2) + " " + sci(e3));
  EXPECT_NEAR(e1 / e2, 4.0, 0.5);
  EXPECT_NEAR(e2 / e3, 4.0, 0.5);
}

TEST(Rotation3D, TimeReversible) {
  // N steps forward, momentum negated, N steps: back at the start with the
  // negated momentum. Each sub-rotation with -p is the inverse of the one
  // with p and the sequence 3, 2, 1, 2, 3 is a palindrome, so only round-off
  // separates the two: it random-walks (sqrt(N) eps) and the integrable
  // motion's phase error grows linearly with time, about N^(3/2) eps = 1e-10
  // for N = 10^4 (measured 3e-12; the non-palindromic order 3, 2, 1 misses
  // the start by 0.5). Tolerance 1e-10.
  const Vec3 inertia = cuboid_moments();
  const Quat q0 = q_start();
  const Quat p0 = conjugate_momentum(q0, {0.9 * inertia[0], -0.4 * inertia[1], 0.7 * inertia[2]});
  Quat q = q0, p = p0;
  const double dt = 0.01;
  const int steps = 10000;
  for (int n = 0; n < steps; ++n) free_rotation(q, p, inertia, dt);
  EXPECT_GT(std::abs(quat_dot(q, q0) - 1), 1e-3); // it went somewhere
  for (double& v : p) v = -v;
  for (int n = 0; n < steps; ++n) free_rotation(q, p, inertia, dt);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(q[i], q0[i], 1e-10);
    EXPECT_NEAR(p[i], -p0[i], 1e-10 * quat_norm(p0));
  }
  // The same with a torque-driven leapfrog (a position-dependent torque).
  q = q0, p = p0;
  const double k = 5.0;
  auto torque = [&](const Quat& qq) {
    const Vec3 u = rotate(qq, {0, 0, 1});  // body axis 3 in the world
    return Vec3{k * u[1], -k * u[0], 0.0}; // k u x z
  };
  auto step = [&] {
    torque_kick(q, p, torque(q), dt / 2);
    free_rotation(q, p, inertia, dt);
    torque_kick(q, p, torque(q), dt / 2);
  };
  for (int n = 0; n < steps; ++n) step();
  for (double& v : p) v = -v;
  for (int n = 0; n < steps; ++n) step();
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(q[i], q0[i], 1e-10);
    EXPECT_NEAR(p[i], -p0[i], 1e-10 * quat_norm(p0));
  }
}

TEST(Rotation3D, TorqueKickAndLeapfrogInAPotential) {
  const Vec3 inertia = cuboid_moments();
  Quat q = q_start();
  Quat p = conjugate_momentum(q, {0.3 * inertia[0], 0.8 * inertia[1], -0.2 * inertia[2]});
  // A kick changes the world angular momentum by exactly tau h and keeps
  // p . q = 0 (to round-off).
  const Vec3 tau = {3.0, -1.0, 2.0};
  const Vec3 l0 = angular_momentum(q, p);
  torque_kick(q, p, tau, 0.25);
  const Vec3 l1 = angular_momentum(q, p);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(l1[i] - l0[i], 0.25 * tau[i], 1e-14 * norm(l0));
  EXPECT_NEAR(quat_dot(p, q), 0.0, 1e-14 * quat_norm(p));
  // A body whose axis 3 is pulled towards the world z axis,
  // V = -k (R e_3) . z, torque k (R e_3) x z: the leapfrog keeps L_z
  // exactly (the torque is horizontal, the free rotation keeps L) and the
  // total energy within O(dt^2) without drift over 10^5 steps.
  const double k = 20.0, dt = 0.005;
  auto u3 = [](const Quat& qq) { return rotate(qq, {0, 0, 1}); };
  auto torque = [&](const Quat& qq) {
    const Vec3 u = u3(qq);
    return Vec3{k * u[1], -k * u[0], 0.0};
  };
  auto energy = [&](const Quat& qq, const Quat& pp) {
    return rotational_energy(qq, pp, inertia) - k * u3(qq)[2];
  };
  const double lz0 = angular_momentum(q, p)[2], e0 = energy(q, p);
  const double scale = rotational_energy(q, p, inertia) + k;
  double max_de = 0, max_dlz = 0, mean_first = 0, mean_last = 0;
  const int steps = 100000, window = 10000;
  for (int n = 1; n <= steps; ++n) {
    torque_kick(q, p, torque(q), dt / 2);
    free_rotation(q, p, inertia, dt);
    torque_kick(q, p, torque(q), dt / 2);
    const double de = (energy(q, p) - e0) / scale;
    max_de = std::max(max_de, std::abs(de));
    if (n <= window) mean_first += de / window;
    if (n > steps - window) mean_last += de / window;
    max_dlz = std::max(max_dlz, std::abs(angular_momentum(q, p)[2] - lz0));
  }
  RecordProperty("max_dE_over_E", sci(max_de));
  EXPECT_LT(max_dlz, 1e-11 * norm(l1));
  EXPECT_LT(max_de, 1e-3);
  EXPECT_LT(std::abs(mean_last - mean_first), 0.2 * max_de);
}

} // namespace
