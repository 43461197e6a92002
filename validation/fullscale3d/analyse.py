#!/usr/bin/env python3
"""Analysis of the full-scale punch-through study (run by run.sh).

usage: analyse.py RUBBLE FRICTION_SWEEP_DIR POOLS_SWEEP_DIR OUT_DIR WALL_SECONDS

The friction sweep's complete runs (contact.friction 0.1, 0.2, 0.3 in the
12.4 m pool) and the pools sweep's (the 9.2 m and 7.2 m pools at friction
0.3; the 12.4 m pool at 0.3 is the friction sweep's run) are analysed by
`rubble analyze`; OUT_DIR/summary.md gets their table and the findings of
thesis section 4.2.2 checked against the numbers, with the plots
fi_friction.png (F_I against y_I), alpha_friction.png (alpha_t against
y_I), tau_porosity.png (tau against the settled porosity) and
fi_pools.png (F_I against y_I by pool size). POOLS_SWEEP_DIR may be
missing (not run yet).
"""
import json
import os
import subprocess
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from study import columns, first_reach, save_plot, sweep_runs  # noqa: E402


def run_facts(rubble, path):
    """The analysis of one run with the scene values the study compares."""
    subprocess.run([rubble, "analyze", path], check=True, stdout=subprocess.DEVNULL)
    a = json.load(open(os.path.join(path, "analysis.json")))
    with open(os.path.join(path, "scene.toml"), "rb") as f:
        sc = tomllib.load(f)
    walls = [p for n, p in sc["planes"].items() if n in ("west", "east")]
    width = abs(walls[0]["point"][0] - walls[1]["point"][0]) if len(walls) == 2 else float("nan")
    rec = columns(os.path.join(path, "records.csv"))
    return dict(path=path, a=a, friction=sc["contact"]["friction"], pool=width, rec=rec)


# Thesis Fig. 4.8: alpha_t grows quickly and settles near 40 degrees. Agrees
# when its mean over the second half of the stroke is within 5 degrees of
# 40 (the thesis's "near", read off a figure) and it has come within 10% of
# that mean in the first quarter of the stroke ("quickly").
THESIS_CONE_ANGLE = 40.0
CONE_ANGLE_TOLERANCE = 5.0
QUICK_FRACTION = 0.25


def quick_growth(rec, mean):
    """The fraction of the stroke at which alpha_t first reaches 90% of
    mean, or None."""
    y, al = rec.get("y_I [m]"), rec.get("alpha_t [deg]")
    if not y or not al or not mean == mean or y[-1] <= 0:
        return None
    at = first_reach(y, al, 0.9 * mean)
    return None if at is None else at / y[-1]


def val(a, key):
    """An analysis value, nan where it is missing or null (NaN in JSON)."""
    v = a.get(key)
    return float("nan") if v is None else v


def ratio(x, y):
    return x / y if y else float("nan")


def plot(runs, key, label, ylabel, png, out_dir):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    drawn = False
    for r in runs:
        rec = r["rec"]
        if key not in rec:
            continue
        ax.plot(rec["y_I [m]"], rec[key], label=label(r))
        drawn = True
    if drawn:
        save_plot(fig, ax, "indentor displacement y_I [m]", ylabel, os.path.join(out_dir, png))
    plt.close(fig)


def main(rubble, friction_dir, pools_dir, out_dir, wall):
    fr = sorted((run_facts(rubble, r["path"]) for r in sweep_runs(friction_dir)),
                key=lambda r: r["friction"])
    pools = []
    if os.path.exists(os.path.join(pools_dir, "sweep.csv")):
        pools = [run_facts(rubble, r["path"]) for r in sweep_runs(pools_dir)]
    big = [r for r in fr if abs(r["friction"] - 0.3) < 1e-12]
    pools = sorted(big + pools, key=lambda r: -r["pool"])
    lines = ["# Full-scale punch-through (thesis section 4.2.2): the last result", ""]
    lines.append("Rerun: `validation/fullscale3d/run.sh` (scenes/fullscale3d_sweep.toml and "
                 "scenes/fullscale3d_pools_sweep.toml; the sweeps' wall time this time: %.1f h). "
                 "Scenes and assumed values: the section The full-scale pool of docs/scenes.md. "
                 "tau_surface is F_I^m over the cylindrical failure surface (h pi D, buoyancy "
                 "not removed, as Publication I); tau_eq_2_1 is Eq. 2.1 with the displaced "
                 "rubble's buoyant load removed." % (wall / 3600.0))
    lines.append("")
    head = ("| run | pool [m] | friction | porosity | F_I^m [N] | buoyant load / F_I^m | "
            "tau_surface [Pa] | tau_eq_2_1 [Pa] | alpha_t, second half [deg] | alpha_t at the end [deg] |")
    lines += [head, "|---|---|---|---|---|---|---|---|---|---|"]
    for r in fr + [p for p in pools if p not in fr]:
        a = r["a"]
        lines.append("| %s | %.3g | %.2g | %.3g | %.4g | %.3g | %.4g | %.4g | %.3g | %.3g |" % (
            os.path.join(*r["path"].split(os.sep)[-2:]), r["pool"], r["friction"],
            val(a, "porosity_initial [-]"), val(a, "level_force [N]"),
            val(a, "buoyant_fraction [-]"), val(a, "tau_surface [Pa]"),
            val(a, "tau_eq_2_1 [Pa]"), val(a, "cone_angle_mean [deg]"),
            val(a, "cone_angle_end [deg]")))
    lines.append("")
    lines.append("## The thesis's findings against these runs")
    lines.append("")
    if len(fr) >= 2:
        lo, hi = fr[0]["a"], fr[-1]["a"]
        g1 = 100 * (ratio(val(hi, "tau_surface [Pa]"), val(lo, "tau_surface [Pa]")) - 1)
        g2 = 100 * (ratio(val(hi, "tau_eq_2_1 [Pa]"), val(lo, "tau_eq_2_1 [Pa]")) - 1)
        lines.append("- tau grows by about 20%% as mu goes from 0.1 to 0.3: here from mu = %.2g to "
                     "%.2g by %.3g%% (over the failure surface) and %.3g%% (Eq. 2.1, buoyancy "
                     "removed): %s." % (fr[0]["friction"], fr[-1]["friction"], g1, g2,
                                        "agrees" if 10 <= g1 <= 30 else "differs"))
        por = [val(r["a"], "porosity_initial [-]") for r in fr]
        tau = [val(r["a"], "tau_surface [Pa]") for r in fr]
        inverse = all((p2 - p1) * (t2 - t1) < 0 for p1, p2, t1, t2 in
                      zip(por, por[1:], tau, tau[1:]))
        lines.append("- Porosity and tau are inversely related: porosity %s against tau %s Pa "
                     "(by friction): %s." % (
                         ", ".join("%.3g" % p for p in por), ", ".join("%.4g" % t for t in tau),
                         "inversely related" if inverse else "not inversely related over these runs"))
    else:
        lines.append("- tau and porosity against friction: fewer than two complete runs.")
    for r in fr:
        a = r["a"]
        alpha, end = val(a, "cone_angle_mean [deg]"), val(a, "cone_angle_end [deg]")
        quick = quick_growth(r["rec"], alpha)
        share = val(a, "buoyant_fraction [-]")
        lines.append("- mu = %.2g: alpha_t %.3g deg over the second half of the stroke, %.3g deg "
                     "at the end, and it first reaches 90%% of the second half's mean at %s of "
                     "the stroke (the thesis: quick growth, then near 40 deg): %s. The displaced "
                     "rubble's buoyancy carries %.3g%% of F_I^m (the thesis: most of it): %s." % (
                         r["friction"], alpha, end,
                         "-" if quick is None else "%.2g" % quick,
                         "not computed" if alpha != alpha else "agrees"
                         if abs(alpha - THESIS_CONE_ANGLE) <= CONE_ANGLE_TOLERANCE
                         and quick is not None and quick <= QUICK_FRACTION else "differs",
                         100 * share, "not computed" if share != share else
                         "agrees" if share > 0.5 else "differs"))
    if len(pools) > 1:
        lines.append("- Pool size (friction 0.3): F_I^m %s N in the %s m pools." % (
            ", ".join("%.4g" % val(p["a"], "level_force [N]") for p in pools),
            ", ".join("%.3g" % p["pool"] for p in pools)))
    with open(os.path.join(out_dir, "summary.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    plot(fr, "F_I [N]", lambda r: "mu = %.2g" % r["friction"], "indentor load F_I [N]",
         "fi_friction.png", out_dir)
    plot(fr, "alpha_t [deg]", lambda r: "mu = %.2g" % r["friction"], "cone angle alpha_t [deg]",
         "alpha_friction.png", out_dir)
    plot(pools, "F_I [N]", lambda r: "pool %.3g m" % r["pool"], "indentor load F_I [N]",
         "fi_pools.png", out_dir)
    if fr:
        fig, ax = plt.subplots(figsize=(5, 4))
        ax.plot([val(r["a"], "porosity_initial [-]") for r in fr],
                [val(r["a"], "tau_surface [Pa]") for r in fr], "o-", label="over the surface")
        ax.plot([val(r["a"], "porosity_initial [-]") for r in fr],
                [val(r["a"], "tau_eq_2_1 [Pa]") for r in fr], "s--", label="Eq. 2.1")
        save_plot(fig, ax, "settled porosity [-]", "shear strength tau [Pa]",
                  os.path.join(out_dir, "tau_porosity.png"))
        plt.close(fig)
    print("wrote", os.path.join(out_dir, "summary.md"))


if __name__ == "__main__":
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], float(sys.argv[5]))
