// Reproducible random numbers: the engine is std::mt19937_64, whose sequence
// the C++ standard fixes, and the transforms are rubble's own.
#include "rubble/common/random.h"

#include <gtest/gtest.h>

#include <cmath>

TEST(Random, EngineFollowsTheStandard) {
  // [rand.predef]: the 10000th output of a default-seeded mt19937_64.
  rubble::Random r(5489u);
  for (int i = 0; i < 9999; ++i) r.engine()();
  EXPECT_EQ(r.engine()(), 9981545732273789042ull);
}

TEST(Random, SameSeedSameSequenceAndSoundMoments) {
  rubble::Random a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    differs |= x != c.uniform();
  }
  EXPECT_TRUE(differs);
  // Moments of 2e5 draws: standard error of the mean 1/sqrt(12 n) ~ 6.5e-4
  // for the uniform and 1/sqrt(n) ~ 2.2e-3 for the normal: 5 sigma bounds.
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0, umin = 1, umax = 0;
  std::uint64_t counts[7] = {};
  for (int i = 0; i < n; ++i) {
    const double u = a.uniform();
    umin = std::min(umin, u);
    umax = std::max(umax, u);
    su += u;
    const double z = a.normal();
    sn += z;
    sn2 += z * z;
    ++counts[a.index(7)];
  }
  EXPECT_GE(umin, 0.0);
  EXPECT_LT(umax, 1.0);
  EXPECT_NEAR(su / n, 0.5, 5 * 6.5e-4);
  EXPECT_NEAR(sn / n, 0.0, 5 * 2.2e-3);
  EXPECT_NEAR(sn2 / n, 1.0, 5 * 3.2e-3); // var of z^2 is 2: se sqrt(2/n)
  for (auto k : counts)
    EXPECT_NEAR(static_cast<double>(k) / n, 1.0 / 7, 5 * std::sqrt(1.0 / 7 / n));
}
