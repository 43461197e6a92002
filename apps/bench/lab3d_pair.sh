#!/bin/sh
# Two rubble binaries side by side on the laboratory basin (scenes/lab3d.toml: 617 blocks,
# 3,966 tetrahedra, in water under a platen), each on one core at the same time, from one
# state: docs/developer/benchmarks.md, "3D DEM in the laboratory basin".
#   sh apps/bench/lab3d_pair.sh OLD NEW [RUN_DIR] [HOURS]   (source directory)
# RUN_DIR: a run directory of scenes/lab3d.toml holding checkpoint.h5 (a run stopped while
# its blocks rest in contact). Without it the basin is run once with NEW on two threads for
# PREP_HOURS (default 0.35: the rain lands and the layer is settling, t of about 10 s) into
# $WORK/prep (WORK defaults to build/bench-lab3d) and reused. Each binary then resumes a
# copy of it for HOURS of wall time (default 0.04) on one thread; printed: the steps each
# ran, block-steps per second, their ratio, and whether the history rows both wrote are
# the same bits.
set -e
OLD=${1:?old binary}
NEW=${2:?new binary}
W=${WORK:-build/bench-lab3d}
H=${4:-0.04}
unset OMP_WAIT_POLICY GOMP_SPINCOUNT RUBBLE_OMP_WAIT
if [ -n "${3:-}" ]; then
  S=$3
else
  S=$W/prep
  if [ ! -f "$S/checkpoint.h5" ]; then
    rm -rf "$S"
    mkdir -p "$W"
    "$NEW" run scenes/lab3d.toml --threads 2 -q --set output.vtk=false \
      --set output.checkpoint_interval=0.5 --max-wall-time "${PREP_HOURS:-0.35}" --out "$S" || true
  fi
fi
for v in old new; do
  rm -rf "$W/$v"
  mkdir -p "$W"
  cp -r "$S" "$W/$v"
  rm -rf "$W/$v/vtk"
  mkdir -p "$W/$v/vtk"
done
"$OLD" run scenes/lab3d.toml --resume "$W/old/checkpoint.h5" --threads 1 -q \
  --max-wall-time "$H" >/dev/null 2>&1 &
"$NEW" run scenes/lab3d.toml --resume "$W/new/checkpoint.h5" --threads 1 -q \
  --max-wall-time "$H" >/dev/null 2>&1 &
wait
/usr/bin/python3 -c "
import json
s = [json.load(open('$W/%s/summary.json' % v)) for v in ('old', 'new')]
a, b = (open('$W/%s/history.csv' % v).read().splitlines() for v in ('old', 'new'))
n = min(len(a), len(b))
for v, x in zip(('old', 'new'), s):
    print(v, 'steps', x['steps_run'], 't_end', round(x['t_end [s]'], 4), 'block-steps/s',
          '%.3g' % x['block_steps_per_second'], 'contacts', x['contacts'])
print('new/old', round(s[1]['block_steps_per_second'] / s[0]['block_steps_per_second'], 3),
      'common history rows', n, 'identical' if a[:n] == b[:n] else 'DIFFERENT')"
