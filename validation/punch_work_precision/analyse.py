#!/usr/bin/env python3
"""Analysis of the punch-through work-precision study
(validation/punch_work_precision).

Usage: analyse.py SWEEP_DIR OUT_DIR [WALL_SECONDS]

The reference is the run at the finest settings (smallest element size,
then smallest safety factor, then largest penalty). For every run: the
errors of the failure peak F_I^m, of its displacement y_I at the peak and of
the residual load F_I^r against the reference, with the run's wall time and
element-steps (cells x steps: the load-independent cost). Writes into
OUT_DIR: summary.md (the table, the cheapest settings for 1%, 5% and 10%
error in F_I^m), work_precision.png (log-log: cost against error) and
records.png (F_I(y_I) of every run).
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

H, SF, PEN = "ridge.element_size", "time.safety", "contact.penalty"


def main(sweep_dir, out_dir, wall):
    rows = read_sweep(sweep_dir)
    runs = []
    for r in rows:
        d = {"h": num(r[H]), "sf": num(r[SF]), "pen": num(r[PEN]), "run": r["run"],
             "status": r["status"], "error": r.get("error", "")}
        if r["status"] == "complete":
            with open(os.path.join(sweep_dir, r["run"], "summary.json")) as fs:
                s = json.load(fs)
            with open(os.path.join(sweep_dir, r["run"], "analysis.json")) as fa:
                a = json.load(fa)
            d.update(cells=s["cells"], steps=s["steps"], wall=s["wall_time [s]"],
                     peak=a["peak_force [N/m]"], peak_y=a["peak_y [m]"],
                     residual=a["residual_force [N/m]"])
            d["work"] = float(d["cells"]) * float(d["steps"])
        runs.append(d)
    done = [d for d in runs if "peak" in d]
    if not done:
        sys.exit("no complete run in %s" % sweep_dir)
    ref = min(done, key=lambda d: (d["h"], d["sf"], -d["pen"]))
    for d in done:
        d["e_peak"] = abs(d["peak"] - ref["peak"]) / abs(ref["peak"])
        d["e_y"] = abs(d["peak_y"] - ref["peak_y"]) / abs(ref["peak_y"])
        d["e_res"] = abs(d["residual"] - ref["residual"]) / abs(ref["peak"])

    def label(d):
        return "h %g m, safety %g, s %.3g Pa" % (d["h"], d["sf"], d["pen"])

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, key, name in ((axes[0], "e_peak", "error of F_I^m"),
                          (axes[1], "e_y", "error of y_I at the peak")):
        for i, d in enumerate(done):
            if d is ref:
                continue
            ax.loglog([max(d[key], 1e-4)], [d["wall"]], "o", color="C%d" % (i % 10),
                      label=label(d))
        ax.set_xlabel(name + " against the reference [-] (1e-4 = below)")
        ax.set_ylabel("wall time [s]")
        ax.grid(alpha=0.3, which="both")
    axes[0].axvline(0.01, color="k", lw=0.5, ls=":")
    axes[0].axvline(0.05, color="k", lw=0.5, ls=":")
    axes[0].axvline(0.10, color="k", lw=0.5, ls=":")
    axes[1].legend(fontsize=6, loc="best")
    fig.suptitle("demo punch-through: run time against error (reference: %s, %.0f s)"
                 % (label(ref), ref["wall"]), fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "work_precision.png"), dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4.2))
    for i, d in enumerate(done):
        hist = read_history(os.path.join(sweep_dir, d["run"], "history.csv"))
        test = [k for k, p in enumerate(hist["phase [-]"]) if p > 0.5]
        ax.plot([1e3 * hist["y_I [m]"][k] for k in test],
                [1e-3 * hist["F_I [N/m]"][k] for k in test], lw=1.6 if d is ref else 0.8,
                color="k" if d is ref else "C%d" % (i % 10), label=label(d))
    ax.set_xlim(0, 2)
    ax.set_xlabel("indentor displacement y_I [mm]")
    ax.set_ylabel("indentor load F_I [kN/m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "records.png"), dpi=120)
    plt.close(fig)

    lines = ["# Run time against error: the punch-through", "",
             "Rerun: `validation/punch_work_precision/run.sh` (resumable; `RUBBLE_JOBS=1` runs one "
             "at a time). Sweep file: `sweep.toml` (the embedded default scene, 0.02 m stroke). No "
             "exact answer exists: the reference is the run at the finest settings, %s "
             "(%d cells, %d steps, %.0f s)." % (label(ref), ref["cells"], ref["steps"], ref["wall"]),
             "",
             "Errors: |F_I^m - ref| / ref, |y_peak - ref| / ref, and |F_I^r - ref| over the "
             "reference peak (the residual is a small number). Wall time is each run's "
             "`wall_time [s]` on the shared 2-core machine (noisy by up to 2x); element-steps "
             "are the load-independent cost.", "",
             "| element size [m] | safety [-] | penalty s [Pa] | cells | steps | element-steps | "
             "wall [s] | F_I^m [kN/m] | error | y at peak [mm] | error | F_I^r [kN/m] | error |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for d in sorted(runs, key=lambda d: (-d["h"], -d["sf"], d["pen"])):
        if "peak" not in d:
            lines.append("| %g | %g | %.3g | %s: %s |||||||||" % (d["h"], d["sf"], d["pen"],
                                                              d["status"], d["error"][:100]))
            continue
        lines.append("| %g | %g | %.3g | %d | %d | %.3g | %.0f | %.2f | %s | %.3f | %s | %.2f | %s |"
                     % (d["h"], d["sf"], d["pen"], d["cells"], d["steps"], d["work"], d["wall"],
                        d["peak"] / 1e3, "ref" if d is ref else "%.1f %%" % (100 * d["e_peak"]),
                        1e3 * d["peak_y"], "ref" if d is ref else "%.1f %%" % (100 * d["e_y"]),
                        d["residual"] / 1e3, "ref" if d is ref else "%.1f %%" % (100 * d["e_res"])))
    lines += ["", "Cheapest settings (fewest element-steps) whose F_I^m is within each error of "
              "the reference:", "",
              "| error at most | element size [m] | safety [-] | penalty s [Pa] | element-steps | "
              "wall [s] | error of F_I^m | error of y at peak |", "|---|---|---|---|---|---|---|---|"]
    for tol in (0.01, 0.05, 0.10):
        ok = [d for d in done if d is not ref and d["e_peak"] <= tol]
        if not ok:
            lines.append("| %d %% | none of the runs but the reference |||||||" % round(100 * tol))
            continue
        b = min(ok, key=lambda d: d["work"])
        lines.append("| %d %% | %g | %g | %.3g | %.3g | %.0f | %.1f %% | %.1f %% |"
                     % (round(100 * tol), b["h"], b["sf"], b["pen"], b["work"], b["wall"],
                        100 * b["e_peak"], 100 * b["e_y"]))
    lines += ["", "![run time against error](work_precision.png)", "", "![records](records.png)", "",
              "What it shows: discussion.md.", ""]
    if wall:
        lines.append("Wall time of the study: %s s." % wall)
    with open(os.path.join(out_dir, "summary.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None)
