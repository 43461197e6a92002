#!/bin/sh
# Reruns the discrete-versus-continuum comparison and back-analysis:
#   validation/discrete_vs_continuum/run.sh [RUBBLE_BINARY]
# 1. four discrete runs of the demo keel (the embedded default scene,
#    stroke 0.05 m) at keel.depth = 2.5 and 3.5 m, ridge seeds 1 and 2
#    (kept if already complete), each through `rubble analyze`;
# 2. fit.py: the continuum modulus from the discrete initial stiffness, c
#    and phi from the discrete peaks at the two thicknesses, the fitted
#    model over the whole stroke (scenes/continuum/punch_demo.toml);
# 3. analyse.py: plots and summary.md in this folder.
# Outputs under runs/discrete_vs_continuum (or $RUBBLE_DVC_DIR).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
rubble=${1:-$root/build/release/apps/rubble}
out=${RUBBLE_DVC_DIR:-$root/runs/discrete_vs_continuum}
mkdir -p "$out/discrete"
start=$(date +%s)
for h in 2.5 3.5; do
  for seed in 1 2; do
    d="$out/discrete/h${h}_s${seed}"
    if [ -f "$d/analysis.json" ] && grep -q '"complete"' "$d/summary.json"; then continue; fi
    rm -rf "$d" # an unfinished run of an earlier invocation starts afresh
    "$rubble" run --out "$d" -q --set indentor.stroke=0.05 --set keel.depth=$h \
      --set ridge.seed=$seed --set 'indentor.snapshots=[0.002,0.005,0.02,0.05]'
    "$rubble" analyze "$d" --no-plots > "$d/analyze.txt"
  done
done
rm -rf "$out/continuum"
/usr/bin/python3 "$here/fit.py" "$rubble" "$out"
for h in 2.5 3.5; do
  "$rubble" analyze "$out/continuum/fitted_h$h" --no-plots > "$out/continuum/fitted_h$h/analyze.txt"
done
end=$(date +%s)
/usr/bin/python3 "$here/analyse.py" "$out" "$here" "$((end - start))"
