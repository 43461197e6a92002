#!/usr/bin/env bash
# Reruns the 2D FEM-DEM mechanics validation cases (issue 3) from scenes/
# and writes validation/mechanics2d/summary.md, each result beside its
# analytical reference: block on an incline (sliding, creep at two v_reg),
# floating block, penetration at three penalties, a stack settling, energy
# balance at two time steps, restart bit for bit, a forced unstable run.
# About half a minute on one core (Release build).
#
# Usage, from anywhere: validation/mechanics2d/run.sh [RUNS_DIR]
#   RUNS_DIR defaults to runs/validation-mechanics2d (in the repository);
#   RUBBLE=path/to/rubble overrides ./build/release/apps/rubble.
# Exit code: 0 when every check is within its tolerance, 1 otherwise.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
cd "$here/../.."
rubble=${RUBBLE:-./build/release/apps/rubble}
runs=${1:-runs/validation-mechanics2d}
py=/usr/bin/python3 # the system python has numpy and VTK; a pyenv one may not

[[ -x $rubble ]] || { echo "no $rubble: build first (cmake --preset release && cmake --build --preset release)" >&2; exit 2; }
mkdir -p "$runs"

# run NAME SCENE [ARGS...]: a fresh run directory RUNS_DIR/NAME (kept when
# resuming into it).
run() {
  local name=$1
  shift
  [[ " $* " == *" --resume "* ]] || rm -rf "${runs:?}/$name"
  echo "== $name" >&2
  "$rubble" run -q --out "$runs/$name" "$@" >/dev/null
}

run incline_slide scenes/incline_slide.toml
run incline_slide_rigid scenes/incline_slide.toml --set materials.ice.rigid=true
# The friction bound on the step scales with v_reg (see the scene): 1e-5 s
# is well inside it at v_reg = 1e-3.
run incline_creep_1e-3 scenes/incline_creep.toml --set contact.v_reg=1e-3 --set time.dt=1e-5
run incline_creep_1e-4 scenes/incline_creep.toml
run floating scenes/floating.toml
# A rigid block has no element limit and no contact: the step is ours, 1/2000 of the period.
run floating_rigid scenes/floating.toml --set materials.ice.rigid=true --set time.dt=9.47e-4
for s in 1e7 1e8 1e9; do
  run penetration_$s scenes/penetration.toml --set contact.penalty=$s
done
run stack scenes/stack.toml
run energy_drop_0.5 scenes/energy_drop.toml
run energy_drop_0.25 scenes/energy_drop.toml --set time.safety=0.25

# Outside the friction regularisation's step bound (reported in summary.md,
# not counted as checks): creep at the default step, the stack at the
# default v_reg, the energy drop at v_reg = 1e-2.
# These may stop on the runner's energy-growth check (a RunError): go on.
run incline_creep_auto_dt scenes/incline_creep.toml --set time.dt=0 2>/dev/null || true
run stack_vreg_1e-4 scenes/stack.toml --set contact.v_reg=1e-4 2>/dev/null || true
run energy_drop_vreg_1e-2 scenes/energy_drop.toml --set contact.v_reg=1e-2 2>/dev/null || true

# Restart: the whole run, and the same run stopped at 0.15 s and resumed
# from its checkpoint.
run restart_whole scenes/restart.toml
run restart_parts scenes/restart.toml --set time.duration=0.15
run restart_parts scenes/restart.toml --resume "$runs/restart_parts/checkpoint.h5"

# A forced unstable run fails (exit code 2, a RunError); without
# allow_unstable its step is refused before anything runs.
echo "== unstable" >&2
rm -rf "${runs:?}/unstable" "${runs:?}/unstable_refused"
set +e
"$rubble" run -q --out "$runs/unstable" scenes/unstable.toml >/dev/null 2>"$runs/unstable.err"
echo $? >"$runs/unstable/exit_code"
"$rubble" run -q --out "$runs/unstable_refused" scenes/unstable.toml --set time.allow_unstable=false \
  >/dev/null 2>"$runs/unstable_refused.txt"
set -e

status=0
$py "$here/analyse.py" "$runs" >"$here/summary.md" || status=$?
cat "$here/summary.md"
exit $status
