#!/bin/sh
# Reruns the punch-through work-precision study (9 runs of the demo punch-through; resumable)
# and its analysis:
#   validation/punch_work_precision/run.sh [RUBBLE_BINARY]
# Writes runs/punch_work_precision/ (the runs, sweep.csv) and, in this folder,
# summary.md, work_precision.png, records.png and sweep.csv.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
rubble=${1:-$root/build/release/apps/rubble}
out=$root/runs/punch_work_precision
cd "$root"
start=$(date +%s)
"$rubble" sweep "$here/sweep.toml" ${RUBBLE_JOBS:+--jobs $RUBBLE_JOBS} || true   # failed runs are in the table
end=$(date +%s)
/usr/bin/python3 "$here/analyse.py" "$out" "$here" "$((end - start))"
cp "$out/sweep.csv" "$here/sweep.csv"
