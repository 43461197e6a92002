#pragma once
// The threads layer: parallel regions, loops shared among a region's
// threads, barriers, and reductions whose result does not depend on the
// order of the threads. The passes use these and hold no OpenMP of their
// own; in a build without OpenMP every region runs on the calling thread
// and every loop serially, with the same results.
//
// Consecutive passes share a region by taking its (t, team) and calling
// the loops and barriers below inside it: a region costs about 1 us when
// the threads spin and 30 us when they sleep (docs/performance.md), so
// the threaded step is one region, not one per pass. The loops and the
// barrier bind to the innermost region around them (OpenMP's orphaned
// constructs); called outside a region they run on the calling thread.
//
// Deterministic gathers (each node summing its own slots in a fixed order)
// and fixed-block sums (blocks of entries summed in order, then the blocks
// in order) are the passes' own: they need no more than these loops.

#include "rubble/common/threads.h"

#include <atomic>
#include <cstdint>

namespace rubble::par {

/// Runs body(t, team) once on each thread of a team of up to `threads`
/// (OpenMP may give fewer; body must work with any team from 1 to
/// threads). threads <= 1: body(0, 1) on the calling thread, no region.
template <class Body>
inline void region([[maybe_unused]] int threads, Body&& body) {
#ifdef _OPENMP
  if (threads > 1) {
#pragma omp parallel num_threads(threads)
    body(thread_id(), team_size());
    return;
  }
#endif
  body(0, 1);
}

/// Waits until every thread of the region has reached it (a no-op outside
/// a region or on one thread).
inline void barrier() {
#ifdef _OPENMP
#pragma omp barrier
#endif
}

/// Inside a region: the region's threads share i = 0 .. n-1 in contiguous
/// ranges of about n / team each (OpenMP's static schedule), then wait for
/// each other. Outside a region: every i in order.
template <class Fn>
inline void for_static(std::int64_t n, Fn&& fn) {
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
  for (std::int64_t i = 0; i < n; ++i) fn(i);
}

/// As for_static, but a thread that finishes its chunk of `chunk` entries
/// takes the next one free (entries of uneven cost); then a barrier.
template <class Fn>
inline void for_dynamic(std::int64_t n, [[maybe_unused]] int chunk, Fn&& fn) {
#ifdef _OPENMP
#pragma omp for schedule(dynamic, chunk)
#endif
  for (std::int64_t i = 0; i < n; ++i) fn(i);
}

/// A total that threads add to: each thread adds its part once (add),
/// so the result is the same in any order (integer counts; bitwise or).
class Count {
public:
  void add(std::int64_t k) { _n.fetch_add(k, std::memory_order_relaxed); }
  std::int64_t value() const { return _n.load(std::memory_order_relaxed); }

private:
  std::atomic<std::int64_t> _n{0};
};

} // namespace rubble::par
