#!/bin/sh
# Where each of two threads spends the shortened punch-through's steps (summary.json thread_time,
# Model2D::ThreadTimes), for one or more builds in alternating rounds:
# docs/developer/benchmarks.md, "Each thread's time".
#   sh apps/bench/thread_figures.sh [ROUNDS] [program ...]   (source directory)
# Prints per round and program the steps' wall time [s] and each thread's waits and busy time
# [s] (its phases' sum). EXTRA adds options.
set -e
R=${1:-3}
[ $# -gt 0 ] && shift
[ $# -eq 0 ] && set -- build/release/apps/rubble
unset OMP_WAIT_POLICY GOMP_SPINCOUNT RUBBLE_OMP_WAIT
P="scenes/punch2d.toml --set settle.ramp=0.04 --set settle.max_duration=0.04 --set indentor.ramp=0.01 --set indentor.stroke=0.001"
for r in $(seq "$R"); do
  for b in "$@"; do
    d=$(mktemp -d)
    # shellcheck disable=SC2086
    "$b" run $P --threads 2 --wait spin -q --out "$d" $EXTRA >/dev/null 2>&1
    /usr/bin/python3 -c "
import json; s = json.load(open('$d/summary.json')); tt = s['thread_time']
r3 = lambda v: [round(x, 3) for x in v]
print('$b', $r, 'step', round(s['step_time [s]'], 3), 'wait', r3(t['wait [s]'] for t in tt),
      'busy', r3(sum(v for k, v in t.items() if k not in ('regions', 'wait [s]')) for t in tt))"
    rm -rf "$d"
  done
done
