// Test main: PETSc is initialised lazily (la::ensure_petsc) by the tests that
// use it, once per process, and finalised at exit.
#include "rubble/common/sanitizer_support.h"

#include <gtest/gtest.h>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
