#!/bin/sh
# Reruns the mass-scaling study (5 runs of the demo punch-through; resumable)
# and its analysis:
#   validation/mass_scaling/run.sh [RUBBLE_BINARY]
# Writes runs/mass_scaling/ (the runs, sweep.csv) and, in this folder,
# summary.md, records.png and sweep.csv.
exec sh "$(dirname "$0")/../sweep_study.sh" "$(dirname "$0")" "$@"
