#!/bin/sh
# The two-thread figures of docs/performance.md ("Threads"), in one batch:
# the machine's ceiling (BM_ThreadsCeiling) before and after every group,
# the load average (uptime) next to each, reference problems (a) 20k and
# 80k and (b) with rubble_reference2d, then the benchmarks of
# apps/bench/bench_threads.cpp (bonded pile, bond passes, broad phase,
# problems (a) and (b) in one process).
#
#   sh apps/bench/threads_figures.sh [build dir, default build/release] > threads.log
set -e
B=${1:-build/release}
export OMP_WAIT_POLICY=passive # apps/threads_env.h: the benchmark must be given it
ceiling() {
  echo "== $(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/')"
  "$B/apps/rubble_bench" --benchmark_filter='BM_ThreadsCeiling' 2>/dev/null | grep '^BM_'
}
git rev-parse --short HEAD 2>/dev/null || true
ceiling
for p in "a --cells 20000" "a --cells 80000" "b"; do
  for t in 1 2; do
    echo "-- $(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/'): rubble_reference2d $p --threads $t"
    # shellcheck disable=SC2086
    "$B/apps/rubble_reference2d" $p --threads $t | grep -E 'whole step|checksum'
  done
done
ceiling
"$B/apps/rubble_bench" --benchmark_filter='BM_ThreadsBondedPile/25|BM_ThreadsBondPasses/(16000|100000)' 2>/dev/null | grep '^BM_'
ceiling
"$B/apps/rubble_bench" --benchmark_filter='BM_ThreadsBroadPhase|BM_ThreadsBlock|BM_ThreadsPile' 2>/dev/null | grep '^BM_'
ceiling
