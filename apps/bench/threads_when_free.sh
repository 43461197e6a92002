#!/bin/sh
# Waits (up to 18 min) for a free second core, i.e. BM_ThreadsCeiling at more than 1.8 x, and
# then times the bonded pile, the bond passes and the broad phase on 1 and 2 threads (3
# repetitions interleaved, fastest and median), up to 3 times. docs/developer/benchmarks.md
# ("Two threads").
#   sh apps/bench/threads_when_free.sh > threads_free.log   (from the source directory)
export OMP_WAIT_POLICY=passive
B=build/release
end=$(( $(date +%s) + 1080 ))
hits=0
while [ $(date +%s) -lt $end ] && [ $hits -lt 3 ]; do
  out=$($B/apps/rubble_bench --benchmark_filter='BM_ThreadsCeiling' --benchmark_min_time=0.2 2>/dev/null | grep '^BM_')
  t1=$(echo "$out" | awk '/Ceiling\/1/{print $2}'); t2=$(echo "$out" | awk '/Ceiling\/2/{print $2}')
  r=$(awk -v a=$t1 -v b=$t2 'BEGIN{printf "%.2f", a/b}')
  echo "$(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/') ceiling $t1 / $t2 = $r"
  if awk -v r=$r 'BEGIN{exit !(r > 1.8)}'; then
    hits=$((hits+1))
    $B/apps/rubble_bench --benchmark_filter='BM_ThreadsCeiling|BM_ThreadsBondedPile/25|BM_ThreadsBondPasses/100000|BM_ThreadsBroadPhase/177' \
      --benchmark_repetitions=3 --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true 2>/dev/null | grep -E '_(min|median) '
    echo "$(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/') done"
  else
    sleep 20
  fi
done
