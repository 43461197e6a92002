#!/bin/sh
# Reruns the laboratory punch-through study of thesis section 4.2.1
# (scenes/lab3d_sweep.toml: the four basins over four seeds and the
# open-water and block reference runs; at most about 65 core-hours, two
# runs at a time; stopped, it resumes where it was) and its analysis:
#   validation/lab3d/run.sh [RUBBLE_BINARY] [SWEEP_FILE] [OUT_DIR]
# Writes runs/<sweep name>/ (the runs, sweep.csv) and, in OUT_DIR (this
# folder by default), summary.md, the mean records (mean_<basin>.csv) and
# the plots.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
rubble=${1:-$root/build/release/apps/rubble}
sweep=${2:-$root/scenes/lab3d_sweep.toml}
out=${3:-$here}
cd "$root"   # the sweep writes runs/<name> under the working directory
start=$(date +%s)
"$rubble" sweep "$sweep" || true   # failed or stopped runs are in the table
end=$(date +%s)
name=$(/usr/bin/python3 -c "import tomllib,sys; print(tomllib.load(open(sys.argv[1],'rb'))['sweep']['name'])" "$sweep" 2>/dev/null \
  || sed -n 's/^name *= *"\(.*\)".*/\1/p' "$sweep" | head -1)
/usr/bin/python3 "$here/analyse.py" "$rubble" "$root/runs/$name" "$out" "$((end - start))"
