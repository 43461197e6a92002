#include "rubble/la/petsc.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace rubble::la;

TEST(LaVector, SpanWritesAndPetscReads) {
  Vector v(5);
  EXPECT_EQ(v.size(), 5);
  {
    VecSpan s(v);
    for (std::size_t i = 0; i < s.span().size(); ++i) s[i] = static_cast<double>(i + 1);
  }
  PetscReal norm = 0;
  check(VecNorm(v.raw(), NORM_2, &norm), "VecNorm");
  // 1 + 4 + 9 + 16 + 25 = 55; the norm of small integers is exact to round-off.
  EXPECT_NEAR(norm, std::sqrt(55.0), 1e-14);
  ConstVecSpan r(v);
  EXPECT_EQ(r[4], 5.0);
}

TEST(LaVector, MoveLeavesSourceEmptyAndCopyIsDeep) {
  Vector a(3);
  a.set(2.0);
  Vector b = std::move(a);
  EXPECT_EQ(a.raw(), nullptr);
  EXPECT_EQ(b.size(), 3);
  Vector c = b.copy();
  {
    VecSpan s(c);
    s[0] = 7.0;
  }
  ConstVecSpan rb(b), rc(c);
  EXPECT_EQ(rb[0], 2.0);
  EXPECT_EQ(rc[0], 7.0);
}

TEST(LaMatrix, AssembledMatrixMultiplies) {
  // The 1D Laplacian stencil on 4 unknowns times (1,2,3,4).
  Matrix m(4, 4, 3);
  for (PetscInt i = 0; i < 4; ++i) {
    const PetscInt row[] = {i};
    m.add(row, std::span<const PetscInt>(row, 1), std::span<const double>({2.0}));
    if (i > 0) {
      const PetscInt col[] = {i - 1};
      m.add(row, col, std::span<const double>({-1.0}));
    }
    if (i < 3) {
      const PetscInt col[] = {i + 1};
      m.add(row, col, std::span<const double>({-1.0}));
    }
  }
  m.assemble();
  Vector x(4), y(4);
  {
    VecSpan s(x);
    for (int i = 0; i < 4; ++i) s[i] = i + 1.0;
  }
  m.mult(x, y);
  ConstVecSpan r(y);
  // Exact in floating point: small integers.
  EXPECT_EQ(r[0], 0.0);
  EXPECT_EQ(r[1], 0.0);
  EXPECT_EQ(r[2], 0.0);
  EXPECT_EQ(r[3], 5.0);
  EXPECT_THROW(m.add(std::span<const PetscInt>({0}), std::span<const PetscInt>({0, 1}),
                     std::span<const double>({1.0})),
               std::invalid_argument);
}

TEST(LaVector, WrapSharesMemoryWithoutCopy) {
  std::vector<double> field = {3.0, 4.0};
  Vector v = Vector::wrap(field);
  PetscReal norm = 0;
  check(VecNorm(v.raw(), NORM_2, &norm), "VecNorm");
  EXPECT_EQ(norm, 5.0); // exact: 3-4-5
  check(VecScale(v.raw(), 2.0), "VecScale");
  EXPECT_EQ(field[0], 6.0); // PETSc wrote into our array
  VecSpan s(v);
  EXPECT_EQ(s.span().data(), field.data());
}
