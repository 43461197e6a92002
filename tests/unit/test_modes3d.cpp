// The largest frequency of a rigid block on contact springs (rigid/modes3d.h):
// closed forms for single springs, invariance under a turn of the block, and
// the two inequalities the step bound rests on (a pair's coupling at most
// twice its block diagonal; a patch of point springs at most the modelled
// patch), checked against the assembled matrices.
#include "rubble/rigid/modes3d.h"
#include "rubble/rigid/rotation3d.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

using rubble::rigid::add_contact_stiffness;
using rubble::rigid::BlockStiffness;
using rubble::rigid::frequency2_bound;
using rubble::rigid::largest_frequency2;
using V3 = std::array<double, 3>;
using Q = std::array<double, 4>;

// A 0.15 x 0.10 x 0.05 m block of 930 kg/m^3 (the laboratory's).
constexpr double a = 0.15, b = 0.10, c = 0.05;
const double mass = 930 * a * b * c;
const V3 inertia{mass * (b * b + c * c) / 12, mass*(a* a + c * c) / 12, mass*(a* a + b * b) / 12};
const Q identity{1, 0, 0, 0};

// Round-off of a 6 x 6 symmetric eigenvalue solve on entries of one scale.
constexpr double tol = 1e-12;

TEST(Modes3D, ANormalSpringThroughTheCentreMovesTheBlockAlongIt) {
  BlockStiffness s;
  add_contact_stiffness(s, {0, 0, -c / 2}, {0, 0, 1}, 1e6, 0, 0, 1);
  EXPECT_NEAR(largest_frequency2(s, mass, inertia, identity) / (1e6 / mass), 1, tol);
}

TEST(Modes3D, ATangentialSpringTurnsTheBlockAboutItsWeakerAxis) {
  // (t, r x t) at r = (0, 0, -c/2): x with a turn about y, y with one about
  // x; each a rank-one mode of frequency^2 k_t (1/m + (c/2)^2 / I).
  BlockStiffness s;
  const double kt = 3e5;
  add_contact_stiffness(s, {0, 0, -c / 2}, {0, 0, 1}, 0, kt, 0, 1);
  const double expected = kt * (1 / mass + c * c / 4 / std::min(inertia[0], inertia[1]));
  EXPECT_NEAR(largest_frequency2(s, mass, inertia, identity) / expected, 1, tol);
}

TEST(Modes3D, APatchRocksTheBlockAboutTheAxesInItsPlane) {
  BlockStiffness s;
  const double k = 1e6, spread2 = 0.002;
  add_contact_stiffness(s, {0, 0, 0}, {0, 0, 1}, k, 0, spread2, 1);
  const double expected = std::max({k / mass, k * spread2 / inertia[0], k * spread2 / inertia[1]});
  EXPECT_NEAR(largest_frequency2(s, mass, inertia, identity) / expected, 1, tol);
  // Weight 2 (a contact with another free block) doubles it.
  BlockStiffness s2;
  add_contact_stiffness(s2, {0, 0, 0}, {0, 0, 1}, k, 0, spread2, 2);
  EXPECT_NEAR(largest_frequency2(s2, mass, inertia, identity) / (2 * expected), 1, tol);
}

// A contact without a normal (none can be defined) adds nothing, and the
// frequency of no contact is 0.
TEST(Modes3D, AContactWithoutANormalAddsNothing) {
  BlockStiffness s;
  add_contact_stiffness(s, {0.01, 0.02, 0.03}, {0, 0, 0}, 1e6, 1e6, 1e-3, 2);
  EXPECT_EQ(largest_frequency2(s, mass, inertia, identity), 0.0);
  for (double k : s.k) EXPECT_EQ(k, 0.0);
}

// Random contacts on the block: the frequency does not depend on the frame
// (contacts and block turned together), and the Gershgorin bound is above it.
TEST(Modes3D, TheFrequencyIsFrameFreeAndUnderItsBound) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 50; ++trial) {
    const Q q = rubble::rigid::quat_normalized({u(gen), u(gen), u(gen), u(gen)});
    BlockStiffness body, world;
    for (int k = 0; k < 4; ++k) {
      const V3 r{a / 2 * u(gen), b / 2 * u(gen), c / 2 * u(gen)};
      V3 n{u(gen), u(gen), u(gen)};
      const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (double& x : n) x /= l;
      const double kn = 1e6 * (1 + u(gen)), kt = 1e6 * (1 + u(gen)), sp = 1e-3 * (1 + u(gen));
      add_contact_stiffness(body, r, n, kn, kt, sp, 2);
      add_contact_stiffness(world, rubble::rigid::rotate(q, r), rubble::rigid::rotate(q, n), kn, kt,
                            sp, 2);
    }
    const double w2 = largest_frequency2(body, mass, inertia, identity);
    EXPECT_NEAR(largest_frequency2(world, mass, inertia, q) / w2, 1, 1e-10) << trial;
    EXPECT_GE(frequency2_bound(world, mass, inertia, q), w2 * (1 - 1e-12)) << trial;
  }
}

// M^-1/2 on the six degrees of freedom of the block in the identity frame.
Eigen::Matrix<double, 6, 1> inv_sqrt_mass() {
  Eigen::Matrix<double, 6, 1> d;
  for (int i = 0; i < 3; ++i) d(i) = 1 / std::sqrt(mass), d(3 + i) = 1 / std::sqrt(inertia[i]);
  return d;
}

Eigen::Matrix<double, 6, 1> direction(const V3& r, const V3& v) {
  Eigen::Matrix<double, 6, 1> j;
  j << v[0], v[1], v[2], r[1] * v[2] - r[2] * v[1], r[2] * v[0] - r[0] * v[2],
      r[0] * v[1] - r[1] * v[0];
  return j;
}

// Two free blocks joined by springs along random directions at random
// points: the 12 x 12 system's largest frequency is at most the larger of
// the two blocks' own with each spring counted twice (modes3d.h).
TEST(Modes3D, APairIsBoundedByItsBlocksWithTheSpringsCountedTwice) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Matrix<double, 6, 1> d = inv_sqrt_mass();
  Eigen::Matrix<double, 12, 1> d12;
  d12 << d, d;
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix<double, 12, 12> k12 = Eigen::Matrix<double, 12, 12>::Zero();
    BlockStiffness sa, sb;
    for (int k = 0; k < 3; ++k) {
      const V3 ra{a / 2 * u(gen), b / 2 * u(gen), c / 2 * u(gen)};
      const V3 rb{a / 2 * u(gen), b / 2 * u(gen), c / 2 * u(gen)};
      V3 n{u(gen), u(gen), u(gen)};
      const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (double& x : n) x /= l;
      const double kn = 1e6 * (1 + u(gen));
      Eigen::Matrix<double, 12, 1> j;
      j << direction(ra, n), -direction(rb, n);
      k12 += kn * j * j.transpose();
      add_contact_stiffness(sa, ra, n, kn, 0, 0, 2);
      add_contact_stiffness(sb, rb, n, kn, 0, 0, 2);
    }
    const Eigen::Matrix<double, 12, 12> nk = d12.asDiagonal() * k12 * d12.asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>> es(nk,
                                                                          Eigen::EigenvaluesOnly);
    const double bound = std::max(largest_frequency2(sa, mass, inertia, identity),
                                  largest_frequency2(sb, mass, inertia, identity));
    EXPECT_LE(es.eigenvalues()(11), bound * (1 + 1e-12)) << trial;
  }
}

// Point springs spread over a patch in the plane of the normal, centred on
// the contact point: their exact stiffness is at most the modelled patch's
// of the same total stiffness and a spread2 equal to their mean squared
// distance from the centre.
TEST(Modes3D, PointSpringsAreBoundedByTheirPatch) {
  std::mt19937 gen(13);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Matrix<double, 6, 1> d = inv_sqrt_mass();
  for (int trial = 0; trial < 50; ++trial) {
    const V3 centre{a / 2 * u(gen), b / 2 * u(gen), -c / 2};
    const V3 n{0, 0, 1};
    // Springs in +-pairs about the centre (so the centre is their centroid).
    Eigen::Matrix<double, 6, 6> exact = Eigen::Matrix<double, 6, 6>::Zero();
    double k_sum = 0, moment = 0;
    for (int k = 0; k < 3; ++k) {
      const double ex = a / 2 * u(gen), ey = b / 2 * u(gen), kk = 1e5 * (1 + u(gen));
      for (int sg : {-1, 1}) {
        const V3 r{centre[0] + sg * ex, centre[1] + sg * ey, centre[2]};
        const Eigen::Matrix<double, 6, 1> j = direction(r, n);
        exact += kk * j * j.transpose();
        k_sum += kk;
        moment += kk * (ex * ex + ey * ey);
      }
    }
    const Eigen::Matrix<double, 6, 6> ne = d.asDiagonal() * exact * d.asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(ne, Eigen::EigenvaluesOnly);
    BlockStiffness s;
    add_contact_stiffness(s, centre, n, k_sum, 0, moment / k_sum, 1);
    EXPECT_LE(es.eigenvalues()(5), largest_frequency2(s, mass, inertia, identity) * (1 + 1e-12))
        << trial;
  }
}

} // namespace
