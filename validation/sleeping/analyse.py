#!/usr/bin/env python3
"""Analysis of the sleeping study (validation/sleeping).

Usage: analyse.py SWEEP_DIR OUT_DIR [WALL_SECONDS]

Reads SWEEP_DIR/sweep.csv and every run's history.csv and summary.json;
writes into OUT_DIR:
  summary.md    per run: sleep settings, processor time, the share of
                cell-steps skipped, sleeps and wakes, and the wall-force
                record's change against the reference run (no sleeping):
                mean force over the stroke, work, peak, the RMS difference
                of the smoothed records, the floor's vertical load; and the
                same for the run without sleeping at a 10% smaller step,
                which shows how far any perturbation moves this chaotic
                granular record
  records.png   the smoothed wall force against the wall's travel for every
                run, and the blocks asleep against time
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

SMOOTH = 10  # records (0.1 s, 5 cm of travel) in the moving average

# The study: its folder, its scene, the scene in words (%d: blocks,
# triangles) and whether the floor carries the blocks (its load compared).
# validation/sleeping_floating/analyse.py runs this analysis with its own.
STUDY = {
    "folder": "sleeping",
    "scene": "scenes/rubble_push.toml",
    "what": "a wall pushes three rows of loose 1 m x 0.4 m ice blocks (%d blocks, %d triangles,"
            " friction 0.3, dry) 1 m along a fixed floor at 0.5 m/s; ahead of the compaction"
            " front the blocks rest.",
    "floor": True,
}


def smooth(values, n=SMOOTH):
    out = []
    for i in range(len(values)):
        lo, hi = max(0, i - n // 2), min(len(values), i + n // 2 + 1)
        out.append(sum(values[lo:hi]) / (hi - lo))
    return out


def label(r):
    if r.get("sleep.enabled", "").lower() != "true":
        return "no sleeping" + (", safety %s" % r["time.safety"] if r.get("time.safety") else "")
    parts = []
    if r.get("sleep.speed"):
        parts.append("speed %s m/s" % r["sleep.speed"])
    if r.get("sleep.distance"):
        parts.append("distance %s m" % r["sleep.distance"])
    return "sleeping" + (" (" + ", ".join(parts) + ")" if parts else " (defaults)")


def load(sweep_dir, r):
    d = {"run": r["run"], "status": r["status"], "label": label(r), "error": r.get("error", "")}
    if r["status"] != "complete":
        return d
    with open(os.path.join(sweep_dir, r["run"], "summary.json")) as f:
        s = json.load(f)
    h = read_history(os.path.join(sweep_dir, r["run"], "history.csv"))
    test = [i for i, p in enumerate(h["phase [-]"]) if p > 0]
    y = [h["y_I [m]"][i] for i in test]
    F = [h["F_I [N/m]"][i] for i in test]
    t = h["t [s]"]
    work = sum(0.5 * (F[i] + F[i - 1]) * (y[i] - y[i - 1]) for i in range(1, len(y)))
    sl = s.get("sleep", {})
    d.update(
        blocks=s["bodies"] - 2, cells=s["cells"],  # less the floor and the wall
        cpu=s["cpu_time [s]"], wall=s["wall_time [s]"], steps=s["steps"], dt=s["dt [s]"],
        y=y, F=F, Fs=smooth(F), t=t,
        asleep=h.get("bodies_asleep [-]", [0.0] * len(t)),
        mean=sum(F) / len(F), peak=max(F), work=work,
        floor=sum(h["F_floor_y [N/m]"][i] for i in test) / len(test),
        residual=h["E_residual [J/m]"][-1], work_in=h["W_in [J/m]"][-1],
        skipped=sl.get("cell_steps_skipped_fraction [-]", 0.0),
        sleeps=sl.get("sleeps", 0), wakes=sl.get("wakes", 0),
        distance=sl.get("distance [m]", float("nan")),
        removed=sl.get("kinetic_energy_removed [J/m]", 0.0))
    return d


def rel(a, b):
    return (a - b) / abs(b) if b else float("nan")


def main(sweep_dir, out_dir, wall, study=STUDY):
    runs = [load(sweep_dir, r) for r in read_sweep(sweep_dir)]
    ok = [d for d in runs if d["status"] == "complete"]
    # The reference: no sleeping at the scene's step; the perturbation: no
    # sleeping at another step; the default sleeping run: no sleep keys set.
    plain = [d for d in ok if d["label"].startswith("no sleeping")]
    ref = next((d for d in plain if d["label"] == "no sleeping"), None)
    if ref is None:
        sys.exit("analyse.py: the reference run (no sleeping) did not complete")
    floor_pert = next((d for d in plain if d is not ref), None)
    default = next((d for d in ok if d["label"] == "sleeping (defaults)"), None)
    for d in ok:
        n = min(len(d["Fs"]), len(ref["Fs"]))
        rms = math.sqrt(sum((d["Fs"][i] - ref["Fs"][i]) ** 2 for i in range(n)) / n)
        d["rms"] = rms / abs(ref["mean"])

    lines = [
        "# Sleeping blocks: error against a run without sleeping, and cost",
        "",
        "Rerun: `validation/%s/run.sh` (%d runs of %s" % (study["folder"], len(runs), study["scene"])
        + (", %.0f s wall on this machine" % wall if wall else "") + ").",
        "The scene: " + study["what"] % (ref["blocks"], ref["cells"])
        + " Sleeping settings not listed are the defaults (speed 1e-3 m/s, time 0.5 s,"
        " distance = the largest block extent, here %.2f m; a check every 16 steps)."
        % next((d["distance"] for d in ok if not math.isnan(d["distance"])), float("nan")),
        "",
        ("Errors are against %s (no sleeping): the wall force F_wall_x over"
         " the stroke (mean, work = integral of F dx, peak), the RMS difference"
         " of the two records smoothed over %d records (5 cm of travel) over the"
         " reference's mean force%s. %s is the"
         " same scene without sleeping at a 10%% smaller time step: how far a"
         " perturbation of round-off size moves this chaotic record, the floor"
         " below which no error of sleeping can be told apart.")
        % (ref["run"], SMOOTH,
           ", and the floor's mean vertical load" if study["floor"] else "",
           floor_pert["run"] if floor_pert else "(missing)"),
        "",
        "| run | settings | CPU time [s] | cell-steps skipped | sleeps / wakes |"
        " mean F [N/m] | mean | work | peak | RMS (smoothed) |" + (" floor load |" if study["floor"] else ""),
        "|---|---|---|---|---|---|---|---|---|---|" + ("---|" if study["floor"] else ""),
    ]
    for d in runs:
        if d["status"] != "complete":
            lines.append("| %s | %s | %s: %s | | | | | | | | |"
                         % (d["run"], d["label"], d["status"], d["error"]))
            continue
        lines.append(
            "| %s | %s | %.1f | %.1f%% | %d / %d | %.0f | %+.2f%% | %+.2f%% | %+.2f%% | %.2f%% |"
            % (d["run"], d["label"], d["cpu"], 100 * d["skipped"], d["sleeps"], d["wakes"],
               d["mean"], 100 * rel(d["mean"], ref["mean"]), 100 * rel(d["work"], ref["work"]),
               100 * rel(d["peak"], ref["peak"]), 100 * d["rms"])
            + (" %+.3f%% |" % (100 * rel(d["floor"], ref["floor"])) if study["floor"] else ""))
    lines.append("")
    sleeping = [d for d in ok if d["skipped"] > 0]
    if sleeping and floor_pert:
        worst = max(abs(rel(d["mean"], ref["mean"])) for d in sleeping)
        lines += [
            "Perturbation floor (%s): mean %+.2f%%, work %+.2f%%, peak %+.2f%%, RMS %.2f%%."
            % (floor_pert["run"], 100 * rel(floor_pert["mean"], ref["mean"]),
               100 * rel(floor_pert["work"], ref["work"]),
               100 * rel(floor_pert["peak"], ref["peak"]), 100 * floor_pert["rms"]),
            "Largest change of the mean force with sleeping: %.2f%%." % (100 * worst),
            "Processor time of the default sleeping run against the reference: x%.2f"
            % ((default["cpu"] if default else float("nan")) / ref["cpu"])
            + " (processor time, not wall time: the machine is shared; the"
            " skipped share of the cell-steps is the machine-independent figure).",
            "",
        ]
    with open(os.path.join(out_dir, "summary.md"), "w") as f:
        f.write("\n".join(lines))

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 8))
    for d in ok:
        a1.plot(d["y"], [v / 1e3 for v in d["Fs"]], label="%s %s" % (d["run"], d["label"]),
                lw=1.8 if d is ref else 1.0)
        a2.plot(d["t"], d["asleep"], label=d["run"])
    a1.set_xlabel("wall travel [m]")
    a1.set_ylabel("F_wall_x, smoothed [kN/m]")
    a1.legend(fontsize=7)
    a1.grid(alpha=0.3)
    a2.set_xlabel("t [s]")
    a2.set_ylabel("blocks asleep [-]")
    a2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "records.png"), dpi=110)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], num(sys.argv[3]) if len(sys.argv) > 3 else 0)
