#pragma once
// The calling thread's number in its OpenMP team: 0 outside a parallel
// region and in a build without OpenMP. The threaded passes index their
// per-thread buffers with it.
#ifdef _OPENMP
#include <omp.h>
#endif

namespace rubble {

inline int thread_id() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

} // namespace rubble
