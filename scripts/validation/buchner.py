"""Buchner (2002) / Marrone et al. (2011) dam break: wall pressure at sensor P1."""
import math

import numpy as np

from .common import (OPT, Run, check, fmt, pct, plt, read_reference, run_status, save_figure,
                     target_below, variant_rows, variant_runs, wall_time)

TITLE = "Wall pressure at P1 (Buchner 2002, Marrone et al. 2011)"
IMPLEMENTED = True
CASE = "cases/buchner.toml"
H, G, RHO = 0.6, 9.81, 1000.0
TS = math.sqrt(G / H)          # t* = t sqrt(g/H)
IMPACT = (2.0, 4.0)            # t* window of the first impact on the downstream wall
TARGET_T, TARGET_P = 0.05, 0.20
# Fast variant (H/dx = 15, to t* = 4): measured impact peak time error 3.5 % and value error
# 29 % (this script, --quick). A sensor that reads nothing, or a blown-up wall pressure, is off
# by 100 % or more; the limits are twice the measured values.
QUICK_LIMIT_T, QUICK_LIMIT_P = 0.07, 0.58


def resolutions():
    return [(15, 4.0)] if OPT.quick else [(20, 7.3), (40, 7.3), (80, 7.3)]


def runs():
    out = []
    for k, (n, T) in enumerate(resolutions()):
        sets = [f"particles.spacing={H / n:.10g}", f"time.end={T / TS:.6g}"]
        out.append(Run("buchner", f"n{n}", CASE, sets, n=n, T_end=T, variant="W-full"))
        if k == 0 and not OPT.quick:
            out += variant_runs("buchner", f"n{n}", CASE, sets, n=n, T_end=T)
    return out


def signal(run):
    c = run.csv()
    return c["time"] * TS, c["p_P1"] / (RHO * G * H)


def peak(t, p):
    sel = (t >= IMPACT[0]) & (t <= IMPACT[1])
    k = np.argmax(np.where(sel, p, -np.inf))
    return float(t[k]), float(p[k])


def errors(run, ref):
    te, pe = peak(ref["time"], ref["P1"])
    ts, ps = peak(*signal(run))
    return abs(ts - te) / te, abs(ps - pe) / pe, ts, ps, te, pe


def analyse(rs, figdir):
    ref, ref_path = read_reference("buchner2002_pressure_P1_trixiparticles.csv")
    main = sorted([r for r in rs if r.meta["variant"] == "W-full"], key=lambda r: r.meta["n"])
    rows, err = [], {}
    for r in main:
        s = r.summary()
        et, ep, ts, ps, te, pe = errors(r, ref)
        err[r.meta["n"]] = (et, ep)
        rows.append([fmt(r.meta["n"]), fmt(s["fluid_particles"]), fmt(s["particles"]),
                     f"{r.reached() * TS:.2f}", fmt(ts, 4), fmt(te, 4), pct(et), fmt(ps, 3), fmt(pe, 3),
                     pct(ep), run_status(s), wall_time(s)])
    ns = [r.meta["n"] for r in main]
    var_rows = variant_rows([r for r in rs if r.meta["n"] == ns[0]], "n",
                            lambda r: [pct(e) for e in errors(r, ref)[:2]])
    p = plt()
    fig, ax = p.subplots(figsize=(8, 4.5))
    ax.plot(ref["time"], ref["P1"], "k.", ms=4, label="Buchner (2002), experiment")
    for r in main:
        ax.plot(*signal(r), lw=0.8, label=f"mlsph H/dx = {r.meta['n']}")
    ax.axvspan(*IMPACT, color="0.9", zorder=0, label="impact window (peak)")
    ax.set_xlim(0, max(r.meta["T_end"] for r in main))
    ax.set_ylim(-0.2, 2.0)
    ax.set_xlabel("t sqrt(g/H)")
    ax.set_ylabel("p_P1 / (rho g H)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    figname = save_figure(fig, figdir, "buchner")
    targets, checks = [], []
    if OPT.quick:
        et, ep = err[ns[0]]
        checks += [check("impact peak time error", et, QUICK_LIMIT_T),
                   check("impact peak value error", ep, QUICK_LIMIT_P)]
    else:
        n = 40 if 40 in err else ns[-1]
        et, ep = err[n]
        targets += [target_below(f"impact peak time at P1, H/dx = {n}", et, TARGET_T, "within 5 %",
                                 absolute=False),
                    target_below(f"impact peak value at P1, H/dx = {n}", ep, TARGET_P,
                                 "within 20 %", absolute=False)]
        checks += [check("peak time", et, TARGET_T), check("peak value", ep, TARGET_P)]
    setup = ("Water column H = 0.6 m tall, 2H wide, against the left wall of a tank 5.366 H long (walls "
             "left, right, bottom; free slip), rho0 = 1000 kg/m3, c0 = 34.3 m/s = 10 sqrt(2 g H), "
             "default stabilised mode. Probe-averaging rule: P1 is the mean over a 3 cm segment of "
             "the downstream wall surface centred at y = 0.16 m ([[probe.segment]]: points at most "
             "dx/2 apart, each the Shepard kernel average of the fluid particles within the kernel "
             "support), written every 2 ms. Peak: the largest P1 in the impact window "
             f"{IMPACT[0]:g} <= t sqrt(g/H) <= {IMPACT[1]:g}, for the computation and the "
             "experiment alike; errors relative to the experiment's peak time and value. Reference "
             f"`{ref_path}`. Case file `{CASE}`.")
    notes = ["The sensor's size is not in the reference file; the 3 cm segment is our choice, made "
             "before the comparison and not varied.",
             "The same averaging rule reads the hydrostatic pressure on the hydrostatic tank's wall "
             "(section above, column 'wall sensor error'), so the low impact pressure here is not "
             "the probe's. The wall push-out (docs/formulation.md, Sec. 6) corrected fluid "
             "particles " + ", ".join(
                 f"{r.summary()['wall_corrections'] / max(r.summary()['steps'], 1):.0f} times per step "
                 f"at H/dx = {r.meta['n']}" for r in main)
             + ": in this impact the extrapolated wall pressure does not hold the fluid off the "
             "wall by itself, and the geometric push-out, which removes the normal velocity without "
             "building pressure, takes part of the load. This is a limit of the wall model."]
    return dict(setup=setup, figures=[figname],
                tables=[dict(title="Impact peak at P1",
                             columns=["H/dx", "fluid particles", "particles", "reached t*",
                                      "peak t* (sim)", "peak t* (exp)", "time error",
                                      "peak p* (sim)", "peak p* (exp)", "value error", "run",
                                      "wall time [s]"], rows=rows),
                        dict(title=f"MLS variants at H/dx = {ns[0]}",
                             columns=["variant", "H/dx", "time error", "value error", "run",
                                      "wall time [s]"], rows=var_rows)],
                targets=targets, checks=checks, notes=notes,
                ran=", ".join(f"H/dx = {r.meta['n']} to t* = {r.reached() * TS:.2f}" for r in main))
