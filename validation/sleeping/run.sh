#!/bin/sh
# Reruns the sleeping study (6 runs of scenes/rubble_push.toml, about 8 min
# on 2 cores; resumable) and its analysis:
#   validation/sleeping/run.sh [RUBBLE_BINARY]
# Writes runs/sleeping/ (the runs, sweep.csv) and, in this folder,
# summary.md, records.png and sweep.csv.
exec sh "$(dirname "$0")/../sweep_study.sh" "$(dirname "$0")" "$@"
