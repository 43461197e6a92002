#!/bin/sh
# Whole-run figures of the 3D DEM in a settled basin (apps/bench/basin3d.toml: 2,000 blocks
# of 0.4 x 0.3 x 0.1 m settled on a floor; issue 22's targets) and the thread gain of the
# basin against the 2D punch-through's (the shortened scenes/punch2d.toml) in the same rounds:
# docs/developer/benchmarks.md, "3D DEM in a settled basin".
#   sh apps/bench/dem3d_basin.sh [ROUNDS] [program]   (source directory)
# The basin is settled once (two threads, a few minutes) into $WORK/prep/settled.h5
# (WORK defaults to build/bench-basin3d) and reused; each round then runs its test phase
# for DURATION seconds (default 0.02) on one and two threads from that state, and the
# punch-through on one and two threads. Prints per run the steps, the wall time of the
# run [s], block-steps per second, contacts and plane contacts at the end, the coordination
# number (2 x body contacts per block), the wall time per step per contact (all contacts,
# and body contacts only: all the time charged to them), the model's memory per block, the
# punch-through's step time, and per round the two gains.
set -e
R=${1:-3}
B=${2:-build/release/apps/rubble}
W=${WORK:-build/bench-basin3d}
D=${DURATION:-0.02}
unset OMP_WAIT_POLICY GOMP_SPINCOUNT RUBBLE_OMP_WAIT
if [ ! -f "$W/prep/settled.h5" ]; then
  rm -rf "$W/prep"
  mkdir -p "$W"
  "$B" run apps/bench/basin3d.toml --threads 2 -q --out "$W/prep"
fi
P="scenes/punch2d.toml --set settle.ramp=0.04 --set settle.max_duration=0.04 --set indentor.ramp=0.01 --set indentor.stroke=0.001"
for r in $(seq "$R"); do
  for t in 1 2; do
    rm -rf "$W/t$t"
    cp -r "$W/prep" "$W/t$t"
    "$B" run apps/bench/basin3d.toml --resume "$W/t$t/settled.h5" --set "time.duration=$D" \
      --set output.vtk=false --threads "$t" -q >/dev/null
    rm -rf "$W/p$t"
    # shellcheck disable=SC2086
    "$B" run $P --threads "$t" -q --out "$W/p$t" >/dev/null 2>&1
  done
  /usr/bin/python3 -c "
import json
b = [json.load(open('$W/t%d/summary.json' % t)) for t in (1, 2)]
p = [json.load(open('$W/p%d/summary.json' % t)) for t in (1, 2)]
for t, s in zip((1, 2), b):
    n = s['blocks']
    print('round $r basin threads', t, 'steps', s['steps_run'], 'wall', round(s['wall_time [s]'], 3),
          'block-steps/s', '%.3g' % s['block_steps_per_second'], 'contacts', s['contacts'],
          'plane_contacts', s['plane_contacts'], 'coordination', round(2 * s['contacts'] / n, 2),
          'us/contact', round(1e6 * s['wall_time [s]'] / s['steps_run'] / (s['contacts'] + s['plane_contacts']), 2),
          'us/body-contact', round(1e6 * s['wall_time [s]'] / s['steps_run'] / s['contacts'], 2),
          'memory B/block', round(s['model_memory [B]'] / n))
for t, s in zip((1, 2), p):
    print('round $r punch2d threads', t, 'step_time', round(s['step_time [s]'], 3))
print('round $r gain basin', round(b[0]['wall_time [s]'] / b[1]['wall_time [s]'], 3),
      'punch2d', round(p[0]['step_time [s]'] / p[1]['step_time [s]'], 3))"
done
