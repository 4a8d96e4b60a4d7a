"""Rayleigh-Taylor instability (Hu & Adams 2007 / Grenier et al. 2009 set-up): bubble and spike
positions at three resolutions (no published positions at hand: self-convergence only)."""
import math
import os
import tomllib

import numpy as np

from .common import (OPT, ROOT, Run, check, fmt, observed_order, plt, run_status, save_figure,
                     variant_runs, variants, wall_time)

TITLE = "Rayleigh-Taylor instability (density ratio 1.8, Re = 420)"
IMPLEMENTED = True
# The columns of this case's MLS-variants table that measure its error (smaller is better):
# the report's cross-case comparison of the variants reads them.
VARIANT_MEASURES = ("difference",)
CASE = "cases/rayleightaylor.toml"
T_END = 15.0
A0 = 0.15  # initial amplitude of the interface y = 1 - A0 sin(2 pi x)
# Linear growth rate of the viscous instability (Chandrasekhar's dispersion relation, equal nu,
# its usual approximation sigma = sqrt(A k g + nu^2 k^4) - nu k^2): Atwood A = 0.8 / 2.8, k = 2 pi,
# g = 1, nu = 2 / 420.
ATWOOD, K, G, NU = 0.8 / 2.8, 2 * math.pi, 1.0, 2.0 / 420.0
SIGMA = math.sqrt(ATWOOD * K * G + NU ** 2 * K ** 4) - NU * K ** 2
# Fast variant (dx = 1/25, to t = 3): the spike must have fallen by more than the initial
# amplitude below its start (y = 1 - A0). Linear theory grows the amplitude by e^{sigma t} = 33
# by then, so a working solver passes with a wide margin (nonlinear saturation slows it, it does
# not stop it); a solver whose fluids do not move under gravity, or do not feel each other,
# fails. Measured: see the quick report. And the particles must still fill the box (mean height
# of the fluid at t = 3 above 0.99): measured 0.999 with the case's density re-initialisation,
# 0.958 without it, when the pile-up at the floor has begun (scripts/density-reinit-study).
QUICK_T, QUICK_DROP, QUICK_FILLED = 3.0, A0, 0.99


def reinit_interval():
    """The case file's stabilisation.density_reinit_interval (0 when it has none)."""
    with open(os.path.join(ROOT, CASE), "rb") as f:
        return tomllib.load(f).get("stabilisation", {}).get("density_reinit_interval", 0)


def resolutions():
    # dx = 1/100 to t = 15 takes about 70 min on the two cores (dx = 1/50: 16 min on one)
    return [(25, QUICK_T)] if OPT.quick else [(25, T_END), (50, T_END), (100, T_END)]


def runs():
    out = [Run("rayleightaylor", f"n{n}", CASE, [f"particles.spacing={1.0 / n:.10g}",
                                                  f"time.end={T:g}"], n=n, T_end=T, variant="")
           for n, T in resolutions()]
    if not OPT.quick:  # the MLS variants at the coarsest resolution; the re-initialisation's share
        n, T = resolutions()[0]
        out += variant_runs("rayleightaylor", f"n{n}", CASE, [f"particles.spacing={1.0 / n:.10g}",
                                                               f"time.end={T:g}"], n=n, T_end=T)
        out.append(Run("rayleightaylor", f"n{n}-noreinit", CASE,
                       [f"particles.spacing={1.0 / n:.10g}", f"time.end={T:g}",
                        "stabilisation.density_reinit_interval=0"], n=n, T_end=T,
                       variant="no density re-initialisation"))
    return out


def mean_height(run):
    """Mean y of all fluid particles at the last frame: the box is full, so 1 while the particles
    fill it; less where they pile up at the floor and leave the top empty."""
    _, d = run.frame_at(run.frames()[-1][0])
    return float(np.mean(d["points"][:, 1]))


def tips(run):
    """(t, bubble, spike) at every frame: the highest light particle and the lowest heavy one."""
    out = []
    for t, _ in run.frames():
        _, d = run.frame_at(t)
        y, f = d["points"][:, 1], d["fluid"].astype(int).ravel()
        out.append((t, float(y[f == 0].max()), float(y[f == 1].min())))
    return np.array(out)


def tips_at(a, t):
    """(bubble, spike) of a tips() array at the frame nearest t."""
    return a[np.argmin(np.abs(a[:, 0] - t)), 1:]


def analyse(rs, figdir):
    main = sorted([r for r in rs if not r.meta["variant"]], key=lambda r: r.meta["n"])
    mls = {lab for lab, _, _ in variants()}
    rows, tp = [], {}
    for r in sorted(rs, key=lambda r: (r.meta["variant"], r.meta["n"])):
        s = r.summary()
        key = r.meta["variant"] or r.meta["n"]
        tp[key] = a = tips(r)
        if r.meta["variant"] in mls:  # in the variants' own table below
            continue
        rows.append([f"1/{r.meta['n']}" + (f", {r.meta['variant']}" if r.meta["variant"] else ""),
                     fmt(s["fluid_particles"]), f"{r.reached():.4g}"]
                    + ["{:.3f} / {:.3f}".format(*tips_at(a, t)) if t <= r.reached() + 1e-9 else "—"
                       for t in (1, 3, 5, 10, 15)]
                    + [f"{mean_height(r):.3f}", fmt(s["wall_corrections"]), run_status(s),
                       wall_time(s)])
    ns = [r.meta["n"] for r in main]
    conv = []
    if len(ns) >= 3:
        for t in (3.0, 5.0):
            vals = [tips_at(tp[n], t) for n in ns[:3]]
            for k, lab in ((0, "bubble"), (1, "spike")):
                d1, d2 = abs(vals[0][k] - vals[1][k]), abs(vals[1][k] - vals[2][k])
                conv.append([f"{t:g}", lab, fmt(d1), fmt(d2), fmt(observed_order(d1, d2))])
    # The MLS variants at the coarsest resolution (the case file's W-full is the main run there),
    # against the finest W-full run: the tips at t = 3 and 5, the times the self-convergence
    # table measures.
    var_rows = []
    if ns and len(ns) >= 3:
        fine = tp[ns[-1]]
        for lab, _, _ in variants():
            r = next((r for r in rs if r.meta["n"] == ns[0] and
                      (r.meta["variant"] or "W-full") == lab), None)
            if r is None:
                continue
            a = tp[r.meta["variant"] or r.meta["n"]]
            d = [abs(tips_at(a, t)[k] - tips_at(fine, t)[k]) for t in (3.0, 5.0)
                 for k in (0, 1) if t <= r.reached() + 1e-9]
            var_rows.append([lab, f"1/{ns[0]}"]
                            + ["{:.3f} / {:.3f}".format(*tips_at(a, t))
                               if t <= r.reached() + 1e-9 else "—" for t in (3.0, 5.0)]
                            + [fmt(float(np.mean(d))) if len(d) == 4 else "—",
                               f"{mean_height(r):.3f}", run_status(r.summary()),
                               wall_time(r.summary())])
    p = plt()
    fig, ax = p.subplots(figsize=(7, 4.5))
    for n in ns:
        a = tp[n]
        l, = ax.plot(a[:, 0], a[:, 1], "-", label=f"bubble, dx = 1/{n}")
        ax.plot(a[:, 0], a[:, 2], "--", color=l.get_color(), label=f"spike, dx = 1/{n}")
    ax.set_xlabel("t")
    ax.set_ylabel("y")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    figname = save_figure(fig, figdir, "rayleightaylor")
    checks, targets = [], []
    if not OPT.quick and main:
        worst = min(main, key=mean_height)
        h = mean_height(worst) if all(r.ok() for r in main) else 0.0
        targets.append(dict(what="the particles fill the box to t = 15 (mean height of the fluid "
                                 "at the end, 1 when filled) at every resolution run",
                            value=f"{h:.3f} (dx = 1/{worst.meta['n']})", target="> 0.95",
                            met=h > 0.95, note="" if h > 0.95 else "the fluid piles up at the floor"))
        checks.append(check("mean fluid height at the end", h, 0.95, ok=h > 0.95))
    if OPT.quick:
        a = tp[ns[0]]
        drop = (1 - A0) - a[-1, 2]
        checks.append(check(f"spike descent below its start by t = {QUICK_T:g}", drop, QUICK_DROP,
                            ok=drop > QUICK_DROP and main[0].ok()))
        h = mean_height(main[0])
        checks.append(check(f"mean fluid height at t = {QUICK_T:g} (box filled)", h,
                            QUICK_FILLED, ok=h > QUICK_FILLED))
    setup = ("Closed box [0, 1] x [0, 2] with no-slip walls, heavy fluid rho = 1.8 above "
             f"y = 1 - {A0:g} sin(2 pi x), light fluid rho = 1 below, g = 1 downwards, "
             f"nu = {NU:.4g} in both (Re = 420 with Vmax = sqrt(0.5 Ly g)), c0 = 10, background "
             "pressure 1, hydrostatic initial pressure through both layers, normalised Morris "
             "viscous operator, no artificial viscosity, no tension clip, the density "
             f"re-initialised from the kernel number density every {reinit_interval()} steps. "
             "Bubble: the highest "
             "light particle; spike: the lowest heavy particle, at the HDF5 frames (every 0.5). "
             f"Linear growth rate sqrt(A k g + nu^2 k^4) - nu k^2 = {SIGMA:.3g}. Case file "
             f"`{CASE}`.")
    return dict(setup=setup, figures=[figname],
                tables=[dict(title="Bubble / spike height",
                             columns=["dx", "fluid particles", "reached t"]
                             + [f"t = {t}" for t in (1, 3, 5, 10, 15)]
                             + ["mean y of the fluid (end; 1 = box filled)", "wall corrections",
                                "run", "wall time [s]"],
                             rows=rows),
                        dict(title="Self-convergence (differences between successive resolutions)",
                             columns=["t", "tip", "1/25 - 1/50", "1/50 - 1/100", "observed order"],
                             rows=conv),
                        dict(title=f"MLS variants at dx = 1/{ns[0] if ns else 25} (difference: "
                                   "mean over the bubble and the spike at t = 3 and 5 of "
                                   "abs(y - y of the finest W-full run))",
                             columns=["variant", "dx", "t = 3 bubble / spike",
                                      "t = 5 bubble / spike", "difference",
                                      "mean y of the fluid (end)", "run", "wall time [s]"],
                             rows=var_rows)],
                targets=targets, checks=checks,
                notes=["No published bubble or spike positions were at hand "
                       "(analytic-benchmarks.md of the reference data), so the comparison is the "
                       "self-convergence of the three resolutions only."]
                + [f"The density is re-initialised from the particles' kernel number density every "
                   f"{reinit_interval()} steps (Hu & Adams 2006; docs/formulation.md, Sec. 7): "
                   + ", ".join(f"{fmt(r.summary().get('density_reinits', 0))} times at dx = "
                               f"1/{r.meta['n']}" for r in main) + "."]
                + [f"dx = 1/{r.meta['n']}{', ' + r.meta['variant'] if r.meta['variant'] else ''}: "
                   f"at the end the mean height of the fluid particles is {mean_height(r):.3f} (the "
                   f"full box gives 1) with {fmt(r.summary()['wall_corrections'])} wall "
                   "corrections, while the volume sum m / rho stays near the box's area: the "
                   "particles pile up at the floor at constant density and leave the top of the "
                   "box empty, so the run is not a solution of the problem after the spike "
                   "reaches the floor. Nothing in (8) and (10) ties the density to how the "
                   "particles are packed; the re-initialisation does."
                   for r in rs if mean_height(r) < 0.95],
                ran=", ".join(f"dx = 1/{r.meta['n']} to t = {r.reached():g}" for r in main))
