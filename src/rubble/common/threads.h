#pragma once
// The calling thread's number and team size in OpenMP: 0 and 1 outside a
// parallel region and in a build without OpenMP. The threaded passes index
// their per-thread buffers with them.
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

/// The size of the calling thread's OpenMP team: 1 outside a parallel
/// region and in a build without OpenMP.
inline int team_size() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}

/// The threads a pass can run of n asked for: n, or 1 in a build without
/// OpenMP.
inline int usable_threads(int n) {
#ifdef _OPENMP
  return n;
#else
  return n > 0 ? 1 : n;
#endif
}

} // namespace rubble
