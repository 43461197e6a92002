#!/usr/bin/env python3
"""Plots of one 3D punch-through run (run by `rubble analyze RUN_DIR`), or of
the mean records of several (`plot_punch3d.py --mean MEAN.csv`).

Reads RUN_DIR/records.csv and RUN_DIR/analysis.json; writes into RUN_DIR:
  loads.png           F_I (and F_ref, F_R with a reference run) against y_I
  wall_force.png      F_x on the instrumented wall against y_I
  moving_volume.png   volume of rubble moving down faster than each speed
  cone_angle.png      alpha_t against y_I (round indentor)
With --mean: MEAN.png beside MEAN.csv, each mean record with its spread.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    head, data = rows[0], rows[1:]
    cols = {name: [] for name in head}
    for r in data:
        for name, v in zip(head, r):
            cols[name].append(float(v) if v not in ("", "nan", "-nan") else float("nan"))
    return cols


def save(fig, path, written):
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    written.append(path)


def one_run(run_dir):
    r = read(os.path.join(run_dir, "records.csv"))
    with open(os.path.join(run_dir, "analysis.json")) as f:
        a = json.load(f)
    y = [1e3 * v for v in r["y_I [m]"]]  # mm
    written = []
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.plot(y, r["F_I [N]"], lw=1.0, label="F_I")
    if "reference" in a:
        ax.plot(y, r["F_ref [N]"], lw=1.0, label="F_I of the reference run")
        ax.plot(y, r["F_R [N]"], lw=1.4, label="F_R = F_I - F_ref")
    ax.axhline(a["level_force [N]"], color="0.5", ls="--", lw=1,
               label="F_I^m = %.4g N" % a["level_force [N]"])
    ax.set_xlabel("indentor displacement y_I [mm]")
    ax.set_ylabel("force [N]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, os.path.join(run_dir, "loads.png"), written)
    if "F_x [N]" in r:
        fig, ax = plt.subplots(figsize=(6.5, 4))
        ax.plot(y, r["F_x [N]"], lw=1.0)
        ax.axhline(a["wall_initial [N]"], color="0.5", ls="--", lw=1, label="F_x0")
        ax.set_xlabel("indentor displacement y_I [mm]")
        ax.set_ylabel("force on the instrumented wall F_x [N]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        save(fig, os.path.join(run_dir, "wall_force.png"), written)
    vols = [c for c in r if c.startswith("V_down_")]
    if vols:
        fig, ax = plt.subplots(figsize=(6.5, 4))
        for c in vols:
            ax.plot(y, r[c], label="v > " + c[7:c.index(" ")] + " m/s")
        ax.set_xlabel("indentor displacement y_I [mm]")
        ax.set_ylabel("volume of blocks moving down [m^3]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        save(fig, os.path.join(run_dir, "moving_volume.png"), written)
    if "alpha_t [deg]" in r:
        fig, ax = plt.subplots(figsize=(6.5, 4))
        ax.plot(y, r["alpha_t [deg]"])
        ax.set_xlabel("indentor displacement y_I [mm]")
        ax.set_ylabel("cone angle alpha_t [deg]")
        ax.grid(alpha=0.3)
        save(fig, os.path.join(run_dir, "cone_angle.png"), written)
    for p in written:
        print("wrote", p)


def mean(path):
    m = read(path)
    y = [1e3 * v for v in m["y_I [m]"]]
    names = [c[:-len(c.split("_mean")[-1]) - 5] for c in m if "_mean" in c]
    fig, axes = plt.subplots(len(names), 1, figsize=(6.5, 2.6 * len(names)), squeeze=False)
    for ax, q in zip(axes[:, 0], names):
        unit = [c for c in m if c.startswith(q + "_mean")][0][len(q) + 5:]
        mu = m[q + "_mean" + unit]
        sd = m[q + "_std" + unit]
        ax.plot(y, mu, lw=1.2, label=q + " mean")
        ax.fill_between(y, [a - b for a, b in zip(mu, sd)], [a + b for a, b in zip(mu, sd)],
                        alpha=0.3, label="+- one standard deviation")
        ax.plot(y, m[q + "_min" + unit], color="0.6", lw=0.6)
        ax.plot(y, m[q + "_max" + unit], color="0.6", lw=0.6, label="extremes")
        ax.set_ylabel(q + unit)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[-1, 0].set_xlabel("indentor displacement y_I [mm]")
    out = os.path.splitext(path)[0] + ".png"
    save(fig, out, [])
    print("wrote", out)


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--mean":
        mean(sys.argv[2])
    elif len(sys.argv) == 2:
        one_run(sys.argv[1])
    else:
        sys.exit("usage: plot_punch3d.py RUN_DIR | --mean MEAN.csv")
