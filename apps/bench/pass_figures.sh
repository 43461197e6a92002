#!/bin/sh
# Where one and two threads spend a step, pass by pass (summary.json pass_time, Model2D::PassTimes),
# for the shortened punch-through (scenes/punch2d.toml) and, with PASS_PROGRAMS, several builds
# side by side: docs/performance.md, "Two threads on the punch-through".
#   sh apps/bench/pass_figures.sh [ROUNDS] [program ...] > passes.log   (source directory)
# Each round runs every program on 1 then 2 threads (spinning waits); printed per program and pass:
# the median over the rounds of the 1-thread and 2-thread times [s] and of the per-round ratio.
# EXTRA adds options to every run (e.g. EXTRA="--set mesh.numbering=hilbert").
set -e
R=${1:-3}
[ $# -gt 0 ] && shift
[ $# -eq 0 ] && set -- build/release/apps/rubble
unset OMP_WAIT_POLICY GOMP_SPINCOUNT RUBBLE_OMP_WAIT
P="scenes/punch2d.toml --set settle.ramp=0.04 --set settle.max_duration=0.04 --set indentor.ramp=0.01 --set indentor.stroke=0.001"
git rev-parse --short HEAD 2>/dev/null || true
echo "$(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/')"
for r in $(seq "$R"); do
  for b in "$@"; do
    for t in 1 2; do
      d=$(mktemp -d)
      # shellcheck disable=SC2086
      "$b" run $P --threads $t --wait spin -q --out "$d" $EXTRA >/dev/null 2>&1
      /usr/bin/python3 -c "
import json; s = json.load(open('$d/summary.json')); p = s['pass_time [s]']
print('$b', $r, $t, 'step=' + str(s['step_time [s]']), ' '.join(f'{k}={v:.4f}' for k, v in p.items()))"
      rm -rf "$d"
    done
  done
done | /usr/bin/python3 -c '
import sys, collections, statistics
d = collections.OrderedDict()
for line in sys.stdin:
    f = line.split(); b, r, t = f[0], int(f[1]), int(f[2])
    for kv in f[3:]:
        k, v = kv.split("="); d.setdefault(b, collections.OrderedDict()).setdefault(k, {}).setdefault(r, {})[t] = float(v)
for b, m in d.items():
    print(b)
    for k, rounds in m.items():
        one = statistics.median(v[1] for v in rounds.values()); two = statistics.median(v[2] for v in rounds.values())
        ratio = statistics.median(v[1] / v[2] for v in rounds.values() if v[2] > 0)
        if one > 0.005 or two > 0.005:
            print(f"  {k:12s} 1 thread {one:7.3f} s   2 threads {two:7.3f} s   {ratio:5.2f} x")
'
