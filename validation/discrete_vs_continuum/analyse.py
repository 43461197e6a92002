#!/usr/bin/python3
"""Plots and summary of the discrete-versus-continuum comparison.

    analyse.py OUT HERE WALL_SECONDS

OUT: the run directory of run.sh (discrete/, continuum/, fit.json). Writes
HERE/summary.md (the numbers, then HERE/discussion.md) and HERE/*.png. Needs numpy, matplotlib and VTK's Python
(python3-vtk9) for the failure patterns (skipped without it).
"""
import csv
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

OUT, HERE, WALL = sys.argv[1], sys.argv[2], float(sys.argv[3])
fit = json.load(open(os.path.join(OUT, "fit.json")))
THICK = sorted(float(h) for h in fit["target [N/m]"])
SEEDS = [1, 2]
RHO_W, RHO_I, G = 1010.0, 920.0, 9.81


def history(d):
    rows = list(csv.DictReader(l for l in open(os.path.join(d, "history.csv")) if not l.startswith("#")))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def disc_dir(h, s):
    return os.path.join(OUT, "discrete", f"h{h}_s{s}")


disc = {}
for h in THICK:
    for s in SEEDS:
        d = disc_dir(h, s)
        a = json.load(open(os.path.join(d, "analysis.json")))
        summ = json.load(open(os.path.join(d, "summary.json")))
        hist = history(d)
        test = hist["phase [-]"] > 0.5
        disc[(h, s)] = {"a": a, "s": summ, "y": hist["y_I [m]"][test], "F": hist["F_I [N/m]"][test],
                        "t": hist["t [s]"][test],
                        "failed": (hist["bonds_failed_tensile [-]"] + hist["bonds_failed_shear [-]"])[test]}

cont = {float(h): v for h, v in fit["final"].items()}
for h, v in cont.items():
    v["analysis"] = json.load(open(os.path.join(v["dir"], "analysis.json"))) \
        if os.path.exists(os.path.join(v["dir"], "analysis.json")) else None


def tau_alpha0(peak_tared, h, n):
    """Eq. 2.1 with the alpha = 0 plug, from a tared peak (no own buoyancy)."""
    return (peak_tared - (1 - n) * (RHO_W - RHO_I) * G * h * 2.0) / (2 * h)


# --- Load curves -------------------------------------------------------------
fig, axes = plt.subplots(len(THICK), 2, figsize=(11, 4 * len(THICK)))
for i, h in enumerate(THICK):
    for j, ymax in enumerate([1e-3, 0.05]):
        ax = axes[i][j]
        for s in SEEDS:
            r = disc[(h, s)]
            ax.plot(r["y"] * 1e3, r["F"] / 1e3, lw=0.8, label=f"discrete, ridge seed {s}")
        c = cont[h]
        ax.plot(np.array(c["u"]) * 1e3, np.array(c["F"]) / 1e3, "k-", lw=2,
                label=f"continuum, fitted (c = {fit['c [Pa]'] / 1e3:.3g} kPa, phi = {fit['phi [deg]']:.3g} deg)")
        ax.axhline(fit["target [N/m]"][str(h)] / 1e3, color="gray", ls=":", label="mean discrete peak (fit target)")
        ax.set_xlim(0, ymax * 1e3)
        top = 1.5 * max([disc[(h, s)]["a"]["peak_force [N/m]"] for s in SEEDS] + [cont[h]["peak"]]) / 1e3
        ax.set_ylim(-10, top)  # later wedging spikes (a 2D artefact, punch2d_sweep) clipped
        ax.set_xlabel("y_I [mm]")
        ax.set_ylabel("F_I [kN/m] (tared)")
        ax.set_title(f"h = {h} m, {'first 1 mm' if j == 0 else 'whole stroke'}")
        ax.grid(alpha=0.3)
        if i == 0 and j == 1:
            ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(os.path.join(HERE, "load_curves.png"), dpi=110)

# --- Fit ---------------------------------------------------------------------
fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
ax = axes[0]
runs = fit["fit_runs"]
for h, mk in zip(THICK, "os"):
    for phi, col in ((0.0, "C0"), (40.0, "C3")):
        pts = sorted((r["c [Pa]"], r["peak [N/m]"]) for r in runs if r["h [m]"] == h and r["phi [deg]"] == phi)
        if pts:
            ax.plot([p[0] / 1e3 for p in pts], [p[1] / 1e3 for p in pts], mk + "-", color=col,
                    label=f"continuum h = {h} m, phi = {phi:g} deg")
    ax.axhline(fit["target [N/m]"][str(h)] / 1e3, ls=":", color="k" if h == THICK[0] else "gray",
               label=f"discrete mean peak, h = {h} m")
ax.set_xlabel("c [kPa]")
ax.set_ylabel("peak F_I [kN/m] (tared)")
ax.set_title("back-analysis runs")
ax.legend(fontsize=7)
ax.grid(alpha=0.3)
ax = axes[1]
# tau against the mean vertical stress over the shear planes: the buoyant
# weight of the rubble column, sigma = (1 - n)(rho_w - rho_i) g h / 2.
for h, mk in zip(THICK, "os"):
    for s in SEEDS:
        r = disc[(h, s)]
        n = r["s"]["keel"]["porosity [-]"]
        sig = (1 - n) * (RHO_W - RHO_I) * G * h / 2
        ax.plot(sig / 1e3, tau_alpha0(r["a"]["peak_force [N/m]"], h, n) / 1e3, mk, color=f"C{s - 1}",
                label=f"discrete h = {h} m, seed {s}")
    n = 0.38
    sig = (1 - n) * (RHO_W - RHO_I) * G * h / 2
    ax.plot(sig / 1e3, tau_alpha0(cont[h]["peak"], h, n) / 1e3, mk, color="k", mfc="none", ms=10,
            label=f"continuum fitted, h = {h} m")
sg = np.linspace(0, 1.5e3, 10)
for phi in (0.0, 40.0):
    key = f"{THICK[0]} m, {phi:g} deg"
    c = fit["c_per_thickness [Pa]"][key]
    ax.plot(sg / 1e3, (c + sg * math.tan(math.radians(phi))) / 1e3, "--",
            label=f"c + sigma tan(phi): c = {c / 1e3:.3g} kPa, phi = {phi:g} deg (fit at h = {THICK[0]} m)")
ax.set_xlabel("sigma = mean buoyant vertical stress [kPa]")
ax.set_ylabel("tau by Eq. 2.1 (alpha = 0) [kPa]")
ax.set_title("shear strength against confinement")
ax.set_ylim(0, None)
ax.legend(fontsize=6, loc="lower right")
ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(HERE, "fit.png"), dpi=110)

# --- Failure patterns ---------------------------------------------------------
have_vtk = True
try:
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
except ImportError:
    have_vtk = False


def read_vtu(path):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    g = r.GetOutput()
    pts = vtk_to_numpy(g.GetPoints().GetData())
    conn = vtk_to_numpy(g.GetCells().GetConnectivityArray())
    offs = vtk_to_numpy(g.GetCells().GetOffsetsArray())
    cells = [conn[offs[k]:offs[k + 1]] for k in range(len(offs) - 1)]
    pd = {g.GetPointData().GetArrayName(i): vtk_to_numpy(g.GetPointData().GetArray(i))
          for i in range(g.GetPointData().GetNumberOfArrays())}
    cd = {g.GetCellData().GetArrayName(i): vtk_to_numpy(g.GetCellData().GetArray(i))
          for i in range(g.GetCellData().GetNumberOfArrays())}
    return pts, cells, pd, cd


def pvd_frames(d, name="rubble.pvd"):
    root = ET.parse(os.path.join(d, name)).getroot()
    return [(float(e.get("timestep")), os.path.join(d, e.get("file"))) for e in root.iter("DataSet")]


def frame_at(frames, key):
    return min(frames, key=lambda f: abs(key(f[0])))


Y_SHOW = 0.005
patterns = []
if have_vtk:
    h = THICK[0]
    fig, axes = plt.subplots(2, 2, figsize=(12, 6.5))
    for k, s in enumerate(SEEDS):
        d = disc_dir(h, s)
        r = disc[(h, s)]
        t_at = np.interp(Y_SHOW, r["y"], r["t"])
        t, f = frame_at(pvd_frames(d), lambda t: t - t_at)
        y_f = float(np.interp(t, r["t"], r["y"]))
        pts, cells, pd, cd = read_vtu(f)
        tri = np.array([c for c in cells if len(c) == 3])
        u = -pd["displacement [m]"][:, 1] / y_f
        ax = axes[0][k]
        tp = ax.tripcolor(pts[:, 0], pts[:, 1] - 0.0, tri, u, vmin=0, vmax=1, cmap="viridis", shading="gouraud")
        # Bond facets that failed (state 2), in red.
        tb, fb = frame_at(pvd_frames(d, "bonds.pvd"), lambda tt: tt - t)
        bp, bc, _, bcd = read_vtu(fb)
        for cidx, c in enumerate(bc):
            if bcd["bond_state"][cidx] >= 1:
                ax.plot(bp[c, 0], bp[c, 1], "r-" if bcd["bond_state"][cidx] == 2 else "m-", lw=1.5)
        nbroken = int(round(np.interp(y_f, r["y"], r["failed"])))
        ax.set_title(f"discrete, seed {s}, y_I = {y_f * 1e3:.2g} mm: -u_y / y_I ({nbroken} bond points failed)\n"
                     "red: broken bond facets (incl. the layer cuts), magenta: softening", fontsize=8)
        ax.set_aspect("equal")
        ax.set_ylim(-h - 0.2, 0.6)
        fig.colorbar(tp, ax=ax, shrink=0.7)
        patterns.append((s, y_f, nbroken, r["a"]["plug_area [m^2/m]"]))
    c = cont[h]
    hc = history(c["dir"])
    frames = pvd_frames(c["dir"])
    t, f = frame_at(frames, lambda st: np.interp(st, hc["step [-]"], hc["u_I [m]"]) - Y_SHOW)
    y_c = float(np.interp(t, hc["step [-]"], hc["u_I [m]"]))
    pts, cells, pd, cd = read_vtu(f)
    tri6 = [cc for cc in cells]
    tri = np.array([cc[:3] for cc in tri6])
    ux = -pd["displacement [m]"][:, 1] / y_c
    ax = axes[1][0]
    tp = ax.tripcolor(pts[:, 0], pts[:, 1], tri, ux, vmin=0, vmax=1, cmap="viridis", shading="gouraud")
    ax.set_title(f"continuum (fitted), y_I = {y_c * 1e3:.2g} mm: -u_y / y_I", fontsize=8)
    ax.set_aspect("equal")
    ax.set_ylim(-h - 0.2, 0.6)
    fig.colorbar(tp, ax=ax, shrink=0.7)
    ax = axes[1][1]
    eq = cd["eqps [-]"]
    tp = ax.tripcolor(pts[:, 0], pts[:, 1], tri, facecolors=np.log10(np.maximum(eq, 1e-8)), vmin=-6,
                      vmax=-1, cmap="magma")
    ys = cd["yield_state [-]"]
    cen = pts[tri].mean(axis=1)
    ax.plot(cen[ys == 4, 0], cen[ys == 4, 1], ".", color="cyan", ms=2, label="tension cut-off")
    ax.set_title(f"continuum: log10 eqps (plastic zone), y_I = {y_c * 1e3:.2g} mm; cyan: tension cut-off", fontsize=8)
    ax.set_aspect("equal")
    ax.set_ylim(-h - 0.2, 0.6)
    fig.colorbar(tp, ax=ax, shrink=0.7)
    plug_c = float(np.interp(Y_SHOW, hc["u_I [m]"], hc["A_plug [m^2/m]"]))
    areas = np.abs(np.cross(pts[tri[:, 1], :2] - pts[tri[:, 0], :2], pts[tri[:, 2], :2] - pts[tri[:, 0], :2])) / 2
    patterns.append(("continuum", y_c, float(areas[eq > 1e-6].sum()), plug_c, float(areas[eq > 1e-3].sum()),
                     float(areas[ys == 4].sum()), float(areas.sum())))
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "failure_patterns.png"), dpi=110)

# --- Summary ------------------------------------------------------------------
L = []
L.append("# Discrete versus continuum punch-through, and the back-analysis of c and phi\n")
L.append("Rerun: `validation/discrete_vs_continuum/run.sh` (discrete runs, continuum fit, plots, this file). "
         f"Wall time of the last rerun: {WALL:.0f} s on the shared 2-core machine (one simulation at a time).\n")
L.append("## Set-up\n")
L.append("- **Discrete**: the embedded default scene (demo keel, 10 m wide, freeze-bonded blocks, tau_cr = 50 kPa, "
         "sigma_cr = 100 kPa, mu = 0.3, porosity 0.38, indentor 2 m at 0.1 m/s) with stroke 0.05 m, at keel.depth = "
         + " and ".join(f"{h} m" for h in THICK) + ", ridge seeds 1 and 2 (`--set keel.depth=H --set ridge.seed=S`). "
         "F_I is tared at the end of settling.")
L.append("- **Continuum**: `scenes/continuum/punch_demo.toml` (same keel width, thickness, indentor width, buoyant "
         "weight (1 - n)(rho_w - rho_i) g with n = 0.38; rigid cover, rough indentor, free sides and bottom; tri6, "
         f"Mohr-Coulomb with psi = min(5 deg, phi) and tension cut-off 0.5 c). E = {fit['young [Pa]']:.3g} Pa matches "
         f"the discrete initial stiffness ({fit['discrete_initial_stiffness [N/m^2]']:.3g} N/m^2, mean of the two "
         "seeds at the demo thickness) by one elastic run. F_I tared at the end of the load stage, like the discrete one.")
L.append("")
L.append("## Peak loads and shear strength (Eq. 2.1, alpha = 0 plug, F_H = 0)\n")
L.append("| model | h [m] | seed | F_I^m [kN/m] | at y_I [mm] | tau [kPa] | plug A_plug [m^2/m] | failed bonds (tensile / shear) | residual F_I^r [kN/m] |")
L.append("|---|---|---|---|---|---|---|---|---|")
for h in THICK:
    for s in SEEDS:
        r = disc[(h, s)]
        a = r["a"]
        n = r["s"]["keel"]["porosity [-]"]
        L.append(f"| discrete | {h} | {s} | {a['peak_force [N/m]'] / 1e3:.1f} | {a['peak_y [m]'] * 1e3:.3f} | "
                 f"{tau_alpha0(a['peak_force [N/m]'], h, n) / 1e3:.2f} | {a['plug_area [m^2/m]']:.2f} | "
                 f"{a['failed_tensile [-]']} / {a['failed_shear [-]']} | {a['residual_force [N/m]'] / 1e3:.1f} |")
    c = cont[h]
    hc = history(c["dir"])
    ipk = int(np.argmax(c["F"]))
    f1 = float(np.interp(1e-3, c["u"], c["F"]))
    L.append(f"| continuum (fitted) | {h} | - | {c['peak'] / 1e3:.1f} ({f1 / 1e3:.1f} at 1 mm) | {c['u'][ipk] * 1e3:.2g} | "
             f"{tau_alpha0(c['peak'], h, 0.38) / 1e3:.2f} | {float(hc['A_plug [m^2/m]'][-1]):.2f} (end) | - | "
             f"{c['F'][-1] / 1e3:.1f} (end) |")
L.append("")
ca = cont[THICK[0]].get("analysis")
if ca:
    est = ca["eq_2_1"] if isinstance(ca["eq_2_1"], list) else ca["eq_2_1"].get("estimates", [])
    L.append("`rubble analyze` on the fitted continuum run (h = %g m; its F_I is not tared, so the peak includes the "
             "%.2f kN/m the indentor holds after the load stage): peak %.1f kN/m; " % (THICK[0], cont[THICK[0]]["tare"] / 1e3,
                                                                                   ca["peak_force [N/m]"] / 1e3)
             + "; ".join(f"{e['method']}: F_b = {e['buoyant_load [N/m]'] / 1e3:.2f} kN/m, tau = {e['tau [Pa]'] / 1e3:.2f} kPa" for e in est) + ".\n")
L.append("## Back-analysis\n")
L.append("Targets: the mean discrete peak at each thickness, " + ", ".join(
    f"{fit['target [N/m]'][str(h)] / 1e3:.1f} kN/m at h = {h} m" for h in THICK) + ". At fixed phi, c is found by the "
         "secant method so that the continuum peak matches the target at the demo thickness; the mismatch at the "
         "thicker keel then decides phi (secant on phi in [0, 40] deg if the ends bracket a root).\n")
for line in fit["log"]:
    L.append(f"    {line}")
L.append("")
L.append(f"Result: **c = {fit['c [Pa]'] / 1e3:.2f} kPa, phi = {fit['phi [deg]']:.3g} deg** "
         f"({'a root of the two-confinement system' if fit['bracketed'] else 'not a root: no phi in [0, 40] deg matches both thicknesses; the better end is taken'}). "
         f"Mismatch at h = {THICK[1]} m: {fit['mismatch_phi0 [N/m]'] / 1e3:+.2f} kN/m at phi = 0 and "
         f"{fit['mismatch_phi40 [N/m]'] / 1e3:+.2f} kN/m at phi = 40 deg.\n")
if "no_cutoff" in fit:
    nc = fit["no_cutoff"]
    bound = 2 * THICK[0] * fit["c [Pa]"]
    L.append(f"Sensitivity to the tension cut-off: the fitted c with phi = psi = 0 and no cut-off (Tresca) gives a "
             f"peak of {nc['peak'] / 1e3:.1f} kN/m at h = {THICK[0]} m (tared; the two-vertical-plane plug of Eq. 2.1 "
             f"needs 2 h c = {bound / 1e3:.1f} kN/m), Eq. 2.1 tau = {tau_alpha0(nc['peak'], THICK[0], 0.38) / 1e3:.2f} kPa "
             f"against c = {fit['c [Pa]'] / 1e3:.2f} kPa.\n")
L.append("| h [m] | c for phi = 0 [kPa] | c for phi = 40 deg [kPa] |")
L.append("|---|---|---|")
for h in THICK:
    L.append(f"| {h} | {fit['c_per_thickness [Pa]'][f'{h} m, 0 deg'] / 1e3:.2f} | {fit['c_per_thickness [Pa]'][f'{h} m, 40 deg'] / 1e3:.2f} |")
L.append("")
if patterns:
    L.append("## Failure zones at y_I = 5 mm (h = %g m)\n" % THICK[0])
    for p in patterns:
        if p[0] == "continuum":
            L.append(f"- continuum at y_I = {p[1] * 1e3:.2g} mm: plastic zone (eqps > 1e-6) {p[2]:.1f} of {p[6]:.0f} m^2/m, "
                     f"eqps > 1e-3 {p[4]:.2f} m^2/m, cells at the tension cut-off {p[5]:.1f} m^2/m; "
                     f"plug (ice area moving more than y_I / 2) {p[3]:.2f} m^2/m.")
        else:
            L.append(f"- discrete seed {p[0]}: {p[2]} failed bond points at y_I = {p[1] * 1e3:.2g} mm; plug "
                     f"(`rubble analyze`, at its plug_y) {p[3]:.2f} m^2/m of ice.")
    L.append("\n![failure patterns](failure_patterns.png)\n")
L.append("![load curves](load_curves.png)\n")
L.append("![fit](fit.png)\n")
disc_md = os.path.join(HERE, "discussion.md")
if os.path.exists(disc_md):
    L.append(open(disc_md).read())
open(os.path.join(HERE, "summary.md"), "w").write("\n".join(L) + "\n")
print("\n".join(L))
