#!/bin/sh
# Reruns the punch-through work-precision study (9 runs of the demo punch-through; resumable)
# and its analysis:
#   validation/punch_work_precision/run.sh [RUBBLE_BINARY]
# Writes runs/punch_work_precision/ (the runs, sweep.csv) and, in this folder,
# summary.md, work_precision.png, records.png and sweep.csv.
exec sh "$(dirname "$0")/../sweep_study.sh" "$(dirname "$0")" "$@"
