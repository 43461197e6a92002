#!/bin/sh
# Reruns the full-scale 2D study (validation/punch2d_full; resumable) and its
# analysis:
#   validation/punch2d_full/run.sh [RUBBLE_BINARY [ANALYSIS_BINARY]]
# RUBBLE_BINARY runs the three sweeps: the mesh check (6 runs), the study
# (56 runs) and the quasi-static checks (12 runs), each refusing to mix
# binaries (build the tag study2d-1 for the recorded results). ANALYSIS_BINARY
# (default: RUBBLE_BINARY) analyses every run again and gathers the tables,
# so that a newer analysis reads the same runs. Writes runs/punch2d_full*/
# under the working directory and, in this folder, summary.md, the tables
# and the plots. About 3.6 core-hours on one core per run (discussion.md).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
rubble=${1:-$here/../../build/release/apps/rubble}
analysis=${2:-$rubble}
for s in mesh_sweep sweep qs_sweep; do
  OMP_NUM_THREADS=1 "$rubble" sweep "$here/$s.toml" || true   # failed runs are in the table
done
for d in runs/punch2d_full_mesh runs/punch2d_full runs/punch2d_full_qs; do
  for r in "$d"/r*/; do
    "$analysis" analyze --no-plots "$r" > /dev/null || echo "analysis of $r failed"
  done
done
for s in mesh_sweep sweep qs_sweep; do
  "$analysis" sweep --table-only "$here/$s.toml" > /dev/null
done
/usr/bin/python3 "$here/analyse.py" runs "$here"
