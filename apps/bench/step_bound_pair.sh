#!/bin/sh
# Two rubble binaries whose 3D step differs, over whole runs of the small laboratory basin
# (scenes/lab3d_small.toml: 97 bodies, settled, then the platen through the layer), one
# run at a time on one core, seed by seed: docs/developer/benchmarks.md, "The 3D step
# bound: whole runs".
#   sh apps/bench/step_bound_pair.sh OLD NEW [SEEDS]   (source directory; SEEDS "1 2 3")
# Printed per binary and seed: the scene's step and the smallest the run took, steps, wall
# time, ms per step, the energy residual over the work done and the mean F_I over the
# stroke; then the mean wall time ratio and the mean F_I of each binary over the seeds with
# its spread (the seeds' standard deviation): the accuracy the step keeps, against the
# scatter of the rubble itself. WORK defaults to build/bench-step-bound.
set -e
OLD=${1:?old binary}
NEW=${2:?new binary}
SEEDS=${3:-1 2 3}
W=${WORK:-build/bench-step-bound}
unset OMP_WAIT_POLICY GOMP_SPINCOUNT RUBBLE_OMP_WAIT
mkdir -p "$W"
for s in $SEEDS; do
  for v in old new; do
    if [ "$v" = old ]; then b=$OLD; else b=$NEW; fi
    rm -rf "$W/$v$s"
    "$b" run scenes/lab3d_small.toml --threads 1 -q --set scene.seed="$s" \
      --set output.vtk=false --out "$W/$v$s" >/dev/null 2>&1
  done
done
/usr/bin/python3 - "$W" $SEEDS <<'EOF'
import csv, json, statistics, sys
w, seeds = sys.argv[1], sys.argv[2:]
def mean_force(d):
    rows = [r for r in csv.DictReader(l for l in open(d + '/history.csv') if not l.startswith('#'))]
    f = [float(r['F_I [N]']) for r in rows if float(r['phase [-]']) >= 1]
    return sum(f) / len(f)
res = {}
for v in ('old', 'new'):
    for s in seeds:
        d = '%s/%s%s' % (w, v, s)
        x = json.load(open(d + '/summary.json'))
        res[v, s] = (x['wall_time [s]'], mean_force(d))
        print(v, 'seed', s, 'dt %.3g dt_min %.3g' % (x['dt [s]'], x['dt_min [s]']), 'steps', x['steps'],
              'wall %.1f s' % x['wall_time [s]'], '%.3f ms/step' % (1e3 * x['wall_time [s]'] / x['steps']),
              'E_res/W %.1e' % (x['E_residual [J]'] / x['work_in [J]']), 'mean F_I %.3f N' % res[v, s][1])
wall = {v: sum(res[v, s][0] for s in seeds) for v in ('old', 'new')}
print('old/new wall time %.3f' % (wall['old'] / wall['new']))
for v in ('old', 'new'):
    f = [res[v, s][1] for s in seeds]
    sd = statistics.stdev(f) if len(f) > 1 else float('nan')
    print(v, 'mean F_I over seeds %.3f N, spread %.3f N' % (statistics.mean(f), sd))
EOF
