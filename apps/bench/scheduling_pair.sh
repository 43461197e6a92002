#!/bin/sh
# Two rubble binaries on two threads, side by side on the shortened punch-through (the scene of
# apps/bench/pass_figures.sh), with the waiting policy chosen by `--wait auto` (which executes
# the program again to set it) and with libgomp's default (RUBBLE_OMP_WAIT set: no
# re-execution, OMP_WAIT_POLICY unset), and NEW on one thread: docs/developer/benchmarks.md,
# "The scheduling machinery".
#   sh apps/bench/scheduling_pair.sh OLD NEW [ROUNDS]   (source directory)
# The configurations run in a new random order in every round. BUSY=1 keeps CPU 1 busy with a
# shell loop meanwhile (another program on the machine). Printed per configuration: the
# median step time [s] (summary.json step_time) and the median over the rounds of its ratio to
# OLD on two threads with --wait auto.
set -e
OLD=${1:?old binary}
NEW=${2:?new binary}
R=${3:-7}
unset OMP_WAIT_POLICY GOMP_SPINCOUNT RUBBLE_OMP_WAIT
P="scenes/punch2d.toml --set settle.ramp=0.04 --set settle.max_duration=0.04 --set indentor.ramp=0.01 --set indentor.stroke=0.001"
git rev-parse --short HEAD 2>/dev/null || true
echo "$(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/') BUSY=${BUSY:-0}"
busy=""
if [ "${BUSY:-0}" = 1 ]; then
  taskset -c 1 sh -c 'while :; do :; done' &
  busy=$!
  trap 'kill $busy 2>/dev/null' EXIT INT TERM
fi
for r in $(seq "$R"); do
  for c in $(shuf -e old new new-gomp new-one); do
    d=$(mktemp -d)
    case $c in
      old) b=$OLD n=2 e="" ;;
      new) b=$NEW n=2 e="" ;;
      new-gomp) b=$NEW n=2 e="RUBBLE_OMP_WAIT=libgomp-default" ;;
      new-one) b=$NEW n=1 e="" ;;
    esac
    # shellcheck disable=SC2086
    env $e "$b" run $P --threads $n -q --out "$d" >/dev/null 2>&1
    /usr/bin/python3 -c "
import json; s = json.load(open('$d/summary.json')); print('$c', $r, s['step_time [s]'])"
    rm -rf "$d"
  done
done | /usr/bin/python3 -c '
import sys, collections, statistics
d = collections.defaultdict(dict)
for line in sys.stdin:
    c, r, t = line.split()
    d[c][int(r)] = float(t)
for c in ("old", "new", "new-gomp", "new-one"):
    v = d[c]
    rat = [v[r] / d["old"][r] for r in v if r in d["old"]]
    print(f"{c:9s} {len(v)} rounds: median {statistics.median(v.values()):.3f} s,"
          f" over old: median {statistics.median(rat):.3f} ({min(rat):.3f}-{max(rat):.3f})")
'
