#!/bin/sh
# Reruns the sleeping study (6 runs of scenes/rubble_push.toml, about 8 min
# on 2 cores; resumable) and its analysis:
#   validation/sleeping/run.sh [RUBBLE_BINARY]
# Writes runs/sleeping/ (the runs, sweep.csv) and, in this folder,
# summary.md, records.png and sweep.csv.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
rubble=${1:-$root/build/release/apps/rubble}
out=$root/runs/sleeping
cd "$root"
start=$(date +%s)
"$rubble" sweep "$here/sweep.toml" ${RUBBLE_JOBS:+--jobs $RUBBLE_JOBS} || true   # failed runs are in the table
end=$(date +%s)
/usr/bin/python3 "$here/analyse.py" "$out" "$here" "$((end - start))"
cp "$out/sweep.csv" "$here/sweep.csv"
