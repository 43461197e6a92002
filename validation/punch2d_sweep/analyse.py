#!/usr/bin/env python3
"""Analysis of the reduced thesis sweep (validation/punch2d_sweep).

Usage: analyse.py SWEEP_DIR OUT_DIR [WALL_SECONDS]

Reads SWEEP_DIR/sweep.csv and every run's history.csv; writes into OUT_DIR:
  summary.md            the table, the trend checks against thesis section 4.3
  peak_vs_tau.png       F_I^m against tau_cr, one series per mu (Fig. 4.12)
  records_mu.png        F_I(y_I) for both mu at the weakest and strongest bonds (Fig. 4.10)
The checks compare trends, not values (the thesis gives no parameter tables);
a check that fails is reported as such, not hidden.
"""
import math
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from sweep_tables import num, read_history, read_sweep  # noqa: E402

TAU = "interfaces.freeze.tau_cr"
MU = "contact.friction"
SEED = "ridge.seed"


def main(sweep_dir, out_dir, wall):
    rows = read_sweep(sweep_dir)
    ok = [r for r in rows if r["status"] == "complete" and not math.isnan(num(r["peak_force [N/m]"]))]
    taus = sorted({num(r[TAU]) for r in rows})
    mus = sorted({num(r[MU]) for r in rows})
    seeds = sorted({num(r[SEED]) for r in rows})
    peak = defaultdict(dict)  # (mu, seed) -> tau -> F
    for r in ok:
        peak[(num(r[MU]), num(r[SEED]))][num(r[TAU])] = num(r["peak_force [N/m]"])

    def mean_over_seeds(mu, tau):
        v = [peak[(mu, s)][tau] for s in seeds if tau in peak[(mu, s)]]
        return sum(v) / len(v) if v else float("nan")

    checks = []

    def check(name, passed, detail):
        checks.append((name, passed, detail))

    # 1. F_I^m rises with tau_cr (for every mu and seed).
    rising = []
    for (mu, s), d in sorted(peak.items()):
        vals = [d[t] for t in taus if t in d]
        rising.append(all(b > a for a, b in zip(vals, vals[1:])))
    check("F_I^m rises with tau_cr (every mu and geometry)", all(rising) and rising,
          "%d of %d series rise monotonically" % (sum(rising), len(rising)))
    # 2. The rise is steeper below 50 kPa than above.
    for mu in mus:
        lo = [t for t in taus if t <= 50e3]
        hi = [t for t in taus if t >= 50e3]
        if len(lo) >= 2 and len(hi) >= 2:
            s_lo = (mean_over_seeds(mu, lo[-1]) - mean_over_seeds(mu, lo[0])) / (lo[-1] - lo[0])
            s_hi = (mean_over_seeds(mu, hi[-1]) - mean_over_seeds(mu, hi[0])) / (hi[-1] - hi[0])
            check("dF_I^m/dtau_cr steeper below 50 kPa than above (mu = %g)" % mu, s_lo > s_hi,
                  "%.3g vs %.3g N/m per Pa" % (s_lo, s_hi))
    # 3. Friction raises F_I^m for weak bonds, negligibly for strong ones.
    if len(mus) >= 2:
        m0, m1 = mus[0], mus[-1]
        gain = {}
        for t in taus:
            a, b = mean_over_seeds(m0, t), mean_over_seeds(m1, t)
            gain[t] = (b - a) / a if a > 0 else float("nan")
        weak, strong = gain[taus[0]], gain[taus[-1]]
        check("friction mu %g -> %g raises F_I^m more for the weakest bonds than for the strongest"
              % (m0, m1), weak > strong,
              "gain %.1f%% at tau_cr = %g kPa, %.1f%% at %g kPa (thesis: up to 28%% for weak, "
              "negligible for strong)" % (100 * weak, taus[0] / 1e3, 100 * strong, taus[-1] / 1e3))
    # 4. Geometry changes F_I^m by tens of percent.
    spreads = []
    for mu in mus:
        for t in taus:
            v = [peak[(mu, s)][t] for s in seeds if t in peak[(mu, s)]]
            if len(v) >= 2 and min(v) > 0:
                spreads.append(max(v) / min(v) - 1)
    if spreads:
        check("geometry (ridge seed) changes F_I^m by tens of percent",
              max(spreads) >= 0.1,
              "largest / smallest - 1 over the seeds: mean %.0f%%, up to %.0f%%"
              % (100 * sum(spreads) / len(spreads), 100 * max(spreads)))
    # 5. Every record: steep rise to a peak, steep drop, falling post-peak.
    shape = []
    for r in ok:
        a_path = os.path.join(sweep_dir, r["run"], "analysis.json")
        import json
        with open(a_path) as f:
            a = json.load(f)
        shape.append(a["drop [-]"] > 0.3 and a["peak_y [m]"] < 0.2 * a["stroke [m]"])
    check("each record rises steeply to its peak (in the first 20% of the stroke) and drops "
          "by more than 30% after it", all(shape) and shape,
          "%d of %d runs" % (sum(shape), len(shape)))

    # Plots.
    fig, ax = plt.subplots(figsize=(6, 4))
    for i, mu in enumerate(mus):
        for s in seeds:
            d = peak[(mu, s)]
            xs = [t for t in taus if t in d]
            ax.plot([x / 1e3 for x in xs], [d[x] / 1e3 for x in xs], "o", color="C%d" % i, alpha=0.5,
                    ms=4)
        ax.plot([t / 1e3 for t in taus], [mean_over_seeds(mu, t) / 1e3 for t in taus], "-",
                color="C%d" % i, label="mu = %g (mean of %d geometries)" % (mu, len(seeds)))
    ax.set_xlabel("freeze-bond shear strength tau_cr [kPa]")
    ax.set_ylabel("peak load F_I^m [kN/m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "peak_vs_tau.png"), dpi=120)
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=False)
    for ax, t in zip(axes, [taus[0], taus[-1]]):
        for i, mu in enumerate(mus):
            r = next((r for r in ok if num(r[TAU]) == t and num(r[MU]) == mu
                      and num(r[SEED]) == seeds[0]), None)
            if not r:
                continue
            h = read_history(os.path.join(sweep_dir, r["run"], "history.csv"))
            test = [k for k, p in enumerate(h["phase [-]"]) if p > 0.5]
            ax.plot([1e3 * h["y_I [m]"][k] for k in test], [1e-3 * h["F_I [N/m]"][k] for k in test],
                    color="C%d" % i, lw=1, label="mu = %g" % mu)
        ax.set_title("tau_cr = %g kPa, geometry %d" % (t / 1e3, seeds[0]))
        ax.set_xlabel("y_I [mm]")
        ax.set_ylabel("F_I [kN/m]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "records_mu.png"), dpi=120)
    plt.close(fig)

    # Summary.
    lines = ["# Reduced thesis sweep: F_I^m against tau_cr, mu and geometry (thesis section 4.3)", "",
             "Rerun: `validation/punch2d_sweep/run.sh` (resumable). Sweep file: `sweep.toml`; scene: "
             "the embedded demo punch-through test (10 m x 2.5 m keel, about 1,000 triangles, "
             "v_I = 0.1 m/s, 0.3 s acceleration ramp), stroke 0.05 m, sigma_cr = 100 kPa held fixed, "
             "tau_cr swept. %d of %d runs complete." % (len(ok), len(rows)), ""]
    if wall:
        lines += ["Wall time of the last rerun: %s s on this machine (%d runs, 2 at a time)." % (wall, len(rows)), ""]
    lines += ["## Trend checks against the thesis", "", "| check | result | detail |", "|---|---|---|"]
    for name, passed, detail in checks:
        lines.append("| %s | %s | %s |" % (name, "yes" if passed else "**no**", detail))
    lines += ["", "## Peak loads F_I^m [kN/m] (mean over geometries; each geometry in brackets)", "",
              "| tau_cr [kPa] | " + " | ".join("mu = %g" % m for m in mus) + " |",
              "|---|" + "---|" * len(mus)]
    for t in taus:
        cells = []
        for mu in mus:
            v = [peak[(mu, s)].get(t, float("nan")) for s in seeds]
            cells.append("%.1f (%s)" % (mean_over_seeds(mu, t) / 1e3, ", ".join("%.1f" % (x / 1e3) for x in v)))
        lines.append("| %g | %s |" % (t / 1e3, " | ".join(cells)))
    lines += ["", "## Shear strength by Eq. 2.1 [kPa] (mean over runs)", "",
              "| tau_cr [kPa] | mu | alpha = 0 plug | displaced plug | recorded motion |", "|---|---|---|---|---|"]
    for t in taus:
        for mu in mus:
            rs = [r for r in ok if num(r[TAU]) == t and num(r[MU]) == mu]
            if rs:
                m = lambda k: sum(num(r[k]) for r in rs) / len(rs) / 1e3  # noqa: E731
                lines.append("| %g | %g | %.2f | %.2f | %.2f |" % (t / 1e3, mu, m("tau_alpha0 [Pa]"),
                             m("tau_displaced [Pa]"), m("tau_motion [Pa]")))
    lines += ["", "## How the bonds failed (failed bond points at the end of the stroke, mean over runs)", "",
              "| tau_cr [kPa] | mu | tensile | shear | tensile share |", "|---|---|---|---|---|"]
    for t in taus:
        for mu in mus:
            rs = [r for r in ok if num(r[TAU]) == t and num(r[MU]) == mu]
            if rs:
                ft = sum(num(r["failed_tensile [-]"]) for r in rs) / len(rs)
                fs = sum(num(r["failed_shear [-]"]) for r in rs) / len(rs)
                lines.append("| %g | %g | %.1f | %.1f | %.0f%% |" % (t / 1e3, mu, ft, fs,
                             100 * ft / (ft + fs) if ft + fs > 0 else 0))
    lines += ["", "## Discussion", "", open(os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                         "discussion.md")).read().strip()]
    failed = [r for r in rows if r["status"] != "complete"]
    if failed:
        lines += ["", "## Runs that did not complete", ""]
        for r in failed:
            lines.append("- %s: %s %s" % (r["run"], r["status"], r["error"]))
    lines += ["", "![peak load against tau_cr](peak_vs_tau.png)", "", "![records](records_mu.png)", ""]
    with open(os.path.join(out_dir, "summary.md"), "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit("usage: analyse.py SWEEP_DIR OUT_DIR [WALL_SECONDS]")
    main(sys.argv[1], sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None)
