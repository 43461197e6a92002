#!/bin/sh
# Two threads against one under each OpenMP waiting policy (apps/threads_env.h), with the
# second core free and with it busy (a shell loop on it): docs/developer/benchmarks.md, "The
# waiting policy". Each case is run ROUNDS times (default 3), all cases interleaved within a round;
# printed: median and fastest wall time per step (reference problems) or of the steps of a run
# (scenes: summary.json step_time, setup and output excluded), and
# the machine's ceiling (BM_ThreadsCeiling, 1 over 2 threads) before each part.
#   sh apps/bench/wait_policy_figures.sh [ROUNDS] [build dir] > wait.log   (source directory)
set -e
R=${1:-3}
B=${2:-build/release}
unset OMP_WAIT_POLICY GOMP_SPINCOUNT RUBBLE_OMP_WAIT
stamp() { echo "== $(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/') $*"; }
ceiling() {
  OMP_WAIT_POLICY=passive "$B/apps/rubble_bench" --benchmark_filter='BM_ThreadsCeiling' \
    --benchmark_min_time=0.2 2>/dev/null | awk '/Ceiling\/1/{a=$2} /Ceiling\/2/{b=$2} END{printf "ceiling %.1f / %.1f ms = %.2f x\n", a, b, a/b}'
}
demo="--set settle.max_duration=0.25 --set indentor.stroke=0.02"
punch="scenes/punch2d.toml --set settle.ramp=0.04 --set settle.max_duration=0.04 --set indentor.ramp=0.01 --set indentor.stroke=0.001"
one_case() { # label, then the command; prints "label seconds"
  lab=$1
  shift
  case $1 in
  run)
    d=$(mktemp -d)
    "$B/apps/rubble" "$@" -q --out "$d" >/dev/null
    /usr/bin/python3 -c "import json,sys; print('$lab', json.load(open('$d/summary.json'))['step_time [s]'])"
    rm -rf "$d"
    ;;
  *)
    "$B/apps/rubble_reference2d" "$@" | sed -n "s/^whole step .*(\([0-9.]*\) ms\/step).*/$lab \1/p"
    ;;
  esac
}
part() { # runs every case R times, interleaved, and summarises
  for r in $(seq "$R"); do
    for p in "a --cells 20000" "a --cells 80000" "b" "b --side 25"; do
      tag=$(echo "$p" | tr -d ' -' | sed 's/cells//;s/side/s/')
      # shellcheck disable=SC2086
      one_case "${tag}_1" $p --threads 1
      for w in passive spin auto; do
        # shellcheck disable=SC2086
        one_case "${tag}_2_$w" $p --threads 2 --wait $w
      done
    done
    for s in demo punch; do
      eval "args=\$$s"
      # shellcheck disable=SC2086
      one_case "${s}_1" run $args --threads 1
      for w in passive spin auto; do
        # shellcheck disable=SC2086
        one_case "${s}_2_$w" run $args --threads 2 --wait $w
      done
    done
    # The bonded pile (20k cells, bonds intact: /0, failing: /1), in one process per policy.
    for w in passive spin; do
      if [ $w = spin ]; then env="OMP_WAIT_POLICY=active GOMP_SPINCOUNT=10000"; else env="OMP_WAIT_POLICY=passive"; fi
      # shellcheck disable=SC2086
      env $env "$B/apps/rubble_bench" --benchmark_filter='BM_ThreadsBondedPile/25/' \
        --benchmark_min_time=0.3 2>/dev/null |
        awk -v w=$w '/^BM_ThreadsBondedPile\/25\// { split($1, a, "/"); t = a[4];
          if (t == 1 && w == "spin") next;
          printf "bonded%s_%s%s %s\n", a[3], t, (t == 1 ? "" : "_" w), $2 }'
    done
  done | /usr/bin/python3 -c '
import sys, collections, statistics
d = collections.OrderedDict()
for line in sys.stdin:
    k, v = line.split()
    d.setdefault(k, []).append(float(v))
one = {}
for k, v in d.items():
    base = k.split("_")[0]
    med = statistics.median(v)
    if k.endswith("_1"):
        one[base] = med
    ratio = f"  {one[base] / med:.2f} x one thread (medians)" if base in one and not k.endswith("_1") else ""
    print(f"{k:22s} median {med:8.3f}  fastest {min(v):8.3f}{ratio}")
'
}
git rev-parse --short HEAD 2>/dev/null || true
stamp "second core free"
ceiling
part
stamp "second core busy (a shell loop)"
sh -c 'while :; do :; done' &
hog=$!
trap 'kill $hog 2>/dev/null' EXIT
sleep 1
ceiling
part
kill $hog
stamp "end"
