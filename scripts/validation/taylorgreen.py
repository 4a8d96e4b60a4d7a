"""Taylor-Green vortex, periodic, Re = 100 (PySPH's error measures)."""
import math

import numpy as np

from .common import (OPT, Run, check, fmt, order_rows, pct, plt, run_status, save_figure,
                     variant_runs, wall_time)

TITLE = "Taylor-Green vortex (Re = 100, periodic, perturbed lattice)"
IMPLEMENTED = True
# The columns of this case's MLS-variants table that measure its error (smaller is better):
# the report's cross-case comparison of the variants reads them.
VARIANT_MEASURES = ("L1 velocity error", "decay rate error")
CASE = "cases/taylorgreen.toml"
RE, U = 100.0, 1.0
B = -8 * math.pi ** 2 / RE
T_END = 0.5
TARGET = 0.005
# Fast variant (25 x 25, to t = 0.2 s): measured L1 velocity error 0.94 % (this script, --quick;
# 7.1 % with the first case file: MLS viscous term, artificial viscosity 0.05, no shifting).
# Without viscosity the error at 0.2 s would be 1 - e^{0.2 b} = 14.6 %, without the shifting or
# with the artificial viscosity back it is several per cent; a broken periodic seam or MLS
# gradient gives errors of order one. The limit is twice the measured value.
QUICK_LIMIT = 0.02
# Variants at the first resolution: (label, overrides). The case file: normalised Morris
# operator, no artificial viscosity, shifting 3 (docs/formulation.md, Secs. 4 and 7).
VARIANTS = [("op mls", ["physics.viscous_operator=mls"]),
            ("op morris", ["physics.viscous_operator=morris"]),
            ("artificial viscosity 0.02", ["stabilisation.artificial_viscosity=0.02"]),
            ("artificial viscosity 0.05", ["stabilisation.artificial_viscosity=0.05"]),
            ("shifting 1", ["stabilisation.shifting=1"]),
            ("shifting 0", ["stabilisation.shifting=0"]),
            ("first case file (mls, av 0.05, no shifting)",
             ["physics.viscous_operator=mls", "stabilisation.artificial_viscosity=0.05",
              "stabilisation.shifting=0"])]


def resolutions():
    return [(25, 0.2)] if OPT.quick else [(50, T_END), (100, T_END), (200, T_END)]


def runs():
    out = []
    for k, (n, T) in enumerate(resolutions()):
        sets = [f"particles.spacing={1.0 / n:.10g}", f"time.end={T:g}"]
        out.append(Run("taylorgreen", f"n{n}", CASE, sets, n=n, T_end=T, variant="W-full"))
        if k == 0 and not OPT.quick:
            out += variant_runs("taylorgreen", f"n{n}", CASE, sets, n=n, T_end=T)
            for j, (lab, more) in enumerate(VARIANTS):
                out.append(Run("taylorgreen", f"n{n}-v{j}", CASE, sets + more, n=n, T_end=T,
                               variant=lab))
            # The record of the first set-up, without background pressure (the absolute
            # pressure negative in half the box): it stopped at t = 0.40 s at 100 x 100.
            out.append(Run("taylorgreen", f"n{n}-pb0", CASE, sets + ["fluid[0].background_pressure=0"],
                           n=n, T_end=T, variant="W-full, background 0"))
        if n == 100 and not OPT.quick:  # is the background still needed with the shifting?
            out.append(Run("taylorgreen", f"n{n}-pb0", CASE, sets + ["fluid[0].background_pressure=0"],
                           n=n, T_end=T, variant="W-full, background 0"))
    return out


def exact_velocity(x, y, t):
    e = U * math.exp(B * t)
    return (-e * np.cos(2 * np.pi * x) * np.sin(2 * np.pi * y),
            e * np.sin(2 * np.pi * x) * np.cos(2 * np.pi * y))


def l1_velocity(x, y, u, v, t):
    """PySPH's l1 = mean(| |u| - |u_e| |) / mean(|u_e|) over the particles at (x, y) with
    velocity (u, v) at time t. scripts/bench-peers applies it to PySPH's output too."""
    ue, ve = exact_velocity(x, y, t)
    se = np.hypot(ue, ve)
    return float(np.mean(np.abs(np.hypot(u, v) - se)) / np.mean(se))


def l1(run):
    """l1_velocity at the end frame, and that frame's time."""
    tf, d = run.frame_at(run.meta["T_end"])
    x, y = d["points"][:, 0], d["points"][:, 1]
    return l1_velocity(x, y, d["velocity"][:, 0], d["velocity"][:, 1], tf), tf


def decay(run):
    """Decay rate of the largest speed: least-squares slope of ln max|u| over the CSV rows."""
    c = run.csv()
    return float(np.polyfit(c["time"], np.log(c["max_speed"]), 1)[0])


def disorder(run):
    """Largest relative drift of the total volume sum m / rho (CSV) and the smallest distance
    between two particles at the last frame, over dx."""
    from scipy.spatial import cKDTree
    c = run.csv()
    drift = float(np.max(np.abs(c["volume_fluid"] - c["volume_fluid"][0])) / c["volume_fluid"][0])
    fr = run.frames()
    _, d = run.frame_at(fr[-1][0])
    x = np.mod(d["points"][:, :2], 1.0)
    dd, _ = cKDTree(x, boxsize=1.0 + 1e-12).query(x, k=2)
    return drift, float(dd[:, 1].min()) * run.meta["n"]


def analyse(rs, figdir):
    main = sorted([r for r in rs if r.meta["variant"] == "W-full"], key=lambda r: r.meta["n"])
    rows, err = [], {}
    for r in main:
        s = r.summary()
        e, tf = l1(r)
        b = decay(r)
        err[r.meta["n"]] = (e, abs(b - B) / abs(B))
        dv, nn = disorder(r)
        rows.append([f"{r.meta['n']} x {r.meta['n']}", fmt(s["fluid_particles"]), f"{tf:g}", pct(e),
                     fmt(b, 4), fmt(B, 4), pct(err[r.meta["n"]][1]), pct(dv), fmt(nn, 3),
                     run_status(s), wall_time(s)])
    ns = [r.meta["n"] for r in main]
    ok = {r.meta["n"]: r.ok() for r in main}  # a run that stopped has no error at t = 0.5 s
    orders = order_rows(err, [(a, b) for a, b in zip(ns, ns[1:]) if ok[a] and ok[b]],
                        lambda a, b: b / a)
    var_rows = []
    for r in rs:
        if r.meta["n"] == ns[0] or r.meta["variant"].endswith("background 0"):
            c = r.csv()
            ke = c["kinetic_energy"][-1] / c["kinetic_energy"][0] / math.exp(2 * B * c["time"][-1])
            s = r.summary()
            dv, nn = disorder(r)
            var_rows.append([r.meta["variant"], f"{r.meta['n']} x {r.meta['n']}", pct(l1(r)[0]),
                             pct(abs(decay(r) - B) / abs(B)), fmt(ke, 3), pct(dv), fmt(nn, 3),
                             run_status(s), wall_time(s)])
    p = plt()
    fig, (a1, a2) = p.subplots(1, 2, figsize=(10, 4))
    tt = np.linspace(0, max(r.meta["T_end"] for r in main), 100)
    a1.plot(tt, U * np.exp(B * tt), "k-", lw=2, label="exact U e^{bt}")
    for r in main:
        c = r.csv()
        a1.plot(c["time"], c["max_speed"], label=f"{r.meta['n']} x {r.meta['n']}")
    a1.set_xlabel("t [s]")
    a1.set_ylabel("max |u| [m/s]")
    a1.legend(fontsize=8)
    a1.grid(alpha=0.3)
    fin = main[-1]
    tf, d = fin.frame_at(fin.meta["T_end"])
    x, y = d["points"][:, 0], d["points"][:, 1]
    ue, ve = exact_velocity(x, y, tf)
    sc = a2.scatter(x, y, c=np.hypot(d["velocity"][:, 0], d["velocity"][:, 1]) - np.hypot(ue, ve),
                    s=1, cmap="coolwarm")
    fig.colorbar(sc, ax=a2, label="|u| - |u_exact| [m/s]")
    a2.set_aspect("equal")
    a2.set_title(f"t = {tf:g} s, {fin.meta['n']} x {fin.meta['n']}", fontsize=9)
    figname = save_figure(fig, figdir, "taylorgreen")
    targets, checks = [], []
    if OPT.quick:
        e = err[ns[0]][0]
        checks.append(check("L1 velocity error", e, QUICK_LIMIT))
    elif 100 in err:
        r100 = next(r for r in main if r.meta["n"] == 100)
        e = err[100][0] if r100.ok() else float("inf")
        targets.append(dict(what="L1 velocity error at t = 0.5 s, 100 x 100",
                            value=pct(e) if r100.ok() else f"the run stopped at t = {r100.reached():.3g} s",
                            target="< 0.5 %", met=e < TARGET,
                            note="" if e < TARGET else (f"missed by {pct(e - TARGET)} (absolute)"
                                                        if r100.ok() else "no result at t = 0.5 s")))
        checks.append(check("L1 velocity error at 100 x 100", e, TARGET))
    setup = ("Periodic unit square, U = 1 m/s, rho0 = 1, mu = 0.01 Pa s (Re = 100), c0 = 10 m/s, "
             "gamma = 7, background pressure 1 Pa, lattice jittered by up to 0.1 dx "
             "(`particles.jitter`), exact velocity and pressure at the particles from the region's "
             "expressions; stabilised mode without the tension clip (no free surface) and without "
             "the artificial viscosity, normalised Morris viscous operator, particle shifting "
             "A = 3 (docs/formulation.md, Secs. 4 and 7). Errors as PySPH's taylor_green.py: "
             "L1 = mean(| |u| - |u_e| |) / mean(|u_e|) over the particles at the frame t = 0.5 s; decay "
             "rate: least-squares slope of ln max|u| over the CSV rows (every 5 ms), against "
             f"b = -8 pi^2 / Re = {B:.4f} 1/s. Case file `{CASE}`.")
    pb0 = [r for r in rs if r.meta["variant"].endswith("background 0")]
    byvar = {r.meta["variant"]: r for r in rs if r.meta["n"] == ns[0]}

    def said(lab):
        r = byvar.get(lab)
        if r is None:
            return f"'{lab}' not run"
        dv, nn = disorder(r)
        return (f"'{lab}': reached t = {r.reached():.3g} s, exit {r.summary()['exit_code']}, "
                f"L1 {pct(l1(r)[0])}, volume drift {pct(dv)}, closest pair {nn:.3g} dx")

    h0 = 1.3 / ns[0]
    notes = ["Why the first set-up (MLS viscous term, artificial viscosity 0.05, no shifting) "
             "blew up at 100 x 100: the particles move with the flow and the hyperbolic stagnation "
             "points string them out (column 'closest pair / dx'); the nodal quadrature then lets "
             "the total volume sum m / rho drift (column 'volume drift'), which lowers the mean "
             "pressure by rho0 c0^2 times the drift (1 Pa per 1 % here) below the 1 Pa background, "
             "and the negative absolute pressure collapses the strings into clumps "
             "(docs/formulation.md, Sec. 7). At " + f"{ns[0]} x {ns[0]}: " + "; ".join(
                 said(l) for l in ["first case file (mls, av 0.05, no shifting)", "shifting 0",
                                   "shifting 1", "W-full"])
             + " (W-full: the case file, shifting 3). The viscous operator does not change this "
             "(rows 'op mls', 'op morris'); the shifting does.",
             "The pairwise artificial viscosity adds a numerical viscosity of order alpha c0 h / 8 "
             f"(Monaghan 1992): at alpha = 0.05 and {ns[0]} x {ns[0]}, "
             f"{0.05 * 10.0 * h0 / 8:.2g} m2/s, {100 * 0.05 * 10.0 * h0 / 8 / (U / RE):.0f} % of "
             f"nu = {U / RE:g} m2/s. Measured: " + "; ".join(
                 said(l) for l in ["artificial viscosity 0.05", "artificial viscosity 0.02",
                                   "W-full"])
             + " (W-full: alpha = 0). The physical viscosity damps the interlayer modes here, so "
             "the case file sets alpha = 0.",
             "The case was first run without a background pressure (rows 'background 0': "
             + "; ".join(f"{r.meta['n']} x {r.meta['n']} reached t = {r.reached():.3g} s, exit "
                         f"{r.summary()['exit_code']}" for r in pb0)
             + "); at 100 x 100 it stopped itself in the report of commit ec141f5. The case "
             "file sets 1 Pa, twice the largest |p| of the vortex, so that the absolute pressure "
             "stays positive. With the shifting the background is no longer what keeps the run "
             "alive: " + said("W-full, background 0") + ", against " + said("W-full")
             + "; at 100 x 100: " + "; ".join(
                 f"background {lab}: L1 {pct(l1(r)[0])}, exit {r.summary()['exit_code']}"
                 for lab, r in (("1 Pa", next((x for x in main if x.meta["n"] == 100), None)),
                                ("0", next((x for x in pb0 if x.meta["n"] == 100), None)))
                 if r is not None)
             + ". The case file keeps 1 Pa, the set-up the target was measured with"
             + ("; background 0 gave the lower error at every resolution run, which makes it a "
                "candidate for the case file (to be confirmed at 200 x 200 and on longer runs)."
                if pb0 and all(l1(r)[0] < l1(next(x for x in main if x.meta["n"] == r.meta["n"]))[0]
                               for r in pb0 if any(x.meta["n"] == r.meta["n"] for x in main))
                else ".")]
    return dict(setup=setup, figures=[figname],
                tables=[dict(title="Errors",
                             columns=["lattice", "particles", "frame t [s]", "L1 velocity error",
                                      "decay rate [1/s]", "exact", "decay rate error",
                                      "volume drift (max)", "closest pair / dx (last frame)", "run",
                                      "wall time [s]"], rows=rows),
                        dict(title="Observed order", columns=["lattice", "L1 error", "decay rate error"],
                             rows=orders),
                        dict(title=f"Variants at {ns[0]} x {ns[0]} (MLS variants, viscous operator, "
                                   "artificial viscosity, shifting; each changes the case file in "
                                   "the one named setting)",
                             columns=["variant", "lattice", "L1 velocity error", "decay rate error",
                                      "KE(t_end) / exact", "volume drift (max)",
                                      "closest pair / dx (last frame)", "run", "wall time [s]"],
                             rows=var_rows)],
                targets=targets, checks=checks, notes=notes,
                ran=", ".join(f"{r.meta['n']} x {r.meta['n']} to t = {r.reached():g} s" for r in main))
