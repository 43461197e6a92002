#!/bin/sh
# Reruns the floating sleeping study (6 runs of scenes/rubble_push_floating.toml,
# about 15 min on 2 cores; resumable) and its analysis:
#   validation/sleeping_floating/run.sh [RUBBLE_BINARY]
# Writes runs/sleeping_floating/ (the runs, sweep.csv) and, in this folder,
# summary.md, records.png and sweep.csv.
exec sh "$(dirname "$0")/../sweep_study.sh" "$(dirname "$0")" "$@"
