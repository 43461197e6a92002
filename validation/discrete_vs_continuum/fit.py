#!/usr/bin/python3
"""Continuum side of the discrete-versus-continuum comparison: calibrates the
continuum modulus to the discrete keel's initial stiffness, back-analyses c
and phi so that the continuum peak load matches the discrete peaks at two
keel thicknesses, and runs the fitted model over the full stroke.

    fit.py RUBBLE OUT

OUT/discrete/h<H>_s<SEED>/ are the discrete runs (run.sh makes them); writes
OUT/continuum/... (the runs) and OUT/fit.json.

Loads are compared tared as the discrete record is (F_I from the end of
settling, docs/output.md): the continuum F_I minus its value at the end of
the load stage (the buoyant load the indentor holds before it moves).
"""
import csv
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SCENE = os.path.join(ROOT, "scenes/continuum/punch_demo.toml")
GEO = os.path.join(ROOT, "scenes/continuum/punch_demo.geo")
THICKNESSES = [2.5, 3.5]   # m: the demo keel and a thicker one (more confinement)
SEEDS = [1, 2]             # ridge geometries
PSI_MAX = 5.0              # deg: dilation angle min(5, phi)
CUTOFF_RATIO = 0.5         # tension cut-off sigma_t = 0.5 c
FIT_STROKE, FIT_STEPS = 0.001, 10  # m: the plateau is reached by 0.7 mm


def geo_for(out, h):
    text = open(GEO).read().replace("h = 2.5;", f"h = {h};")
    path = os.path.join(out, f"punch_demo_h{h}.geo")
    with open(path, "w") as f:
        f.write(text)
    return path


def run_continuum(rubble, out, name, h, c, phi, young, stroke, steps, vtk=False):
    d = os.path.join(out, "continuum", name)
    psi = min(PSI_MAX, phi)
    sets = [f"mesh.file={geo_for(out, h)}",
            f"materials.rubble.cohesion={c}", f"materials.rubble.friction_angle={phi}",
            f"materials.rubble.dilation_angle={psi}",
            f"materials.rubble.tension_cutoff={CUTOFF_RATIO * c}",
            f"materials.rubble.young={young}",
            f"boundaries.indentor.displacement=[0.0,{-stroke}]",
            f"continuum.steps={steps}", f"continuum.rubble_thickness={h}",
            f"output.vtk={'true' if vtk else 'false'}"]
    cmd = [rubble, "run", SCENE, "--out", d, "-q"]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        # Once more with 4x the steps (a step that needs more than
        # max_cuts halvings).
        i = cmd.index(f"continuum.steps={steps}")
        cmd[i] = f"continuum.steps={4 * steps}"
        r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {r.stdout}{r.stderr}")
    rows = list(csv.DictReader(l for l in open(os.path.join(d, "history.csv")) if not l.startswith("#")))
    stage = [float(x["stage [-]"]) for x in rows]
    u = [float(x["u_I [m]"]) for x in rows]
    f = [float(x["F_I [N/m]"]) for x in rows]
    i0 = max(i for i in range(len(rows)) if stage[i] == 0)
    tare = f[i0]
    ft = [fi - tare for fi in f[i0:]]
    summ = json.load(open(os.path.join(d, "summary.json")))
    return {"dir": d, "u": u[i0:], "F": ft, "peak": max(ft), "tare": tare,
            "steps": summ["steps"], "cuts": summ["step_cuts"],
            "newton": summ["newton_iterations"], "wall": summ["wall_time [s]"]}


def discrete_peaks(out):
    res = {}
    for h in THICKNESSES:
        for s in SEEDS:
            d = os.path.join(out, "discrete", f"h{h}_s{s}")
            a = json.load(open(os.path.join(d, "analysis.json")))
            res[(h, s)] = a
    return res


def secant(fun, x0, x1, tol, lo, hi, maxit=8):
    """Root of fun by the secant method, kept in [lo, hi]."""
    f0, f1 = fun(x0), fun(x1)
    for _ in range(maxit):
        if abs(f1) <= tol or f1 == f0:
            break
        x2 = min(hi, max(lo, x1 - f1 * (x1 - x0) / (f1 - f0)))
        x0, f0, x1 = x1, f1, x2
        f1 = fun(x1)
    return x1, f1


def main():
    global CUTOFF_RATIO
    rubble, out = sys.argv[1], os.path.abspath(sys.argv[2])
    os.makedirs(os.path.join(out, "continuum"), exist_ok=True)
    disc = discrete_peaks(out)
    target = {h: sum(disc[(h, s)]["peak_force [N/m]"] for s in SEEDS) / len(SEEDS)
              for h in THICKNESSES}
    k_disc = sum(disc[(THICKNESSES[0], s)]["initial_stiffness [N/m^2]"] for s in SEEDS) / len(SEEDS)
    log = []

    # 1. The modulus: an elastic run (strength far above the loads) at
    # E0 = 20 MPa over 0.1 mm; the response is linear in E.
    e0 = 20e6
    el = run_continuum(rubble, out, "elastic", THICKNESSES[0], 1e9, 30.0, e0, 1e-4, 1)
    k_cont = el["F"][-1] / el["u"][-1]
    young = e0 * k_disc / k_cont
    log.append(f"modulus: discrete initial stiffness {k_disc:.4g} N/m^2, continuum "
               f"{k_cont:.4g} N/m^2 at E = {e0:.3g} Pa -> E = {young:.4g} Pa")

    runs = []

    def peak(h, c, phi):
        r = run_continuum(rubble, out, f"fit_{len(runs):03d}", h, c, phi, young,
                          FIT_STROKE, FIT_STEPS)
        runs.append({"h [m]": h, "c [Pa]": c, "phi [deg]": phi, "peak [N/m]": r["peak"],
                     "newton": r["newton"], "steps": r["steps"], "cuts": r["cuts"]})
        log.append(f"  h = {h} m, c = {c:.5g} Pa, phi = {phi:.4g} deg: peak {r['peak']:.6g} N/m "
                   f"({r['steps']} steps, {r['cuts']} cuts, {r['newton']} Newton iterations)")
        return r["peak"]

    h1, h2 = THICKNESSES
    c_at = {}  # (h, phi) -> c matching the discrete peak at h

    def c_fit(h, phi):
        # Peak at h = target: secant on c (the peak is close to linear in c).
        if (h, phi) not in c_at:
            # Start from tau = F / (2 h), or from the other thickness's c at
            # this phi scaled by F / h (closer: low-c runs at high phi are
            # the slow ones).
            c0 = max(500.0, target[h] / (2 * h))
            if (h1, phi) in c_at and h != h1:
                c0 = c_at[(h1, phi)] * (target[h] / h) / (target[h1] / h1)
            c_at[(h, phi)], _ = secant(lambda c: peak(h, c, phi) - target[h], c0, 0.95 * c0,
                                       2e-3 * target[h], 1.0, 1e6)
        return c_at[(h, phi)]

    last = {}

    def mismatch(phi):
        c = c_fit(h1, phi)
        last[phi] = peak(h2, c, phi) - target[h2]
        return last[phi]

    # 2. The two-confinement system: c from h1 at given phi, then the secant
    # on phi of the mismatch at h2, if phi in [0, 40] deg brackets it.
    m_lo, m_hi = mismatch(0.0), mismatch(40.0)
    bracketed = m_lo * m_hi < 0
    if bracketed:
        phi, m = secant(mismatch, 0.0, 40.0, 5e-3 * target[h2], 0.0, 50.0, maxit=4)
    else:
        phi, m = (0.0, m_lo) if abs(m_lo) < abs(m_hi) else (40.0, m_hi)
    c = c_fit(h1, phi)
    log.append(f"fit: c = {c:.5g} Pa, phi = {phi:.4g} deg (mismatch at h = {h2} m: {m:.4g} N/m; "
               f"{'bracketed' if bracketed else 'NOT bracketed in [0, 40] deg: the better end taken'})")
    # The cohesion each thickness needs on its own, at phi = 0 and 40 deg.
    per_h = {f"{h} m, {p:g} deg": c_fit(h, p) for h in THICKNESSES for p in (0.0, 40.0)}
    log.append("c matching each thickness alone: " +
               ", ".join(f"{k}: {v:.5g} Pa" for k, v in per_h.items()))

    # 3. The fitted model over the full stroke at both thicknesses (VTK for
    # the plastic zone).
    final = {}
    for h in THICKNESSES:
        r = run_continuum(rubble, out, f"fitted_h{h}", h, c, phi, young, 0.05, 50, vtk=True)
        final[str(h)] = {k: r[k] for k in ("dir", "u", "F", "peak", "tare", "steps", "cuts",
                                            "newton", "wall")}
    # 4. Sensitivity: the fitted c without the tension cut-off (phi = psi =
    # 0: Tresca, which has no apex) at h1.
    saved, CUTOFF_RATIO = CUTOFF_RATIO, 1e7 / c
    nc = run_continuum(rubble, out, "no_cutoff", h1, c, 0.0, young, FIT_STROKE, FIT_STEPS)
    CUTOFF_RATIO = saved
    log.append(f"no cut-off (phi = psi = 0, c = {c:.5g} Pa, h = {h1} m): peak {nc['peak']:.6g} N/m")
    json.dump({"no_cutoff": {"peak": nc["peak"], "dir": nc["dir"]},
               "target [N/m]": {str(h): target[h] for h in THICKNESSES},
               "discrete_initial_stiffness [N/m^2]": k_disc,
               "young [Pa]": young, "c [Pa]": c, "phi [deg]": phi,
               "psi [deg]": min(PSI_MAX, phi), "tension_cutoff [Pa]": CUTOFF_RATIO * c,
               "bracketed": bracketed, "mismatch_h2 [N/m]": m,
               "mismatch_phi0 [N/m]": m_lo, "mismatch_phi40 [N/m]": m_hi,
               "c_per_thickness [Pa]": per_h,
               "fit_runs": runs, "final": final, "log": log},
              open(os.path.join(out, "fit.json"), "w"), indent=1)
    print("\n".join(log))


if __name__ == "__main__":
    main()
