// GoogleTest main of the 2D tests: PETSc (and MPI) are initialised once before the tests and
// finalised at exit (numerics2d::ensure_petsc).
#include <gtest/gtest.h>

#include "segmix/numerics2d/petsc_runtime.hpp"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  segmix::numerics2d::ensure_petsc();
  return RUN_ALL_TESTS();
}
