#!/usr/bin/env python3
"""Analysis of the mass-scaling study (validation/mass_scaling).

Usage: analyse.py SWEEP_DIR OUT_DIR [WALL_SECONDS]

Reads SWEEP_DIR/sweep.csv, every run's history.csv, analysis.json and
summary.json; writes into OUT_DIR:
  summary.md    per mass scale f: time step, steps, wall time, failure peak
                F_I^m and its displacement, residual load, their change
                against f = 1, and the largest f within 2%, 5% and 10%
  records.png   F_I(y_I) for every f
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from sweep_tables import num, read_history, read_sweep  # noqa: E402

F = "time.mass_scale"


def main(sweep_dir, out_dir, wall):
    rows = read_sweep(sweep_dir)
    runs = []
    for r in rows:
        d = {"f": num(r[F]), "run": r["run"], "status": r["status"], "error": r.get("error", "")}
        if r["status"] == "complete":
            with open(os.path.join(sweep_dir, r["run"], "summary.json")) as fs:
                s = json.load(fs)
            with open(os.path.join(sweep_dir, r["run"], "analysis.json")) as fa:
                a = json.load(fa)
            d.update(dt=s["dt [s]"], steps=s["steps"], wall=s["wall_time [s]"],
                     t_settle=s["t_test_start [s]"], peak=a["peak_force [N/m]"],
                     peak_y=a["peak_y [m]"], residual=a["residual_force [N/m]"],
                     max_force=a["max_force [N/m]"])
        runs.append(d)
    runs.sort(key=lambda d: d["f"])
    ref = next((d for d in runs if d["f"] == 1 and "peak" in d), None)

    fig, ax = plt.subplots(figsize=(7, 4.2))
    for i, d in enumerate(runs):
        if "peak" not in d:
            continue
        h = read_history(os.path.join(sweep_dir, d["run"], "history.csv"))
        test = [k for k, p in enumerate(h["phase [-]"]) if p > 0.5]
        ax.plot([1e3 * h["y_I [m]"][k] for k in test], [1e-3 * h["F_I [N/m]"][k] for k in test],
                lw=1, color="C%d" % i, label="f = %g" % d["f"])
    ax.set_xlabel("indentor displacement y_I [mm]")
    ax.set_ylabel("indentor load F_I [kN/m]")
    ax.set_title("demo punch-through, mass scale f (inertia x f, weight x 1)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "records.png"), dpi=120)
    plt.close(fig)

    def rel(d, k):
        return (d[k] - ref[k]) / ref[k] if ref and ref[k] else float("nan")

    lines = ["# Mass scaling: its effect on the punch-through load record", "",
             "Rerun: `validation/mass_scaling/run.sh` (resumable). Sweep file: `sweep.toml` "
             "(the embedded default scene, stroke 0.05 m, settling stretched by sqrt(f)).", "",
             "Mass scaling multiplies the inertia by f and keeps the weight, so the stable step "
             "grows by sqrt(f) and every inertial effect grows as if the test ran sqrt(f) times "
             "faster. What it does to the load record is measured here against f = 1.", "",
             "| f | dt [s] | steps | wall [s] | speed-up | settled at [s] | F_I^m [kN/m] | change | "
             "y at peak [mm] | residual F_I^r [kN/m] | change |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for d in runs:
        if "peak" not in d:
            lines.append("| %g | %s: %s |||||||||" % (d["f"], d["status"], d["error"][:120]))
            continue
        lines.append("| %g | %.3g | %d | %.0f | %.1f | %.2f | %.2f | %+.1f%% | %.2f | %.2f | %+.1f%% |"
                     % (d["f"], d["dt"], d["steps"], d["wall"],
                        ref["wall"] / d["wall"] if ref else float("nan"), d["t_settle"],
                        d["peak"] / 1e3, 100 * rel(d, "peak"), 1e3 * d["peak_y"],
                        d["residual"] / 1e3, 100 * rel(d, "residual")))
    lines.append("")
    for tol in (0.02, 0.05, 0.10):
        ok = [d["f"] for d in runs if "peak" in d and abs(rel(d, "peak")) <= tol]
        # the largest f such that every f up to it stays within the tolerance
        best = 1.0
        for d in runs:
            if "peak" not in d or abs(rel(d, "peak")) > tol:
                break
            best = d["f"]
        lines.append("- F_I^m within %d%% of f = 1 up to f = %g (every f up to it); within it at f = %s."
                     % (round(100 * tol), best, ", ".join("%g" % x for x in ok)))
    lines += ["", "![records](records.png)", "", "What it shows: discussion.md.", ""]
    if wall:
        lines.append("Wall time of the study: %s s (RUBBLE_JOBS runs at a time, default 2, on 2 cores; "
                     "`wall` above is each run's own)." % wall)
    with open(os.path.join(out_dir, "summary.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None)
