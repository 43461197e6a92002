#!/usr/bin/env python3
"""Analysis of the full-scale 2D study (validation/punch2d_full).

Usage: analyse.py RUNS_DIR OUT_DIR

RUNS_DIR holds the three sweeps' directories punch2d_full_mesh,
punch2d_full and punch2d_full_qs (their sweep.csv and runs). Writes into
OUT_DIR: summary.md (every table and check), mesh.csv, study.csv, and the
plots peak_vs_tau.png (Fig. 4.12, both series), records.png (Fig. 4.10),
plug_buoyancy.png (the Publication IV relation), dissolution.png (the
post-peak load against the plug's dissolution), spikes.png, quasi_static.png
and snapshots.png (Fig. 4.11, rendered from the VTK frames). A check that
fails is reported as such.
"""
import csv
import json
import math
import os
import sys
import xml.etree.ElementTree as ET
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from sweep_tables import num, read_history, read_sweep  # noqa: E402

TAU, SIG, MU, SEED = ("interfaces.freeze.tau_cr", "interfaces.freeze.sigma_cr",
                      "contact.friction", "ridge.seed")
H = 4.0  # rubble thickness h [m]: A = 2 h in Eq. 2.1


def kpa(x):
    return f"{x / 1e3:.1f}"


def pct(x):
    return f"{100 * x:+.0f}%"


def ok_rows(rows):
    return [r for r in rows if r["status"] == "complete" and math.isfinite(num(r["peak_force [N/m]"]))]


def analysis(run_dir):
    with open(os.path.join(run_dir, "analysis.json")) as f:
        return json.load(f)


def test_record(run_dir):
    h = read_history(os.path.join(run_dir, "history.csv"))
    keep = [i for i, p in enumerate(h["phase [-]"]) if p > 0.5]
    return {k: np.array([v[i] for i in keep]) for k, v in h.items()}


def fit(x, y):
    """Least-squares line y = a + b x and the correlation coefficient r."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    b, a = np.polyfit(x, y, 1)
    r = float(np.corrcoef(x, y)[0, 1]) if len(x) > 2 else float("nan")
    return a, b, r


class Report:
    def __init__(self):
        self.lines = []
        self.checks = []

    def __call__(self, *s):
        self.lines.append(" ".join(str(x) for x in s))

    def table(self, head, rows):
        self("| " + " | ".join(head) + " |")
        self("|" + "---|" * len(head))
        for r in rows:
            self("| " + " | ".join(str(c) for c in r) + " |")
        self("")

    def check(self, name, passed, detail):
        self.checks.append((name, passed, detail))


def mesh_check(rep, runs, out_dir):
    d = os.path.join(runs, "punch2d_full_mesh")
    if not os.path.exists(os.path.join(d, "sweep.csv")):
        rep("The mesh check has not run.\n")
        return
    rows = ok_rows(read_sweep(d))
    rep("## Mesh check\n")
    rep("Seed 1, mu 0.3, sigma_cr 100 kPa, the full stroke; differences against the finest "
        "mesh (0.2 m).\n")
    by = defaultdict(dict)
    for r in rows:
        by[num(r[TAU])][num(r["ridge.element_size"])] = r
    out = []
    for tau in sorted(by):
        fine = by[tau].get(0.2)
        for h in sorted(by[tau], reverse=True):
            r = by[tau][h]
            pf, res, tb = num(r["peak_force [N/m]"]), num(r["residual_force [N/m]"]), num(r["tau_bonded [Pa]"])
            rel = lambda k: (num(r[k]) / num(fine[k]) - 1) if fine else float("nan")  # noqa: E731
            out.append([kpa(tau), h, f"{pf / 1e3:.1f}", pct(rel("peak_force [N/m]")),
                        f"{res / 1e3:.2f}", pct(rel("residual_force [N/m]")),
                        kpa(tb), f"{num(r['wall_time [s]']) / 60:.1f}"])
    rep.table(["tau_cr [kPa]", "element [m]", "F_I^m [kN/m]", "vs 0.2 m", "F_I^r [kN/m]", "vs 0.2 m",
               "tau (bonded plug) [kPa]", "wall [min]"], out)
    with open(os.path.join(out_dir, "mesh.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["tau_cr [Pa]", "element_size [m]", "peak_force [N/m]", "residual_force [N/m]",
                    "tau_bonded [Pa]", "wall_time [s]"])
        for tau in sorted(by):
            for h in sorted(by[tau]):
                r = by[tau][h]
                w.writerow([tau, h, r["peak_force [N/m]"], r["residual_force [N/m]"], r["tau_bonded [Pa]"],
                            r["wall_time [s]"]])
    for tau in sorted(by):
        if 0.25 in by[tau] and 0.2 in by[tau]:
            d25 = num(by[tau][0.25]["peak_force [N/m]"]) / num(by[tau][0.2]["peak_force [N/m]"]) - 1
            rep.check(f"mesh: F_I^m at 0.25 m within 10% of 0.2 m (tau_cr {kpa(tau)} kPa)", abs(d25) <= 0.1,
                      pct(d25))


def series_of(r):
    """'sigma' (sigma_cr 100 kPa), 'beta' (sigma_cr = 2 tau_cr) or both."""
    tau, sig = num(r[TAU]), num(r[SIG])
    s = []
    if abs(sig - 100e3) < 1:
        s.append("sigma")
    if abs(sig - 2 * tau) < 1:
        s.append("beta")
    return s


def study(rep, runs, out_dir):
    d = os.path.join(runs, "punch2d_full")
    if not os.path.exists(os.path.join(d, "sweep.csv")):
        rep("The study has not run.\n")
        return None
    all_rows = read_sweep(d)
    rows = ok_rows(all_rows)
    rep("## The study\n")
    n_total, n_done = len(all_rows), len(rows)
    cpu = 0.0
    for r in rows:
        with open(os.path.join(d, r["run"], "summary.json")) as f:
            cpu += json.load(f).get("cpu_time [s]", float("nan"))
    rep(f"{n_done} of {n_total} runs complete; their processor time {cpu / 3600:.2f} core-hours "
        f"(mean {cpu / max(n_done, 1) / 60:.1f} min per run, one thread each).\n")
    if not rows:
        return None
    # The preparation: at rest, no bond failed in the release before the
    # indentor moved, and the plug bonded to the keel when the test starts.
    at_rest = failed = over = 0
    unbonded = []
    for r in rows:
        with open(os.path.join(d, r["run"], "summary.json")) as f:
            s = json.load(f)
        rel = s.get("release") or {}
        at_rest += bool(s.get("settled_at_rest")) and bool(rel.get("at_rest"))
        failed += int(rel.get("bond_points_failed", 0))
        over += int((s.get("freeze") or {}).get("bond_points_over_strength_at_rest", 0))
        if num(r.get("bonded_at_start [-]", "nan")) < 0.5:
            unbonded.append(r["run"])
    rep(f"Preparation: {at_rest} of {n_done} keels at rest after settling and after the bonds' release; "
        f"{failed} bond points failed in the releases (before the indentor moved); {over} points "
        f"would have been over their strength at rest had the bonds not been frozen there "
        f"(settle.freeze = \"rest\"); runs whose plug is not bonded to the keel when the test starts: "
        f"{', '.join(unbonded) if unbonded else 'none'}.\n")
    rep.check("no bond fails before the indentor moves (every strength, both series)", failed == 0,
              f"{failed} points failed in {n_done} releases")
    rep.check("every keel at rest before the test, its plug bonded to the keel", at_rest == n_done and not unbonded,
              f"{at_rest} of {n_done} at rest; plug not bonded: {len(unbonded)}")
    # Where the bonded plug detaches (rubble analyze: the first test record
    # at which no chain of intact bonds joins it to the fixed structure).
    for r in rows:
        y = num(r.get("bonded_plug_detach_y [m]", "nan"))
        r["detach_y [m]"] = str(y) if y >= 0 else "nan"
    # The table, per run.
    out = []
    for r in rows:
        out.append([r["run"], int(num(r[SEED])), num(r[MU]), kpa(num(r[TAU])), kpa(num(r[SIG])),
                    f"{num(r['peak_force [N/m]']) / 1e3:.1f}", f"{num(r['peak_y [m]']) * 1e3:.3f}",
                    f"{100 * num(r['drop [-]']):.0f}", f"{num(r['residual_force [N/m]']) / 1e3:.2f}",
                    f"{num(r['bonded_plug_load [N/m]']) / 1e3:.2f}", f"{num(r['detach_y [m]']) * 1e3:.1f}",
                    kpa(num(r["tau_alpha0 [Pa]"])),
                    kpa(num(r["tau_bonded [Pa]"])), int(num(r["failed_tensile [-]"])),
                    int(num(r["failed_shear [-]"])), int(num(r["spikes [-]"])) if math.isfinite(num(r["spikes [-]"])) else ""])
    rep.table(["run", "seed", "mu", "tau_cr", "sigma_cr", "F_I^m [kN/m]", "y at peak [mm]", "drop [%]",
               "F_I^r [kN/m]", "F_b bonded plug [kN/m]", "plug detached at y [mm]", "tau alpha=0 [kPa]", "tau bonded plug [kPa]",
               "failed tensile", "failed shear", "spikes"], out)
    with open(os.path.join(out_dir, "study.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        for r in rows:
            w.writerow(r)
    return rows


def trends(rep, rows, out_dir):
    """Fig. 4.12: F_I^m against tau_cr, both series and mu, mean and spread over geometries."""
    rep("## F_I^m against tau_cr (Fig. 4.12)\n")
    g = defaultdict(list)  # (series, mu, tau) -> peaks over seeds
    gmax = defaultdict(list)
    for r in rows:
        for s in series_of(r):
            g[(s, num(r[MU]), num(r[TAU]))].append(num(r["peak_force [N/m]"]))
            gmax[(s, num(r[MU]), num(r[TAU]))].append(num(r["max_force [N/m]"]))
    taus = sorted({k[2] for k in g})
    mus = sorted({k[1] for k in g})
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    out = []
    for ax, s, title in zip(axes, ("sigma", "beta"), ("sigma_cr = 100 kPa", "beta = tau_cr / sigma_cr = 0.5")):
        for mu, c in zip(mus, ("tab:blue", "tab:red")):
            t = [x for x in taus if g.get((s, mu, x))]
            if not t:
                continue
            m = [np.mean(g[(s, mu, x)]) / 1e3 for x in t]
            lo = [np.min(g[(s, mu, x)]) / 1e3 for x in t]
            hi = [np.max(g[(s, mu, x)]) / 1e3 for x in t]
            ax.fill_between([x / 1e3 for x in t], lo, hi, color=c, alpha=0.2)
            ax.plot([x / 1e3 for x in t], m, "o-", color=c, label=f"mu = {mu}")
            for x in t:
                for v in g[(s, mu, x)]:
                    ax.plot(x / 1e3, v / 1e3, ".", color=c, ms=4)
                out.append([s, mu, kpa(x), len(g[(s, mu, x)]), f"{np.mean(g[(s, mu, x)]) / 1e3:.1f}",
                            f"{np.min(g[(s, mu, x)]) / 1e3:.1f}-{np.max(g[(s, mu, x)]) / 1e3:.1f}",
                            f"{np.mean(gmax[(s, mu, x)]) / 1e3:.1f}"])
        ax.set_title(title)
        ax.set_xlabel("tau_cr [kPa]")
        ax.grid(alpha=0.3)
        ax.legend()
    axes[0].set_ylabel("F_I^m [kN/m] (mean, range over geometries)")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "peak_vs_tau.png"), dpi=120)
    plt.close(fig)
    rep.table(["series", "mu", "tau_cr [kPa]", "geometries", "F_I^m mean [kN/m]", "range [kN/m]",
               "largest load incl. spikes, mean [kN/m]"], out)
    rep("![F_I^m against tau_cr](peak_vs_tau.png)\n")
    # The thesis's trend: rising, steeper below 50 kPa.
    for s in ("sigma", "beta"):
        for mu in mus:
            m = {x: np.mean(g[(s, mu, x)]) for x in taus if g.get((s, mu, x))}
            if len(m) < 4:
                continue
            rising = all(m[a] < m[b] for a, b in zip(taus, taus[1:]))
            low = (m[50e3] - m[10e3]) / 40e3
            high = (m[100e3] - m[50e3]) / 50e3
            rep.check(f"{s} series, mu {mu}: F_I^m rises with tau_cr", rising,
                      ", ".join(f"{kpa(x)}: {m[x] / 1e3:.1f}" for x in taus) + " kN/m")
            rep.check(f"{s} series, mu {mu}: steeper below 50 kPa than above", low > high,
                      f"{low:.3f} against {high:.3f} (kN/m)/kPa")
    # The geometries: Fig. 4.11's two ridges differ by about 50% in F_I^m.
    spread = [max(v) / min(v) - 1 for v in g.values() if len(v) > 1 and min(v) > 0]
    if spread:
        rep.check("geometries: F_I^m differs between keels by tens of percent (thesis Fig. 4.11: ~50%)",
                  0.2 <= np.mean(spread) <= 1.0,
                  f"largest over smallest - 1 at a strength: mean {100 * np.mean(spread):.0f}%, "
                  f"{100 * min(spread):.0f}-{100 * max(spread):.0f}%")
    # Friction: up to 28% at the weakest bonds, negligible at the strongest.
    if len(mus) == 2:
        for s in ("sigma", "beta"):
            for x in (taus[0], taus[-1]):
                a, b = g.get((s, mus[0], x)), g.get((s, mus[1], x))
                if a and b:
                    inc = np.mean(b) / np.mean(a) - 1
                    want = "up to +28%" if x == taus[0] else "negligible"
                    rep.check(f"{s} series, tau_cr {kpa(x)} kPa: F_I^m from mu {mus[0]} to {mus[1]} "
                              f"(thesis: {want})", inc > 0.05 if x == taus[0] else abs(inc) < 0.1, pct(inc))
    return g


def modes(rep, rows):
    rep("## Failure modes\n")
    rep("Bond points failed by the end of the stroke, tensile against shear (docs/output.md), mean over "
        "geometries and both mu. The thesis: strong bonds fail mainly in tension.\n")
    m = defaultdict(lambda: [0, 0, 0])
    for r in rows:
        for s in series_of(r):
            k = (s, num(r[TAU]))
            m[k][0] += num(r["failed_tensile [-]"])
            m[k][1] += num(r["failed_shear [-]"])
            m[k][2] += 1
    out = []
    for (s, tau), (t, sh, n) in sorted(m.items()):
        out.append([s, kpa(tau), f"{t / n:.0f}", f"{sh / n:.0f}", f"{100 * t / max(t + sh, 1):.0f}%"])
    rep.table(["series", "tau_cr [kPa]", "tensile", "shear", "tensile share"], out)
    for s in ("sigma", "beta"):
        ks = sorted(k for k in m if k[0] == s)
        if len(ks) >= 2:
            lo, hi = ks[0], ks[-1]
            share = lambda k: m[k][0] / max(m[k][0] + m[k][1], 1)  # noqa: E731
            rep.check(f"{s} series: the tensile share grows with the bond strength", share(hi) > share(lo),
                      f"{100 * share(lo):.0f}% at {kpa(lo[1])} kPa, {100 * share(hi):.0f}% at {kpa(hi[1])} kPa")


def plug(rep, rows, out_dir):
    """The Publication IV relation: F_I^m against the plug's buoyant load."""
    rep("## The plug's buoyant load (Publication IV)\n")
    pool = [r for r in rows if num(r[TAU]) <= 50e3 + 1 and math.isfinite(num(r["bonded_plug_load [N/m]"]))]
    if len(pool) < 3:
        rep("Too few runs.\n")
        return
    x = np.array([num(r["bonded_plug_load [N/m]"]) for r in pool])
    y = np.array([num(r["peak_force [N/m]"]) for r in pool])
    a, b, rr = fit(x, y)
    # Within a strength (same tau_cr, sigma_cr, mu): the geometries'
    # deviations from their mean, the relation the thesis draws.
    grp = defaultdict(list)
    for r, xi, yi in zip(pool, x, y):
        grp[(num(r[TAU]), num(r[SIG]), num(r[MU]))].append((xi, yi))
    dx, dy = [], []
    for v in grp.values():
        if len(v) < 2:
            continue
        mx, my = np.mean([p[0] for p in v]), np.mean([p[1] for p in v])
        dx += [p[0] - mx for p in v]
        dy += [p[1] - my for p in v]
    a2, b2, r2 = fit(dx, dy) if len(dx) > 2 else (float("nan"),) * 3
    attached = sum(1 for r in pool if num(r["bonded_plug_attached [-]"]) > 0.5)
    rep(f"Runs with tau_cr <= 50 kPa: {len(pool)}; the bonded plug (the rubble joined to the indentor "
        f"section by unbroken bonds at the drop's end) is still joined to the fixed structure in "
        f"{attached} of them.\n")
    rep(f"- pooled: F_I^m = {a / 1e3:.1f} kN/m + {b:.2f} F_b, r = {rr:.2f}")
    rep(f"- within each strength (deviations from the geometries' mean): slope {b2:.2f}, r = {r2:.2f} "
        f"({len(dx)} runs in {len([v for v in grp.values() if len(v) > 1])} groups)\n")
    rep.check("F_I^m grows with the plug's buoyant load across geometries (within a strength)",
              math.isfinite(r2) and r2 > 0.5, f"r = {r2:.2f}, slope {b2:.2f}")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for r, xi, yi in zip(pool, x, y):
        axes[0].plot(xi / 1e3, yi / 1e3, "o", color=plt.cm.viridis(num(r[TAU]) / 50e3), ms=5)
    xx = np.linspace(x.min(), x.max(), 10)
    axes[0].plot(xx / 1e3, (a + b * xx) / 1e3, "k--", label=f"fit, r = {rr:.2f}")
    axes[0].set_xlabel("F_b of the bonded plug [kN/m]")
    axes[0].set_ylabel("F_I^m [kN/m]")
    axes[0].set_title("pooled, tau_cr <= 50 kPa (colour: tau_cr)")
    axes[0].legend()
    axes[1].plot(np.array(dx) / 1e3, np.array(dy) / 1e3, "o")
    if len(dx) > 2:
        xx = np.linspace(min(dx), max(dx), 10)
        axes[1].plot(xx / 1e3, (a2 + b2 * xx) / 1e3, "k--", label=f"fit, r = {r2:.2f}")
        axes[1].legend()
    axes[1].set_xlabel("F_b - its mean over geometries [kN/m]")
    axes[1].set_ylabel("F_I^m - its mean over geometries [kN/m]")
    axes[1].set_title("within each strength")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "plug_buoyancy.png"), dpi=120)
    plt.close(fig)
    rep("![plug buoyancy](plug_buoyancy.png)\n")
    # The alpha = 0 assumption against the displaced plug.
    over = [num(r["tau_alpha0 [Pa]"]) / num(r["tau_bonded [Pa]"]) - 1 for r in rows
            if num(r["tau_bonded [Pa]"]) > 0]
    rep(f"tau from the alpha = 0 plug against tau from the bonded plug: {100 * np.mean(over):+.1f}% on "
        f"average, {100 * np.min(over):+.1f}% to {100 * np.max(over):+.1f}% over {len(over)} runs; the "
        f"plug's buoyant load is {100 * np.mean(x / y):.0f}% of F_I^m on average (tau_cr <= 50 kPa).\n")
    rep.check("alpha = 0 overestimates tau (thesis: drastically)", np.mean(over) > 0.2,
              f"{100 * np.mean(over):+.1f}% on average")


def records(rep, runs, rows, out_dir):
    """Fig. 4.10 and the plug's dissolution: records per geometry."""
    d = os.path.join(runs, "punch2d_full")
    pick = [r for r in rows if abs(num(r[TAU]) - 50e3) < 1 and abs(num(r[SIG]) - 100e3) < 1 and abs(num(r[MU]) - 0.3) < 1e-9]
    if not pick:
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    fig2, ax2 = plt.subplots(figsize=(6, 4.2))
    out = []
    for r in sorted(pick, key=lambda r: num(r[SEED])):
        h = test_record(os.path.join(d, r["run"]))
        y, f = h["y_I [m]"], h["F_I [N/m]"]
        lab = f"seed {int(num(r[SEED]))}"
        axes[0].plot(y * 1e3, f / 1e3, lw=0.8, label=lab)
        axes[1].plot(y * 1e3, f / 1e3, lw=0.8, label=lab)
        if "A_bonded [m^2/m]" in h:
            ab = h["A_bonded [m^2/m]"]
            ax2.plot(y * 1e3, ab, lw=0.8, label=lab)
            # The post-peak load against the plug still bonded to the indentor.
            after = y > num(r["peak_y [m]"]) * 3
            if after.sum() > 10:
                c = float(np.corrcoef(f[after], ab[after])[0, 1])
                out.append([lab, f"{ab[after][0]:.2f}", f"{ab[-1]:.2f}", f"{c:.2f}"])
    axes[0].set_xlim(0, 1)
    axes[0].set_title("the peak (first millimetre)")
    axes[1].set_title("the whole stroke")
    for ax in axes:
        ax.set_xlabel("y_I [mm]")
        ax.set_ylabel("F_I [kN/m]")
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle("tau_cr 50 kPa, sigma_cr 100 kPa, mu 0.3")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "records.png"), dpi=120)
    plt.close(fig)
    ax2.set_xlabel("y_I [mm]")
    ax2.set_ylabel("A_bonded [m^2/m]")
    ax2.set_xscale("symlog", linthresh=0.1)
    ax2.grid(alpha=0.3)
    ax2.legend()
    fig2.tight_layout()
    fig2.savefig(os.path.join(out_dir, "dissolution.png"), dpi=120)
    plt.close(fig2)
    rep("## Records and the plug's dissolution (Fig. 4.10)\n")
    rep("![records](records.png)\n")
    rep("The area joined to the indentor section by unbroken bonds (A_bonded) against y_I, and its "
        "correlation with F_I after the peak (from three times the peak's displacement on):\n")
    rep.table(["geometry", "A_bonded after the peak [m^2/m]", "at the end [m^2/m]", "corr(F_I, A_bonded)"], out)
    rep("![dissolution](dissolution.png)\n")


def spikes(rep, rows, out_dir):
    rep("## Spikes after the failure\n")
    if not rows or not math.isfinite(num(rows[0].get("spikes [-]", "nan"))):
        rep("Not analysed (an analysis older than the spike count).\n")
        return
    n = [num(r["spikes [-]"]) for r in rows]
    rel = [num(r["spike_max_force [N/m]"]) / num(r["peak_force [N/m]"]) for r in rows if num(r["spikes [-]"]) > 0]
    above = sum(1 for r in rows if num(r["max_force [N/m]"]) > num(r["peak_force [N/m]"]) * 1.0000001)
    rep(f"Load spikes more than 20% of F_I^m above the post-peak line after the drop: {np.mean(n):.1f} per run "
        f"on average ({int(min(n))}-{int(max(n))}); the largest reaches {100 * max(rel or [0]):.0f}% of F_I^m "
        f"(median {100 * (np.median(rel) if rel else 0):.0f}%); in {above} of {len(rows)} runs a spike exceeds "
        f"F_I^m. The figure sets F_I^m beside the largest load of the record (spikes included) against "
        f"tau_cr: a conclusion drawn from the largest load instead of the failure peak would differ where "
        f"the two curves part.\n")
    fig, ax = plt.subplots(figsize=(6, 4.2))
    g = defaultdict(lambda: ([], []))
    for r in rows:
        if "sigma" in series_of(r):
            g[num(r[TAU])][0].append(num(r["peak_force [N/m]"]))
            g[num(r[TAU])][1].append(num(r["max_force [N/m]"]))
    t = sorted(g)
    ax.plot([x / 1e3 for x in t], [np.mean(g[x][0]) / 1e3 for x in t], "o-", label="F_I^m (failure peak)")
    ax.plot([x / 1e3 for x in t], [np.mean(g[x][1]) / 1e3 for x in t], "s--", label="largest load (spikes included)")
    ax.set_xlabel("tau_cr [kPa] (sigma_cr 100 kPa)")
    ax.set_ylabel("mean over geometries and mu [kN/m]")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "spikes.png"), dpi=120)
    plt.close(fig)
    rep("![spikes](spikes.png)\n")


def quasi_static(rep, runs, out_dir):
    d = os.path.join(runs, "punch2d_full_qs")
    if not os.path.exists(os.path.join(d, "sweep.csv")):
        rep("## Quasi-static checks\n\nNot run.\n")
        return
    rows = ok_rows(read_sweep(d))
    rep("## Quasi-static checks\n")
    out = []
    acc = defaultdict(dict)
    speed = defaultdict(dict)
    for r in rows:
        ramp = num(r.get("indentor.ramp", "nan"))
        vel = r.get("boundaries.indentor.velocity", "")
        seed = int(num(r[SEED]))
        a = analysis(os.path.join(d, r["run"]))
        speed_of = lambda s: abs(float(s.strip('"[] ').split()[-1].rstrip("]")))  # noqa: E731
        stroke = num(r.get("indentor.stroke", "nan"))
        if math.isfinite(ramp):
            # Every run's peak is a point of (a); the full-stroke runs at a
            # lower v_I are (b) as well.
            v = speed_of(vel) if vel else 0.05
            # The indentor's speed at the peak: in the ramp, v t / ramp.
            tp = math.sqrt(2 * a["peak_y [m]"] * ramp / v)
            vp = v * min(tp / ramp, 1.0)
            acc[seed][v / ramp] = (a["peak_force [N/m]"], vp)
            out.append([seed, f"{v / ramp:.3f}", f"{a['peak_force [N/m]'] / 1e3:.1f}",
                        f"{a['peak_y [m]'] * 1e3:.3f}", f"{vp * 1e3:.2f}"])
        if vel and not math.isfinite(stroke):
            v = speed_of(vel)
            speed[seed][v] = (a["peak_force [N/m]"], a["residual_force [N/m]"], a["post_peak_slope [N/m^2]"])
    rep("(a) The peak against the indentor's acceleration v_I / ramp (v_I 0.05 m/s; 0.0125 m/s at "
        "0.00625 m/s^2):\n")
    rep.table(["seed", "v_I / ramp [m/s^2]", "F_I^m [kN/m]", "y at peak [mm]", "indentor speed at peak [mm/s]"], out)
    for seed, m in acc.items():
        if 0.025 in m and len(m) >= 3:
            ks = sorted(m)
            slow = ks[0]
            d_ship = m[0.025][0] / m[slow][0] - 1
            last = m[ks[1]][0] / m[ks[0]][0] - 1  # the two slowest
            rep.check(f"quasi-static peak, seed {seed}: the study's acceleration (0.025 m/s^2): F_I^m within 10% of the "
                      f"slowest ({slow:g} m/s^2)", abs(d_ship) < 0.1,
                      f"{100 * d_ship:+.1f}%; the two slowest ({ks[1]:g}, {ks[0]:g} m/s^2) differ by "
                      f"{100 * last:+.1f}%")
    rep("(b) The post-peak and residual loads against v_I (the study's 2 s ramp; 0.05 m/s is the study's run at "
        "sigma_cr 100 kPa, tau_cr 50 kPa, mu 0.3):\n")
    study_dir = os.path.join(runs, "punch2d_full")
    if os.path.exists(os.path.join(study_dir, "sweep.csv")):
        for r in ok_rows(read_sweep(study_dir)):
            if abs(num(r[TAU]) - 50e3) < 1 and abs(num(r[SIG]) - 100e3) < 1 and abs(num(r[MU]) - 0.3) < 1e-9:
                s = int(num(r[SEED]))
                if s in speed:
                    a = analysis(os.path.join(study_dir, r["run"]))
                    speed[s][0.05] = (a["peak_force [N/m]"], a["residual_force [N/m]"], a["post_peak_slope [N/m^2]"])
    out = []
    for seed, m in sorted(speed.items()):
        for v in sorted(m):
            out.append([seed, v, f"{m[v][0] / 1e3:.1f}", f"{m[v][1] / 1e3:.2f}", f"{m[v][2] / 1e3:.1f}"])
        if 0.05 in m and 0.01 in m:
            dr = m[0.05][1] / m[0.01][1] - 1
            rep.check(f"quasi-static residual, seed {seed}: F_I^r at 0.05 m/s within 20% of 0.01 m/s",
                      abs(dr) < 0.2, pct(dr))
    rep.table(["seed", "v_I [m/s]", "F_I^m [kN/m]", "F_I^r [kN/m]", "post-peak slope [kN/m per m]"], out)


def read_vtu(path):
    """Points (x, y) and triangles of a VTU frame, with its point arrays."""
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
    rd = vtk.vtkXMLUnstructuredGridReader()
    rd.SetFileName(path)
    rd.Update()
    g = rd.GetOutput()
    pts = vtk_to_numpy(g.GetPoints().GetData())[:, :2]
    conn = vtk_to_numpy(g.GetCells().GetConnectivityArray()).reshape(-1, 3)
    return pts, conn


def snapshots(rep, runs, rows, out_dir):
    """Fig. 4.11: the vertical displacement at y_I = 5 mm over y_I, two geometries."""
    d = os.path.join(runs, "punch2d_full")
    pick = [r for r in rows if abs(num(r[TAU]) - 50e3) < 1 and abs(num(r[SIG]) - 100e3) < 1 and abs(num(r[MU]) - 0.3) < 1e-9]
    if len(pick) < 2:
        return
    pick.sort(key=lambda r: num(r["peak_force [N/m]"]))
    two = [pick[-1], pick[0]]
    try:
        import vtk  # noqa: F401
    except ImportError:
        rep("The deformation snapshots need python3-vtk9.\n")
        return
    fig, axes = plt.subplots(2, 1, figsize=(10, 5.2))
    for ax, r in zip(axes, two):
        run = os.path.join(d, r["run"])
        series = ET.parse(os.path.join(run, "rubble.pvd")).getroot().find("Collection")
        frames = [(float(e.get("timestep")), e.get("file")) for e in series]
        h = test_record(run)
        # The frame nearest y_I = 5 mm, and the first (the initial state).
        t5 = float(np.interp(0.005, h["y_I [m]"], h["t [s]"]))
        t0, f0 = frames[0]
        tn, fn = min(frames, key=lambda e: abs(e[0] - t5))
        p0, tri = read_vtu(os.path.join(run, f0))
        p1, _ = read_vtu(os.path.join(run, fn))
        yI = float(np.interp(tn, h["t [s]"], h["y_I [m]"]))
        R = -(p1[:, 1] - p0[:, 1]) / max(yI, 1e-12)
        tc = ax.tripcolor(p1[:, 0], p1[:, 1], tri, R, shading="gouraud", cmap="viridis", vmin=0, vmax=1)
        ax.set_aspect("equal")
        ax.set_title(f"seed {int(num(r[SEED]))}: F_I^m {num(r['peak_force [N/m]']) / 1e3:.1f} kN/m, "
                     f"F_b of the bonded plug {num(r['bonded_plug_load [N/m]']) / 1e3:.1f} kN/m; "
                     f"y_I = {yI * 1e3:.1f} mm", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.colorbar(tc, ax=axes, label="downward displacement / y_I [-]", shrink=0.8)
    fig.savefig(os.path.join(out_dir, "snapshots.png"), dpi=120)
    plt.close(fig)
    rep("## Deformation at y_I = 5 mm (Fig. 4.11)\n")
    rep("The geometries with the highest and the lowest F_I^m at tau_cr 50 kPa, sigma_cr 100 kPa, mu 0.3; the "
        "colour is each node's downward displacement over the indentor's (R of Fig. 4.4): 1 moves with the "
        "indentor.\n")
    rep("![snapshots](snapshots.png)\n")


def main(runs, out_dir):
    rep = Report()
    rep("# The full-scale 2D study (Publication IV, thesis section 4.3)\n")
    rep("Generated by validation/punch2d_full/analyse.py from the runs of run.sh; every number below is "
        "from those runs. The point-by-point comparison with thesis section 4.3 and conclusions 4-7, "
        "with the reasons where the runs differ: [discussion.md](discussion.md).\n")
    mesh_check(rep, runs, out_dir)
    rows = study(rep, runs, out_dir)
    if rows:
        trends(rep, rows, out_dir)
        modes(rep, rows)
        plug(rep, rows, out_dir)
        records(rep, runs, rows, out_dir)
        spikes(rep, rows, out_dir)
        snapshots(rep, runs, rows, out_dir)
    quasi_static(rep, runs, out_dir)
    rep("## Checks\n")
    rep.table(["check", "result", "detail"],
              [[n, "agrees" if p else "differs", d] for n, p, d in rep.checks])
    with open(os.path.join(out_dir, "summary.md"), "w") as f:
        f.write("\n".join(rep.lines) + "\n")
    print(f"wrote {os.path.join(out_dir, 'summary.md')}: {sum(p for _, p, _ in rep.checks)} of "
          f"{len(rep.checks)} checks agree")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
