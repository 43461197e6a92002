#!/usr/bin/python3
"""Analysis of the 2D mechanics validation runs made by run.sh.

Reads each run's history.csv (and, for the restart case, the last VTU
frames) and prints summary.md: every measured value beside its analytical
reference, the relative error and the tolerance of the matching GoogleTest
(tests/unit/test_mechanics2d.cpp, tests/scene/test_mechanics2d_scenes.cpp).

Positions come from the history: E_grav = sum of m g y over the free nodes
is M g y_c for a single free block of mass M (lumped masses put a third of
each triangle's mass on each corner, so y_c is the exact centre of mass).

Usage: /usr/bin/python3 analyse.py RUNS_DIR > summary.md
"""
import csv
import json
import math
import pathlib
import sys
import xml.etree.ElementTree as ET

import numpy as np

G = 9.81
RUNS = pathlib.Path(sys.argv[1])
rows = []  # (case, quantity, measured, reference, error text, tolerance text, ok)
limits = []  # (case, quantity, measured, expected): the friction step bound, not counted


def history(name):
    with open(RUNS / name / "history.csv", newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        data = np.array([[float(v) for v in row] for row in reader])
    return {h: data[:, i] for i, h in enumerate(header)}


def phase(h, p):
    m = h["phase [-]"] == p
    return {k: v[m] for k, v in h.items()}


def fmt(v):
    return f"{v:.6g}"


def compare(case, quantity, measured, reference, rel_tol):
    err = (measured - reference) / reference
    rows.append((case, quantity, fmt(measured), fmt(reference), f"{100 * err:+.4f} %",
                 f"{100 * rel_tol:g} %", abs(err) <= rel_tol))


def note(case, quantity, measured, reference, tolerance, ok):
    rows.append((case, quantity, measured, reference, "", tolerance, ok))


# --- block on an incline ---------------------------------------------------
def down_slope(h, mass, theta):
    t = h["t [s]"] - h["t [s]"][0]
    y = h["E_grav [J/m]"] / (mass * G)
    return t, -(y - y[0]) / math.sin(theta)


for name, label in (("incline_slide", "deformable"), ("incline_slide_rigid", "rigid")):
    theta, mu = math.radians(30), 0.3
    t, u = down_slope(phase(history(name), 1), 450.0, theta)
    a = 2 * np.polyfit(t, u, 2)[0]
    compare(f"incline 30 deg, mu 0.3 ({label})", "acceleration [m/s^2]", a,
            G * (math.sin(theta) - mu * math.cos(theta)), 0.02)

creep = []
for v_reg in ("1e-3", "1e-4"):
    theta, mu = math.radians(15), 0.5
    t, u = down_slope(phase(history(f"incline_creep_{v_reg}"), 1), 450.0, theta)
    keep = t >= 0.05  # after the transient
    v = np.polyfit(t[keep], u[keep], 1)[0]
    tt = math.tan(theta)
    compare(f"incline 15 deg, mu 0.5, v_reg {v_reg} m/s (deformable)", "creep speed [m/s]", v,
            float(v_reg) * tt / math.sqrt(mu * mu - tt * tt), 0.05)
    creep.append(v)
note("incline 15 deg, mu 0.5", "creep(1e-4) / creep(1e-3)", fmt(creep[1] / creep[0]), "0.1",
     "falls with v_reg", creep[1] < creep[0])


# --- floating block ----------------------------------------------------------
def heave(name, mass, height):
    h = history(name)
    t = h["t [s]"]
    draft = height / 2 - h["E_grav [J/m]"] / (mass * G)  # bottom depth below the water line
    mid = 0.5 * (draft.max() + draft.min())
    up = np.nonzero((draft[:-1] < mid) & (draft[1:] >= mid))[0]
    cross = t[up] + (mid - draft[up]) / (draft[up + 1] - draft[up]) * (t[up + 1] - t[up])
    period = (cross[-1] - cross[0]) / (len(cross) - 1)
    # Time mean over whole periods (trapezoid between the first and last crossing).
    sel = slice(up[0] + 1, up[-1] + 1)
    ts = np.concatenate(([cross[0]], t[sel], [cross[-1]]))
    ds = np.concatenate(([mid], draft[sel], [mid]))
    mean = np.sum(0.5 * (ds[1:] + ds[:-1]) * np.diff(ts)) / (ts[-1] - ts[0])
    return mean, period


for name, label in (("floating", "deformable"), ("floating_rigid", "rigid")):
    rho_i, rho_w, height = 900.0, 1010.0, 1.0
    mean, period = heave(name, rho_i * 2 * height, height)
    compare(f"floating block 2 m x 1 m ({label})", "mean draft [m]", mean, rho_i / rho_w * height, 0.01)
    compare(f"floating block 2 m x 1 m ({label})", "heave period [s]", period,
            2 * math.pi * math.sqrt(rho_i * height / (rho_w * G)), 0.01)

# --- penetration against the penalty -----------------------------------------
sd = []
for s in ("1e7", "1e8", "1e9"):
    h = phase(history(f"penetration_{s}"), 1)
    d = 0.25 - np.mean(h["E_grav [J/m]"]) / (450.0 * G)
    compare(f"penetration, s = {s} Pa (rigid block)", "depth [m]", d,
            450.0 * G / (3 * float(s) * 1.0 * (2 / 0.125)), 0.01)
    sd.append(float(s) * d)
compare("penetration", "s d at 1e9 against s d at 1e7 [N/m]", sd[2], sd[0], 1e-3)

# --- stack settling ------------------------------------------------------------
h = history("stack")
settle, test = phase(h, 0), phase(h, 1)
weight = 3 * 450.0 * G
compare("stack of 3 deformable blocks", "floor reaction, mean over the test phase [N/m]",
        -np.mean(test["F_floor_y [N/m]"]), weight, 0.005)
worst = test["F_floor_y [N/m]"][np.argmax(np.abs(-test["F_floor_y [N/m]"] - weight))]
compare("stack of 3 deformable blocks", "floor reaction, worst record [N/m]", -worst, weight, 0.005)
note("stack of 3 deformable blocks", "E_kin at the end of settling [J/m]",
     fmt(settle["E_kin [J/m]"][-1]), "< 1e-6 (settle.kinetic_threshold)", "", settle["E_kin [J/m]"][-1] < 1e-6)

# --- energy balance --------------------------------------------------------------
fractions = []
for safety in ("0.5", "0.25"):
    h = history(f"energy_drop_{safety}")
    y = h["E_grav [J/m]"] / (450.0 * G)
    in_play = h["E_kin [J/m]"][0] + 450.0 * G * (y.max() - y.min())
    frac = np.max(np.abs(h["E_residual [J/m]"])) / in_play
    fractions.append(frac)
    note(f"energy balance, tilted block dropped (safety {safety})", "max |E_residual| / energy in play",
         fmt(frac), "0", "< 1 %", frac < 0.01)
    note(f"energy balance, tilted block dropped (safety {safety})", "E_diss / energy in play",
         fmt(h["E_diss [J/m]"][-1] / in_play), "friction and damping take part", "> 0.2",
         h["E_diss [J/m]"][-1] > 0.2 * in_play)
# No convergence check between safety 0.5 and 0.25: the friction's
# step-dependent floor on the regularisation changes the model with dt there
# (the unit test Mechanics2DEnergy checks the trend below 0.25).


# --- the friction regularisation's step bound (known limitation) -------------------
# Model2D::step_limits() knows the elements and the penalty, not the friction:
# at creep the regularised friction is a damper mu f_n / v_reg on a node, and
# the leapfrog overshoots for dt above about 2 m v_reg / (mu f_n).
def failed(name):
    """The error of a run that stopped on a RunError, else None."""
    summary = json.loads((RUNS / name / "summary.json").read_text())
    return summary.get("error") if summary["status"] == "failed" else None


theta, mu = math.radians(15), 0.5
tt = math.tan(theta)
case = "incline 15 deg, v_reg 1e-4, dt = 0.5 x stable limit (4.7e-5 s; friction bound ~5e-6 s)"
creep_ref = fmt(1e-4 * tt / math.sqrt(mu * mu - tt * tt))
if failed("incline_creep_auto_dt"):
    limits.append((case, "creep speed [m/s]", "run stopped: " + failed("incline_creep_auto_dt"), creep_ref))
else:
    t, u = down_slope(phase(history("incline_creep_auto_dt"), 1), 450.0, theta)
    keep = t >= 0.05
    limits.append((case, "creep speed [m/s]", fmt(np.polyfit(t[keep], u[keep], 1)[0]), creep_ref))
case = "stack, v_reg 1e-4 (the default), dt = 0.5 x limit"
if failed("stack_vreg_1e-4"):
    limits.append((case, "floor reaction", "run stopped: " + failed("stack_vreg_1e-4"), ""))
else:
    test = phase(history("stack_vreg_1e-4"), 1)
    limits.append((case, "max |F_floor_x| / weight over the test phase",
                   fmt(np.max(np.abs(test["F_floor_x [N/m]"])) / weight), "0"))
    limits.append((case, "mean -F_floor_y / weight", fmt(-np.mean(test["F_floor_y [N/m]"]) / weight), "1"))
case = "energy balance, v_reg 1e-2, safety 0.5"
h = history("energy_drop_vreg_1e-2")
y = h["E_grav [J/m]"] / (450.0 * G)
in_play = h["E_kin [J/m]"][0] + 450.0 * G * (y.max() - y.min())
limits.append((case, "max |E_residual| / energy in play"
               + (" (run stopped: " + failed("energy_drop_vreg_1e-2") + ")" if failed("energy_drop_vreg_1e-2") else ""),
               fmt(np.max(np.abs(h["E_residual [J/m]"])) / in_play), "~0.02 (v_reg 0.1, above)"))

# --- restart ------------------------------------------------------------------------
def last_frame(name):
    import vtk  # only needed here
    pvd = ET.parse(RUNS / name / "rubble.pvd").getroot()
    files = [d.get("file") for d in pvd.iter("DataSet")]
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(str(RUNS / name / files[-1]))
    r.Update()
    grid = r.GetOutput()
    from vtk.util.numpy_support import vtk_to_numpy
    x = vtk_to_numpy(grid.GetPoints().GetData())
    pd = grid.GetPointData()
    v = None
    for i in range(pd.GetNumberOfArrays()):
        if pd.GetArrayName(i).startswith("velocity"):
            v = vtk_to_numpy(pd.GetArray(i))
    return x, v


def last_line(name):
    with open(RUNS / name / "history.csv") as f:
        return f.read().rstrip("\n").split("\n")[-1]


xw, vw = last_frame("restart_whole")
xp, vp = last_frame("restart_parts")
same = xw.tobytes() == xp.tobytes() and vw is not None and vp is not None and vw.tobytes() == vp.tobytes()
note("restart: 0.15 s, checkpoint, resume to 0.3 s", "final x and v against the uninterrupted run",
     "identical bits" if same else "DIFFER", "identical bits", "bit for bit", same)
same_row = last_line("restart_whole") == last_line("restart_parts")
note("restart: 0.15 s, checkpoint, resume to 0.3 s", "final history row (17 digits)",
     "identical" if same_row else "DIFFERS", "identical", "bit for bit", same_row)

# --- forced unstable run --------------------------------------------------------------
unstable = RUNS / "unstable"
code = int((unstable / "exit_code").read_text())
summary = json.loads((unstable / "summary.json").read_text())
h = history("unstable")
note("dt = 3 x limit, allow_unstable", "exit code / summary status", f"{code} / {summary['status']}",
     "2 (RunError) / failed", "", code == 2 and summary["status"] == "failed")
note("dt = 3 x limit, allow_unstable", "history.csv rows before the failure (last t [s])",
     f"{len(h['t [s]'])} ({fmt(h['t [s]'][-1])})", "readable, stops at the landing (~0.1 s)", "",
     len(h["t [s]"]) > 1 and h["t [s]"][-1] < 0.3)
refused = (RUNS / "unstable_refused.txt").read_text().strip()
note("dt = 3 x limit, no allow_unstable", "message", refused, "names the limit", "",
     "stable limit" in refused)

# --- the summary ------------------------------------------------------------------------
print("# 2D FEM-DEM mechanics: validation summary\n")
print("Written by `validation/mechanics2d/run.sh` (analysis: `analyse.py`) from the runs in "
      f"`{RUNS}`. Each measured value stands beside its analytical reference; the tolerances are "
      "those of the GoogleTests (tests/unit/test_mechanics2d.cpp, "
      "tests/scene/test_mechanics2d_scenes.cpp), which say why.\n")
print("| case | quantity | measured | analytical | error | tolerance | ok |")
print("|---|---|---|---|---|---|---|")
def cell(text):
    return str(text).replace("|", "\\|")


for case, q, m, r, e, tol, ok in rows:
    print("| " + " | ".join(cell(c) for c in (case, q, m, r, e, tol, "yes" if ok else "**NO**")) + " |")
failed = sum(1 for row in rows if not row[-1])
print(f"\n{len(rows) - failed} of {len(rows)} checks within tolerance.")
print("\nError message of the forced unstable run: `" + summary.get("error", "") + "`")
print("\n## Known limitation: the friction regularisation and the time step\n")
print("The regularised friction (contact/potential2d.h) acts at creep as a damper mu f_n / v_reg "
      "on each contact point, which the leapfrog integrates stably only for dt below about "
      "2 m v_reg / (mu f_n). The model keeps the regularisation at least mu f_n dt / m per point "
      "(ContactParams::dt_over_mass; a rigid block's mass shared among its contact points, a "
      "deformable node's mass among 8), so friction cannot reverse the sliding within a step. "
      "The price: at large steps the effective v_reg, hence the creep below the friction angle, "
      "is set by dt rather than by contact.v_reg (the scenes above choose dt so that v_reg "
      "rules). The floor is not yet enough for a settled deformable stack at v_reg = 1e-4 m/s "
      "and the default step (below): open work.\n")
print("| case | quantity | measured | without the chatter |")
print("|---|---|---|---|")
for row in limits:
    print("| " + " | ".join(cell(c) for c in row) + " |")
sys.exit(1 if failed else 0)
