#!/bin/sh
# Where one and two threads spend a step, pass by pass (summary.json pass_time, Model2D::PassTimes),
# for the shortened punch-through (scenes/punch2d.toml) and, with PASS_PROGRAMS, several builds
# side by side: docs/developer/benchmarks.md, "Two threads".
#   sh apps/bench/pass_figures.sh [ROUNDS] [program ...] > passes.log   (source directory)
# Each round runs every program on one thread pinned to CPU 0, on one thread pinned to CPU 1 (the
# two processors of a virtual machine need not be equally fast: docs/developer/benchmarks.md,
# "Unequal processors") and on two
# threads (spinning waits); printed per program and pass: the median over the rounds of each
# time [s] and of the per-round ratios of the one-thread times to the two-thread time.
# EXTRA adds options to every run (e.g. EXTRA="--set mesh.numbering=hilbert"); BENCH names the
# rubble_bench whose BM_ThreadsCeiling is printed per round (default build/release/apps/...).
set -e
R=${1:-3}
[ $# -gt 0 ] && shift
[ $# -eq 0 ] && set -- build/release/apps/rubble
unset OMP_WAIT_POLICY GOMP_SPINCOUNT RUBBLE_OMP_WAIT
P="scenes/punch2d.toml --set settle.ramp=0.04 --set settle.max_duration=0.04 --set indentor.ramp=0.01 --set indentor.stroke=0.001"
git rev-parse --short HEAD 2>/dev/null || true
echo "$(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/')"
B=${BENCH:-build/release/apps/rubble_bench}
for r in $(seq "$R"); do
  # The machine's own two-thread ceiling in this round (2e7 square roots on one and on two
  # threads): a virtual machine's second processor may share the first's core for a while,
  # and then no program gains from two threads (docs/developer/benchmarks.md, "The machine").
  # And the time of a cache line's round trip between the two processors
  # (BM_ThreadsLineRoundTrip, 1,000 per iteration): where the two threads'
  # figures fall with it (159 ns: 1.8 x; 565-665 ns: 1.5 x;
  # docs/developer/benchmarks.md, "Two threads against one").
  if [ -x "$B" ]; then
    OMP_WAIT_POLICY=active "$B" --benchmark_filter='BM_ThreadsCeiling/|BM_ThreadsLineRoundTrip' \
      --benchmark_repetitions=1 2>/dev/null |
      awk -v r="$r" '/^BM_ThreadsCeiling\/[12]\/real_time /{printf "ceiling %s %s %s\n", r, substr($1, 19, 1), $2}
        /^BM_ThreadsLineRoundTrip/{printf "roundtrip %s %s\n", r, $2}'
  fi
  for b in "$@"; do
    for t in 1 2 3; do
      d=$(mktemp -d)
      case $t in 1) pin="taskset -c 0" n=1 ;; 2) pin="taskset -c 1" n=1 ;; *) pin="" n=2 ;; esac
      # shellcheck disable=SC2086
      $pin "$b" run $P --threads $n --wait spin -q --out "$d" $EXTRA >/dev/null 2>&1
      /usr/bin/python3 -c "
import json; s = json.load(open('$d/summary.json')); p = s['pass_time [s]']
print('$b', $r, $t, 'step=' + str(s['step_time [s]']), ' '.join(f'{k}={v:.4f}' for k, v in p.items()))"
      rm -rf "$d"
    done
  done
done | /usr/bin/python3 -c '
import sys, collections, statistics
d = collections.OrderedDict()
ceiling = {}
roundtrip = []
for line in sys.stdin:
    f = line.split()
    if f[0] == "ceiling":
        ceiling.setdefault(int(f[1]), {})[int(f[2])] = float(f[3])
        continue
    if f[0] == "roundtrip":
        roundtrip.append(float(f[2]))
        continue
    b, r, t = f[0], int(f[1]), int(f[2])
    for kv in f[3:]:
        k, v = kv.split("="); d.setdefault(b, collections.OrderedDict()).setdefault(k, {}).setdefault(r, {})[t] = float(v)
c = [v[1] / v[2] for v in ceiling.values() if 1 in v and 2 in v and v[2] > 0]
if c:
    print("two-thread ceiling (BM_ThreadsCeiling, one thread over two) per round:",
          " ".join(f"{x:.2f} x" for x in c))
if roundtrip:
    print("line round trip between the processors (BM_ThreadsLineRoundTrip) per round:",
          " ".join(f"{x:.0f} ns" for x in roundtrip))
for b, m in d.items():
    print(b)
    for k, rounds in m.items():
        med = [statistics.median(v[t] for v in rounds.values()) for t in (1, 2, 3)]
        rat = [statistics.median(v[t] / v[3] for v in rounds.values() if v[3] > 0) for t in (1, 2)]
        if max(med) > 0.005:
            print(f"  {k:12s} 1 thread CPU 0 {med[0]:7.3f} s, CPU 1 {med[1]:7.3f} s; 2 threads {med[2]:7.3f} s:"
                  f" {rat[0]:5.2f} x, {rat[1]:5.2f} x")
'
