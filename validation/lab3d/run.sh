#!/bin/sh
# Reruns the laboratory punch-through study of thesis section 4.2.1
# (scenes/lab3d_sweep.toml: the four basins over four seeds and the
# open-water and block reference runs; about 2 core-hours a basin run,
# two runs at a time, JOBS=1 for one; stopped, it resumes where it was) and
# its analysis:
#   [JOBS=N] validation/lab3d/run.sh [RUBBLE_BINARY] [SWEEP_FILE] [OUT_DIR]
# The study's runs are those of one binary, built from commit $STUDY_COMMIT
# (below): without RUBBLE_BINARY that commit is checked out into
# build/study3d/src and its rubble built there, once. The sweep's runs are
# kept in validation/lab3d/runs/<sweep name>/ (committed without their VTK
# frames, so that a study stopped on one machine resumes on another from its
# checkpoints); OUT_DIR (this folder by default) gets summary.md, the mean
# records (mean_<basin>.csv) and the plots.
set -eu
STUDY_COMMIT=c61c48897125
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
if [ -n "${1:-}" ]; then
  rubble=$1
else
  src=$root/build/study3d/src
  if [ ! -x "$src/build/release/apps/rubble" ]; then
    rm -rf "$src"
    git -C "$root" worktree prune
    git -C "$root" worktree add --detach "$src" "$STUDY_COMMIT"
    (cd "$src" && cmake --preset release >/dev/null && cmake --build --preset release -j2 --target rubble_cli)
  fi
  rubble=$src/build/release/apps/rubble
fi
sweep=${2:-$root/scenes/lab3d_sweep.toml}
case $sweep in /*) ;; *) sweep=$(pwd)/$sweep ;; esac
out=${3:-$here}
cd "$here"   # the sweep writes runs/<name> under the working directory
start=$(date +%s)
"$rubble" sweep ${JOBS:+-j "$JOBS"} "$sweep" || true   # failed or stopped runs are in the table
end=$(date +%s)
name=$(/usr/bin/python3 -c "import tomllib,sys; print(tomllib.load(open(sys.argv[1],'rb'))['sweep']['name'])" "$sweep" 2>/dev/null \
  || sed -n 's/^name *= *"\(.*\)".*/\1/p' "$sweep" | head -1)
# The analysis once every run has ended (complete or failed); while runs are
# stopped or not started, summary.md keeps the study's status.
if /usr/bin/python3 -c "
import csv, sys
rows = [r for r in csv.DictReader(l for l in open(sys.argv[1]) if not l.startswith('#'))]
sys.exit(0 if rows and all(r['status'] in ('complete', 'failed') for r in rows) else 1)" \
  "$here/runs/$name/sweep.csv"; then
  /usr/bin/python3 "$here/analyse.py" "$rubble" "$here/runs/$name" "$out" "$((end - start))"
else
  echo "run.sh: runs of the sweep are stopped or not started; rerun to resume them"
fi
