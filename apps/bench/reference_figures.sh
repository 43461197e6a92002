#!/bin/sh
# Reference problems (a) 20k, (a) 80k and (b) on one thread (pinned to CPU 0) and two threads
# (spinning waits), for one or more builds side by side in the same rounds:
# docs/developer/benchmarks.md, "Two threads".
#   sh apps/bench/reference_figures.sh [ROUNDS] [rubble_reference2d ...]   (source directory)
# Prints per case and program the medians over the rounds of the ms/step of each and of the
# per-round ratio one thread / two threads.
set -e
R=${1:-3}
[ $# -gt 0 ] && shift
[ $# -eq 0 ] && set -- build/release/apps/rubble_reference2d
unset OMP_WAIT_POLICY GOMP_SPINCOUNT RUBBLE_OMP_WAIT
git rev-parse --short HEAD 2>/dev/null || true
echo "$(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/')"
ms() { sed -n 's/^whole step .*(\([0-9.]*\) ms\/step.*/\1/p'; }
for r in $(seq "$R"); do
  for c in "a --cells 20000" "a --cells 80000" "b"; do
    for b in "$@"; do
      # shellcheck disable=SC2086
      o1=$(taskset -c 0 "$b" $c --threads 1 2>&1 | ms)
      # shellcheck disable=SC2086
      o2=$("$b" $c --threads 2 --wait spin 2>&1 | ms)
      echo "$r|$c|$b|$o1|$o2"
    done
  done
done | /usr/bin/python3 -c '
import sys, collections, statistics
d = collections.OrderedDict()
for line in sys.stdin:
    r, c, b, o1, o2 = line.strip().split("|")
    d.setdefault((c, b), []).append((float(o1), float(o2)))
for (c, b), v in d.items():
    m1 = statistics.median(x[0] for x in v)
    m2 = statistics.median(x[1] for x in v)
    q = statistics.median(x[0] / x[1] for x in v)
    print(f"{c:16s} {b}: 1 thread {m1:.3f}, 2 threads {m2:.3f} ms/step, {q:.2f} x")
'
