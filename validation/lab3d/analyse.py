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
from study import columns, first_reach, fmt, mean_std, read_csv, save_plot  # noqa: E402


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


# F_R "reaches" its peak where it first comes within 10% of F_R^m: the
# records are noisy (a block's slip moves F_R by several per cent), so the
# peak's own position is a poor measure of the rise; this one is not.
RISE_FRACTION = 0.9

# Thesis Fig. 4.4 (experiment and simulation alike): the platen meets the
# water at y_I = 35 mm and F_R^m comes at y_I = 80 mm, 45 mm below the water.
THESIS_PEAK_DEPTH = 0.045


# Fig. 4.5's thresholds of the downward centroid velocity [m/s].
THRESHOLDS = ("0.002", "0.005", "0.009")

NONE = (float("nan"), float("nan"), 0)  # a mean_std without values


def slowest(x):
    """An analysis's moving volume of the lowest threshold (2 mm/s)."""
    return min(x["moving_volumes"], key=lambda v: v["threshold [m/s]"])


def differ_by(a, b):
    """Whether two means (mean, spread, n) differ by more than their spreads
    together (the seeds' standard deviations added), and the difference
    relative to their average."""
    (ma, sa, na), (mb, sb, nb) = a, b
    if na == 0 or nb == 0:
        return None, float("nan")
    rel = (ma - mb) / (0.5 * (ma + mb))
    if na < 2 or nb < 2:
        return None, rel  # no spread to compare with
    return abs(ma - mb) > sa + sb, rel


def rise_verdict(rise90, peak_depth):
    """Whether F_R has risen by Fig. 4.4's peak depth, and whether its peak
    comes there (each a (mean, spread, n) per basin)."""
    if not all(x[2] for x in rise90):
        return "Not yet compared: a basin has no complete run."
    risen = all(x[0] <= THESIS_PEAK_DEPTH for x in rise90)
    deeper = all(x[0] - x[1] > THESIS_PEAK_DEPTH for x in peak_depth)
    if risen and deeper:
        return ("Partly: F_R has risen by the thesis's peak depth, but F_R^m itself comes "
                "deeper.")
    if risen:
        return "Agrees: F_R has risen by the thesis's peak depth and peaks about there."
    return "Differs: F_R rises more slowly than the thesis's."


def fx_verdict(rise15, rise23):
    """The largest F_x rises (mean, spread, n) of the uncovered basins
    against the thesis's 63% and 51%."""
    if not (rise15[2] and rise23[2]):
        return "Not yet compared: a basin has no run that presses the wall."
    near = all(abs(x[0] - t) <= max(x[1], 0.1 * t) for x, t in ((rise15, 0.63), (rise23, 0.51)))
    if near:
        return "Agrees: within the seeds' spread (or 10%) of the thesis's rises."
    text = "Differs: the rise is %.2g and %.2g times the thesis's." % (rise15[0] / 0.63,
                                                                     rise23[0] / 0.51)
    if rise15[0] > 0.63 and rise23[0] > 0.51:
        text += (" The floating layer rests on the wall at its at-rest pressure (F_x0 above), "
                 "so a rise from it is large; the laboratory's initial F_x is not given, and a "
                 "layer packed against the walls before the test would start from more.")
    return text


def findings(means):
    """The thesis's findings (section 4.2.1), each with this study's numbers
    and whether they agree. A comparison of means against their spread waits
    for two seeds a basin; the verdicts firm up as the seeds come in."""
    out = ["## The thesis's findings against these runs", ""]

    def m(n, k):
        return means[n][k] if n in means else NONE

    def count(n, k):
        return means[n][k] if n in means else 0

    def N(x):
        return fmt(*x, unit="N")

    def M(x):
        return fmt(*x, unit="m")

    def P(x):
        return fmt(*x, scale=100, unit="%")

    u, c, uw, cw = "lab3d", "lab3d_covered", "lab3d_wide", "lab3d_wide_covered"
    # The rise: the laboratory's records are plots (Fig. 4.3), not numbers;
    # Fig. 4.4 gives where F_R^m comes.
    r = [m(n, "rise90") for n in (u, uw, c, cw)]
    d = [m(n, "depth") for n in (u, uw, c, cw)]
    out.append("- F_R rises at the laboratory's rate and peaks at about the same displacement "
               "(Fig. 4.3; Fig. 4.4: F_R^m %.0f mm below the water). Here F_R first reaches %d%% "
               "of F_R^m at %s, %s, %s and %s below the water (1.5 m, 2.3 m uncovered; 1.5 m, "
               "2.3 m covered), and F_R^m itself comes at %s, %s, %s and %s. %s" % (
                   1000 * THESIS_PEAK_DEPTH, round(100 * RISE_FRACTION), *[M(x) for x in r],
                   *[M(x) for x in d],
                   rise_verdict(r, d)))
    w1, rel1 = differ_by(m(u, "peak"), m(uw, "peak"))
    w2, rel2 = differ_by(m(c, "peak"), m(cw, "peak"))
    out.append("- w_b has a negligible effect on F_R: F_R^m %s (1.5 m) and %s (2.3 m) "
               "uncovered (%+.1f%%), %s and %s covered (%+.1f%%). %s" % (
                   N(m(u, "peak")), N(m(uw, "peak")), 100 * rel1,
                   N(m(c, "peak")), N(m(cw, "peak")), 100 * rel2,
                   "Not yet decided: a basin has fewer than two seeds." if None in (w1, w2) else
                   "Agrees: the differences are within the seeds' spread."
                   if not (w1 or w2) else "Differs: beyond the seeds' spread in the %s." % (
                       "uncovered and the covered basins" if w1 and w2 else
                       "uncovered basins (within it covered)" if w1 else
                       "covered basins (within it uncovered)")))
    out.append("- F_x rises on average by 63%% (w_b 1.5 m) and 51%% (2.3 m) from its initial "
               "value during the stroke. Here, where the layer presses the wall at the start, "
               "the largest rise is %s and %s uncovered, from F_x0 = %s and %s. The "
               "covered layers press it in %d of %d and %d of %d runs (F_x0 = %s and %s): "
               "their rise is undefined. %s" % (
                   P(m(u, "rmax")), P(m(uw, "rmax")),
                   N(m(u, "fx0")), N(m(uw, "fx0")),
                   count(c, "pressed"), count(c, "runs"), count(cw, "pressed"), count(cw, "runs"),
                   N(m(c, "fx0")), N(m(cw, "fx0")),
                   fx_verdict(m(u, "rmax"), m(uw, "rmax"))))
    # The interval over which the volume grows: the stroke y_I at which it
    # first reaches 90% of its peak, for each of Fig. 4.5's thresholds.
    def grow(n, v):
        return means[n]["grow"][v] if n in means else NONE

    pairs = [(c, u, "1.5 m"), (cw, uw, "2.3 m")]
    longer = [grow(cv, v)[0] > grow(un, v)[0] for cv, un, _ in pairs for v in THRESHOLDS]
    later = [m(cv, "depth")[0] > m(un, "depth")[0] for cv, un, _ in pairs]
    text = []
    for cv, un, w in pairs:
        text.append("%s: %s covered against %s uncovered" % (
            w, ", ".join(M(grow(cv, v)) for v in THRESHOLDS),
            ", ".join(M(grow(un, v)) for v in THRESHOLDS)))
    out.append("- The downward-moving volume grows over a longer interval in the covered basin, "
               "whose peak F_R^m comes later. Here V_down (v_y > 2, 5 and 9 mm/s) reaches 90%% "
               "of its peak at the stroke's y_I = %s; F_R^m comes %s below the water covered "
               "against %s uncovered (1.5 m), %s against %s (2.3 m). %s" % (
                   "; ".join(text), M(m(c, "depth")), M(m(u, "depth")), M(m(cw, "depth")),
                   M(m(uw, "depth")),
                   "%s: the volume grows longer in the covered basin in %d of the %d comparisons, "
                   "and F_R^m comes later in %d of %d." % (
                       "Agrees" if sum(longer) > len(longer) / 2 and all(later) else "Differs",
                       sum(longer), len(longer), sum(later), len(later))))
    ends = [m(n, "ratio") for n in (u, uw, c, cw)]
    vends = [m(n, "vend") for n in (u, uw, c, cw)]
    falls = all(x[2] and x[0] < 1 for x in ends + vends)
    out.append("- F_R and the downward-moving volume fall towards the end of the stroke: F_R "
               "over the last 5%% of the stroke over F_R^m is %s, %s, %s and %s, and V_down "
               "(2 mm/s) at the end over its peak %s, %s, %s and %s (1.5 m, 2.3 m uncovered; "
               "1.5 m, 2.3 m covered). %s" % (
                   *[fmt(*x) for x in ends], *[fmt(*x) for x in vends],
                   "Agrees: both fall in every basin." if falls else
                   "Differs: not both fall in every basin."))
    rises = [m(u, "rise")[0], m(uw, "rise")[0]]
    covered_pressed = count(c, "pressed") + count(cw, "pressed")
    out.append("- Eq. 4.1 with c = 0: taking the confinement from F_x0 / (h b) instead of F_x "
               "at the peak overstates tan(phi) by F_x,peak / F_x0 - 1: %s (1.5 m) and %s "
               "(2.3 m) uncovered, with F_x0 = %s and %s; %s. %s" % (
                   P(m(u, "rise")), P(m(uw, "rise")), N(m(u, "fx0")), N(m(uw, "fx0")),
                   "undefined in the covered basins, where no layer presses the wall at the start"
                   if covered_pressed == 0 else "covered %s and %s, from the runs whose layer "
                   "presses the wall" % (P(m(c, "rise")), P(m(cw, "rise"))),
                   "Not yet computed: an uncovered basin has no run that presses the wall."
                   if not all(x == x for x in rises) else
                   "The overstatement is larger than the laboratory's 50%: the thesis's "
                   "argument holds here more strongly." if min(rises) > 0.5 else
                   "The overstatement is at most the laboratory's 50%."))
    return out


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
    means, depth0s = {}, {}
    for base, runs in sorted(basins.items()):
        name = os.path.splitext(base)[0]
        cmd = [rubble, "analyze"] + runs + ["--mean", os.path.join(out_dir, "mean_%s.csv" % name)]
        if open_water:
            cmd += ["--reference", open_water]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        a = [json.load(open(os.path.join(r, "analysis.json"))) for r in runs]
        s = [json.load(open(os.path.join(r, "summary.json"))) for r in runs]
        depth0 = [x["indentor"]["initial_depth [m]"] for x in s]
        depth0s[name] = statistics.fmean(depth0)
        key = "rubble_peak_force [N]" if open_water else "peak_force [N]"
        ykey = "rubble_peak_y [m]" if open_water else "peak_y [m]"
        peak = mean_std([x[key] for x in a])
        depth = mean_std([x[ykey] + d for x, d in zip(a, depth0)])
        fx0 = mean_std([x.get("wall_initial [N]") for x in a])
        rise = mean_std([x.get("wall_rise_at_peak [-]") if pressed(x) else None for x in a])
        rmax = mean_std([x.get("wall_rise_max [-]") if pressed(x) else None for x in a])
        vpk = mean_std([slowest(x)["peak_y [m]"] + d for x, d in zip(a, depth0)])
        ends, rise90, grow = [], [], {}
        for r, x in zip(runs, a):
            rec = columns(os.path.join(r, "records.csv"))
            fr = rec["F_R [N]"]
            tail = fr[int(0.95 * len(fr)):]
            ends.append(statistics.fmean(tail))
            rise90.append(first_reach(rec["depth_I [m]"], fr, RISE_FRACTION * x[key]))
            for v in THRESHOLDS:
                col = rec["V_down_%s [m^3]" % v]
                grow.setdefault(v, []).append(first_reach(rec["y_I [m]"], col,
                                                          RISE_FRACTION * max(col)))
        ratio = mean_std([e / x[key] for e, x in zip(ends, a)])
        vend = mean_std([slowest(x)["end [m^3]"] / slowest(x)["peak [m^3]"] for x in a])
        por = mean_std([x.get("porosity_initial [-]") for x in a])
        n_pressed = sum(1 for x in a if pressed(x))
        means[name] = dict(peak=peak, depth=depth, rise=rise, rmax=rmax, vpk=vpk, ratio=ratio,
                           vend=vend, fx0=fx0, rise90=mean_std(rise90), runs=len(runs),
                           grow={v: mean_std(g) for v, g in grow.items()},
                           pressed=n_pressed)
        table.append("| %s | %d | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            name, len(runs), fmt(*peak), fmt(*depth), fmt(*fx0), fmt(*rise, scale=100),
            fmt(*rmax, scale=100), fmt(*vpk), fmt(*ratio), fmt(*por)))
    lines += table
    lines.append("")
    lines += findings(means)
    with open(os.path.join(out_dir, "summary.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    # Plots of the mean records against the platen's depth below the water
    # (the thesis's y_I - y_w, Figs. 4.3 and 4.5), each with the seeds' spread.
    xlabel = "indentor position below the water surface y_I - y_w [m]"

    def record(name):
        path = os.path.join(out_dir, "mean_%s.csv" % name)
        if not os.path.exists(path):
            return None
        m = columns(path)
        m["depth"] = [y + depth0s[name] for y in m["y_I [m]"]]
        return m

    def band(ax, m, q, unit, label):
        mu, sd = m.get("%s_mean %s" % (q, unit)), m.get("%s_std %s" % (q, unit))
        if mu is None:
            return False
        ax.plot(m["depth"], mu, label=label)
        ax.fill_between(m["depth"], [x - e for x, e in zip(mu, sd)],
                        [x + e for x, e in zip(mu, sd)], alpha=0.25)
        return True

    for q, unit, png, label in [("F_R", "[N]", "fr_mean.png", "rubble load F_R [N]"),
                                ("F_x", "[N]", "fx_mean.png", "wall force F_x [N]")]:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        drawn = False
        for name in sorted(depth0s):
            m = record(name)
            if m is not None:
                drawn |= band(ax, m, q, unit, "%s (%d runs)" % (name, len(basins[name + ".toml"])))
        if drawn:
            save_plot(fig, ax, xlabel, label, os.path.join(out_dir, png))
        plt.close(fig)
    # Fig. 4.5: the volume of blocks whose centroids move down faster than
    # 2, 5 and 9 mm/s, one panel a basin.
    names = [n for n in sorted(depth0s) if record(n) is not None]
    if names:
        fig, axes = plt.subplots(len(names), 1, figsize=(7, 2.6 * len(names)), sharex=True,
                                 squeeze=False)
        for ax, name in zip(axes[:, 0], names):
            m = record(name)
            for v in THRESHOLDS:
                band(ax, m, "V_down_" + v, "[m^3]", "v_y > %g mm/s" % (1000 * float(v)))
            ax.set_title(name, fontsize=9)
            ax.set_ylabel("V_down [m^3]")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        axes[-1, 0].set_xlabel(xlabel)
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, "vdown_mean.png"), dpi=120)
        plt.close(fig)
    print("wrote", os.path.join(out_dir, "summary.md"))


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4]))
