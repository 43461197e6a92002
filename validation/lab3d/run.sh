#!/bin/sh
# Reruns the laboratory punch-through study of thesis section 4.2.1
# (scenes/lab3d_sweep.toml: the four basins over four seeds and the
# open-water and block reference runs; about 2.6 hours a basin run,
# two runs at a time, JOBS=1 for one; stopped, it resumes where it was) and
# its analysis:
#   [JOBS=N] validation/lab3d/run.sh [RUBBLE_BINARY] [SWEEP_FILE] [OUT_DIR]
# The study's runs are those of one binary, built from commit $STUDY_COMMIT
# (below): without RUBBLE_BINARY it is built, once, by
# validation/common/study_binary.sh. The sweep's runs are
# kept in validation/lab3d/runs/<sweep name>/ (committed without their VTK
# frames, so that a study stopped on one machine resumes on another from its
# checkpoints); OUT_DIR (this folder by default) gets summary.md, the mean
# records (mean_<basin>.csv) and the plots.
set -eu
STUDY_COMMIT=c61c48897125
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
. "$root/validation/common/study_binary.sh"
rubble=${1:-$(study_binary "$root" "$STUDY_COMMIT")}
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
import sys; sys.path.insert(0, sys.argv[1])
from study import all_ended
sys.exit(0 if all_ended(sys.argv[2]) else 1)" "$root/validation/common" "$here/runs/$name"; then
  /usr/bin/python3 "$here/analyse.py" "$rubble" "$here/runs/$name" "$out" "$((end - start))"
else
  echo "run.sh: runs of the sweep are stopped or not started; rerun to resume them"
fi
