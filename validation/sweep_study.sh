#!/bin/sh
# Runs the sweep of one validation study (validation/NAME/sweep.toml, whose
# [sweep] name is NAME; resumable) and its analysis (NAME/analyse.py), and
# copies the table into the study's folder:
#   validation/sweep_study.sh validation/NAME [RUBBLE_BINARY]
# Writes runs/NAME/ (the runs, sweep.csv) and what analyse.py writes into
# validation/NAME. RUBBLE_JOBS=N runs N at a time (default: the cores).
set -eu
here=$(cd "$1" && pwd)
root=$(cd "$here/../.." && pwd)
rubble=${2:-$root/build/release/apps/rubble}
out=$root/runs/$(basename "$here")
cd "$root"
start=$(date +%s)
"$rubble" sweep "$here/sweep.toml" ${RUBBLE_JOBS:+--jobs $RUBBLE_JOBS} || true   # failed runs are in the table
end=$(date +%s)
/usr/bin/python3 "$here/analyse.py" "$out" "$here" "$((end - start))"
cp "$out/sweep.csv" "$here/sweep.csv"
