#!/bin/sh
# Two-thread figures (docs/developer/benchmarks.md, "Two threads"), in one batch.
# The machine is shared: every figure is repeated, 1 and 2 threads in turn,
# and reported as the fastest and the median repetition, next to the
# machine's own ceiling (BM_ThreadsCeiling, interleaved with the others) and
# the load average (uptime) at the start and end of each part.
#   1. rubble_reference2d (a) 20k, (a) 80k, (b): 3 rounds of 1 and 2 threads;
#   2. the benchmarks of apps/bench/bench_threads.cpp (ceiling, bonded pile,
#      bond passes alone, broad phase, problems (a) and (b) in one process),
#      5 repetitions in random interleaving.
#
#   sh apps/bench/threads_figures.sh [build dir, default build/release] > threads.log
set -e
B=${1:-build/release}
export OMP_WAIT_POLICY=passive # apps/threads_env.h: the benchmark must be given it
stamp() { echo "== $(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/') $*"; }
git rev-parse --short HEAD 2>/dev/null || true
stamp "reference problems"
for round in 1 2 3; do
  for p in "a --cells 20000" "a --cells 80000" "b"; do
    for t in 1 2; do
      # shellcheck disable=SC2086
      ms=$("$B/apps/rubble_reference2d" $p --threads $t | sed -n 's/^whole step .*(\([0-9.]*\) ms\/step).*/\1/p')
      echo "ref $p threads $t round $round: $ms ms/step"
    done
  done
done
stamp "benchmarks"
"$B/apps/rubble_bench" \
  --benchmark_filter='BM_ThreadsCeiling|BM_ThreadsBondedPile/25|BM_ThreadsBondPasses/(16000|100000)|BM_ThreadsBroadPhase|BM_ThreadsBlock|BM_ThreadsPile' \
  --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true \
  --benchmark_report_aggregates_only=true 2>/dev/null | grep -E '_(min|median) '
stamp "end"
