#!/usr/bin/env python3
"""Writes sweep.toml, the full-scale 2D study's 56 runs (validation/punch2d_full).

Usage: make_sweeps.py   (in this folder)

Two series over four geometries and two friction values: sigma_cr held at
100 kPa, and beta = tau_cr / sigma_cr held at 0.5; tau_cr 50 kPa with
sigma_cr 100 kPa is in both and runs once. Seed by seed, so that a partly
run study holds whole geometries.
"""

# The four geometries: the first four ridge seeds whose rubble under the
# indentor is joined to the keel by freeze bonds when the test starts
# (bonded_attached = 1). Seed 2's plug hangs from the indentor section only
# and seed 5 has no rubble bonded under it: their punches meet no bonded
# rubble (F_I about 1 kN/m over the first 12 mm; summary.md).
SEEDS = (1, 3, 4, 6)

HEAD = '''# The full-scale 2D study of Publication IV (thesis section 4.3, Figs.
# 4.10-4.12; validation/punch2d_full/summary.md): the shipped punch-through
# scene (scenes/punch2d.toml: 20 m x 4 m keel, 2 m indentor at 0.05 m/s,
# bonds frozen at rest) on four keel geometries (ridge seeds 1, 3, 4 and 6:
# make_sweeps.py says why not 2 and 5), friction
# 0.05 and 0.3, tau_cr 10, 25, 50 and 100 kPa in two series: sigma_cr held
# at 100 kPa, and beta = tau_cr / sigma_cr held at 0.5 (sigma_cr = 2
# tau_cr). tau_cr 50 kPa with sigma_cr 100 kPa belongs to both: 56 runs,
# seed by seed so that a partly run study holds whole geometries. Written
# by make_sweeps.py; rerun: validation/punch2d_full/run.sh (resumable, on
# the binary of tag study2d-1).
[sweep]
name = "punch2d_full"
scene = "../../scenes/punch2d.toml"
jobs = 2
analyze = true

[sweep.set]
"output.interval" = 0.0   # frames at the indentor snapshots only (5, 20, 50, 100, 200 mm)
'''


def main():
    runs = []
    for seed in SEEDS:
        for mu in (0.05, 0.3):
            for tau in (10e3, 25e3, 50e3, 100e3):
                for sigma in sorted({100e3, 2 * tau}):
                    runs.append('[[sweep.runs]]\n"ridge.seed" = %d\n"contact.friction" = %r\n'
                                '"interfaces.freeze.tau_cr" = %.1f\n'
                                '"interfaces.freeze.sigma_cr" = %.1f\n' % (seed, mu, tau, sigma))
    with open("sweep.toml", "w") as f:
        f.write(HEAD + "\n" + "\n".join(runs))
    print(f"sweep.toml: {len(runs)} runs")


if __name__ == "__main__":
    main()
