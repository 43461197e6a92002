#!/bin/sh
# Reruns the full-scale punch-through study of thesis section 4.2.2: the
# round indentor under a cut ice sheet at friction 0.1, 0.2 and 0.3
# (scenes/fullscale3d_sweep.toml) and the 9.2 and 7.2 m pools at 0.3
# (scenes/fullscale3d_pools_sweep.toml), one run at a time on THREADS
# threads (default 2; about 6.5 hours a 12.4 m run on two cores; stopped,
# a sweep resumes where it was), then their analysis:
#   [THREADS=N] validation/fullscale3d/run.sh [RUBBLE_BINARY] [FRICTION_SWEEP] [POOLS_SWEEP|none] [OUT_DIR]
# The study's runs are those of one binary, built from commit $STUDY_COMMIT
# (below; without RUBBLE_BINARY it is built, once, by
# validation/common/study_binary.sh). The sweeps' runs are kept in
# validation/fullscale3d/runs/<sweep name>/ (committed without their VTK
# frames, so that the study resumes on another machine from its
# checkpoints); OUT_DIR (this folder by default) gets summary.md and the
# plots, once every run of the sweeps has ended (complete or failed).
set -eu
STUDY_COMMIT=7acc16154b1c
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
. "$root/validation/common/study_binary.sh"
rubble=${1:-$(study_binary "$root" "$STUDY_COMMIT")}
abs() { case $1 in /*) echo "$1" ;; *) echo "$(pwd)/$1" ;; esac; }
friction=$(abs "${2:-$root/scenes/fullscale3d_sweep.toml}")
pools=${3:-$root/scenes/fullscale3d_pools_sweep.toml}
[ "$pools" = none ] || pools=$(abs "$pools")
out=$(abs "${4:-$here}")
name() {
  /usr/bin/python3 -c "import tomllib,sys; print(tomllib.load(open(sys.argv[1],'rb'))['sweep']['name'])" "$1"
}
cd "$here"   # the sweeps write runs/<name> under the working directory
start=$(date +%s)
export OMP_NUM_THREADS=${THREADS:-2}
"$rubble" sweep -j 1 "$friction" || true   # failed or stopped runs are in the table
pools_dir=none
if [ "$pools" != none ]; then
  "$rubble" sweep -j 1 "$pools" || true
  pools_dir=$here/runs/$(name "$pools")
fi
end=$(date +%s)
fdir=$here/runs/$(name "$friction")
if /usr/bin/python3 -c "
import sys; sys.path.insert(0, sys.argv[1])
from study import all_ended
sys.exit(0 if all_ended(sys.argv[2]) and (sys.argv[3] == 'none' or all_ended(sys.argv[3])) else 1)" \
  "$root/validation/common" "$fdir" "$pools_dir"; then
  /usr/bin/python3 "$here/analyse.py" "$rubble" "$fdir" "$pools_dir" "$out" "$((end - start))"
else
  echo "run.sh: runs of the sweeps are stopped or not started; rerun to resume them"
fi
