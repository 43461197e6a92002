#!/usr/bin/env python3
"""Analysis of the laboratory punch-through study (run by run.sh).

usage: analyse.py RUBBLE SWEEP_DIR OUT_DIR WALL_SECONDS

Groups the sweep's complete runs by basin (the swept scene.base), finds the
open-water (blocks.rubble.count = [0, 0, 0]) and block ([1, 1, 1])
reference runs, runs `rubble analyze` on each basin's runs against the
open-water run with their mean records (OUT_DIR/mean_<basin>.csv), and
writes OUT_DIR/summary.md with the thesis's findings (section 4.2.1)
checked against the numbers, and the plots fr_mean.png, fx_mean.png,
vdown_mean.png.
"""
import json
import os
import statistics
import subprocess
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from study import columns, fmt, mean_std, read_csv, save_plot  # noqa: E402


# The layer presses the instrumented wall at the start when F_x0 is at least
# 1% of the stroke's largest F_x (analysis/punch3d.h, wall_pressed_fraction):
# a smaller F_x0 is a block touching the wall, and a rise from it would be
# thousands of per cent. analysis.json holds `wall_pressed` from builds that
# write it; the rule is applied here for the earlier ones.
WALL_PRESSED_FRACTION = 0.01


def pressed(x):
    if "wall_pressed" in x:
        return bool(x["wall_pressed"])
    f0, fmax = x.get("wall_initial [N]"), x.get("wall_max [N]")
    return f0 is not None and fmax is not None and f0 > 0 and f0 >= WALL_PRESSED_FRACTION * fmax


def main(rubble, sweep_dir, out_dir, wall):
    head, rows = read_csv(os.path.join(sweep_dir, "sweep.csv"))
    col = {h: i for i, h in enumerate(head)}
    basins, open_water, block = {}, None, None
    for r in rows:
        if r[col["status"]] != "complete":
            continue
        run = os.path.join(sweep_dir, r[col["run"]])
        count = r[col["blocks.rubble.count"]].replace(" ", "") if "blocks.rubble.count" in col else ""
        if count == "[0,0,0]":
            open_water = run
        elif count == "[1,1,1]":
            block = run
        else:
            basins.setdefault(r[col["scene.base"]], []).append(run)
    lines = ["# Laboratory punch-through (thesis section 4.2.1): the last result", ""]
    lines.append("Rerun: `validation/lab3d/run.sh` (scenes/lab3d_sweep.toml; the sweep's "
                 "wall time this time: %.1f h). Scenes and assumed values: the section "
                 "The laboratory basin: assumed values of docs/scenes.md. Each figure is the mean over the "
                 "seeds +- their standard deviation." % (wall / 3600.0))
    lines.append("")
    if open_water is None:
        lines.append("No complete open-water run: F_R is taken as F_I.")
    else:
        f = columns(os.path.join(open_water, "history.csv"))
        test = [i for i, p in enumerate(f["phase [-]"]) if p > 0.5]
        peak = max(abs(f["F_I [N]"][i]) for i in test)
        lines.append("Open water (%s): the largest |F_I| over the stroke is %.3g N: the model "
                     "has no flow and a prescribed platen carries no buoyancy, so F_R = F_I."
                     % (os.path.basename(open_water), peak))
    if block is not None:
        f = columns(os.path.join(block, "history.csv"))
        test = [i for i, p in enumerate(f["phase [-]"]) if p > 0.5]
        late = [f["F_I [N]"][i] for i in test[int(0.7 * len(test)):]]
        with open(os.path.join(block, "scene.toml"), "rb") as sf:
            sc = tomllib.load(sf)
        b = sc["blocks"]["rubble"]
        rho = sc["materials"][b["material"]]["density"]
        rho_w = sc["environment"]["water_density"]
        expected = (rho_w - rho) * sc["environment"]["gravity"] * b["size"][0] * b["size"][1] * b["size"][2]
        lines.append("Block (%s): over the last 30%% of the stroke F_I = %.4g N against the "
                     "block's excess buoyancy (rho_w - rho) g V = %.4g N (%.2g%%)."
                     % (os.path.basename(block), statistics.fmean(late), expected,
                        100 * (statistics.fmean(late) / expected - 1)))
    lines.append("")
    table = ["| basin | runs | F_R^m [N] | its depth below the water [m] | F_x0 [N] | "
             "F_x rise at the peak [%] | largest F_x rise [%] | V_down(2 mm/s) peak at depth [m] | "
             "F_R at the end / F_R^m | porosity |", "|---|---|---|---|---|---|---|---|---|---|"]
    means = {}
    for base, runs in sorted(basins.items()):
        name = os.path.splitext(base)[0]
        cmd = [rubble, "analyze"] + runs + ["--mean", os.path.join(out_dir, "mean_%s.csv" % name)]
        if open_water:
            cmd += ["--reference", open_water]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        a = [json.load(open(os.path.join(r, "analysis.json"))) for r in runs]
        s = [json.load(open(os.path.join(r, "summary.json"))) for r in runs]
        depth0 = [x["indentor"]["initial_depth [m]"] for x in s]
        key = "rubble_peak_force [N]" if open_water else "peak_force [N]"
        ykey = "rubble_peak_y [m]" if open_water else "peak_y [m]"
        peak = mean_std([x[key] for x in a])
        depth = mean_std([x[ykey] + d for x, d in zip(a, depth0)])
        fx0 = mean_std([x.get("wall_initial [N]") for x in a])
        rise = mean_std([x.get("wall_rise_at_peak [-]") if pressed(x) else None for x in a])
        rmax = mean_std([x.get("wall_rise_max [-]") if pressed(x) else None for x in a])
        vpk = mean_std([min(x["moving_volumes"], key=lambda v: v["threshold [m/s]"])["peak_y [m]"] + d
                        for x, d in zip(a, depth0)])
        ends = []
        for r in runs:
            rec = columns(os.path.join(r, "records.csv"))
            fr = rec["F_R [N]"]
            tail = fr[int(0.95 * len(fr)):]
            ends.append(statistics.fmean(tail))
        ratio = mean_std([e / x[key] for e, x in zip(ends, a)])
        por = mean_std([x.get("porosity_initial [-]") for x in a])
        means[name] = dict(peak=peak, depth=depth, rise=rise, rmax=rmax, vpk=vpk, ratio=ratio)
        table.append("| %s | %d | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            name, len(runs), fmt(*peak), fmt(*depth), fmt(*fx0), fmt(*rise, scale=100),
            fmt(*rmax, scale=100), fmt(*vpk), fmt(*ratio), fmt(*por)))
    lines += table
    lines.append("")
    lines.append("## The thesis's findings against these runs")
    lines.append("")

    def get(n, k):
        return means[n][k][0] if n in means else float("nan")

    lines.append("- F_R rises at the laboratory's rate and peaks at about the same displacement: "
                 "the laboratory records are not available here; the peaks' depths are in the "
                 "table.")
    lines.append("- w_b has a negligible effect on F_R: F_R^m %.3g N (1.5 m) and %.3g N (2.3 m) "
                 "uncovered, %.3g N and %.3g N covered." % (
                     get("lab3d", "peak"), get("lab3d_wide", "peak"),
                     get("lab3d_covered", "peak"), get("lab3d_wide_covered", "peak")))
    lines.append("- F_x rises on average by 63%% (w_b 1.5 m) and 51%% (2.3 m) during the stroke: "
                 "here its largest rise is %.3g%% and %.3g%% uncovered, %.3g%% and %.3g%% covered." % (
                     100 * get("lab3d", "rmax"), 100 * get("lab3d_wide", "rmax"),
                     100 * get("lab3d_covered", "rmax"), 100 * get("lab3d_wide_covered", "rmax")))
    lines.append("- The downward-moving volume peaks later in the covered basin: at %.3g m "
                 "(covered) against %.3g m (uncovered) below the water, w_b 1.5 m." % (
                     get("lab3d_covered", "vpk"), get("lab3d", "vpk")))
    lines.append("- F_R falls towards the end of the stroke: F_R over the last 5%% of the "
                 "stroke over F_R^m is %.3g (uncovered) and %.3g (covered), w_b 1.5 m." % (
                     get("lab3d", "ratio"), get("lab3d_covered", "ratio")))
    lines.append("- Eq. 4.1 with c = 0: taking the confinement from F_x0 instead of F_x at the "
                 "peak overstates tan(phi) by the rise at the peak: %.3g%% (w_b 1.5 m, "
                 "uncovered)." % (100 * get("lab3d", "rise")))
    with open(os.path.join(out_dir, "summary.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    # Plots of the mean records.
    for q, unit, png, label in [("F_R", "[N]", "fr_mean.png", "rubble load F_R [N]"),
                                ("F_x", "[N]", "fx_mean.png", "wall force F_x [N]"),
                                ("V_down_0.002", "[m^3]", "vdown_mean.png",
                                 "volume moving down faster than 2 mm/s [m^3]")]:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        drawn = False
        for base in sorted(basins):
            name = os.path.splitext(base)[0]
            path = os.path.join(out_dir, "mean_%s.csv" % name)
            if not os.path.exists(path):
                continue
            m = columns(path)
            mu, sd = m.get("%s_mean %s" % (q, unit)), m.get("%s_std %s" % (q, unit))
            if mu is None:
                continue
            y = m["y_I [m]"]
            ax.plot(y, mu, label=name)
            ax.fill_between(y, [a - b for a, b in zip(mu, sd)], [a + b for a, b in zip(mu, sd)],
                            alpha=0.25)
            drawn = True
        if drawn:
            save_plot(fig, ax, "indentor displacement y_I [m]", label, os.path.join(out_dir, png))
        plt.close(fig)
    print("wrote", os.path.join(out_dir, "summary.md"))


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4]))
