"""Buchner (2002) / Marrone et al. (2011) dam break: wall pressure at sensor P1."""
import math
import os
import tomllib

import numpy as np

from .common import (OPT, ROOT, Run, check, corrections_per_step, fmt, observed_order, pct, plt,
                     read_reference, run_status, save_figure, target_below, variant_rows,
                     variant_runs, wall_time)

TITLE = "Wall pressure at P1 (Buchner 2002, Marrone et al. 2011)"
IMPLEMENTED = True
# The columns of this case's MLS-variants table that measure its error (smaller is better):
# the report's cross-case comparison of the variants reads them.
VARIANT_MEASURES = ("time error", "value error")
CASE = "cases/buchner.toml"
H, G, RHO = 0.6, 9.81, 1000.0
TS = math.sqrt(G / H)          # t* = t sqrt(g/H)
IMPACT = (2.0, 4.0)            # t* window of the first impact on the downstream wall
TARGET_T, TARGET_P = 0.05, 0.20
# Fast variant (H/dx = 15, to t* = 4), this script with --quick, on the sensor whose top is at
# 0.16 m: measured 10.8 % between the time P1 first reaches half the experiment's peak and the
# experiment's (2.880 against 2.599), and 31 % between the mean P1 over 3 <= t* <= 4 and the
# experiment's. The checks are on those, not on the peak: at this resolution the reading has no
# distinct impact peak, and the time of its largest value in the window falls anywhere on its
# plateau (39 % late, measured). (Before the probe's coverage floor, shepard_probe.hpp, its peak
# was the spike of a lone particle at first contact, 6.1 % off in time.) A sensor that reads
# nothing fails both, a blown-up wall pressure the mean; the limits are twice the measured values.
QUICK_LIMIT_RISE, QUICK_LIMIT_MEAN = 0.22, 0.62
QUICK_MEAN = (3.0, 4.0)  # t* window of the quick check's mean
# The case file's P1 sensors (CSV column, label): the target's (top at 0.16 m, 3 cm), and faces
# of other extents that show how the reading depends on it (reported, not used for targets).
# Their extents and the wall's position are read from the case file.
SENSORS = [("p_P1_9mm", "9 mm, top at 0.16 m"),
           ("p_P1", "3 cm, top at 0.16 m (the target's)"),
           ("p_P1_90mm", "9 cm, top at 0.16 m"),
           ("p_P1_centred", "3 cm, centred on 0.16 m (the rule before)")]


# The stabilisation variants at H/dx = 40 (the first is the case file's run).
STAB_VARIANTS = ["W-full", "W-full, no artificial viscosity",
                 "W-full, no artificial viscosity, no density diffusion",
                 "plain-kernel baseline (no MLS)"]
EARLY = (2.6, 3.0)  # t* window of the experiment's impact peak, for the early mean
AWAY = 0.3  # t*: how far from the peak the next-largest reading is looked for


def case_geometry():
    """The downstream wall's x and each segment probe's (y0, y1), from the case file."""
    with open(os.path.join(ROOT, CASE), "rb") as f:
        spec = tomllib.load(f)
    faces = {"p_" + s["name"]: (min(s["start"][1], s["end"][1]), max(s["start"][1], s["end"][1]))
             for s in spec["probe"]["segment"]}
    return spec["walls"]["tank"]["max"][0], faces


def resolutions():
    return [(15, 4.0)] if OPT.quick else [(20, 7.3), (40, 7.3), (80, 7.3)]


def runs():
    out = []
    for k, (n, T) in enumerate(resolutions()):
        sets = [f"particles.spacing={H / n:.10g}", f"time.end={T / TS:.6g}"]
        out.append(Run("buchner", f"n{n}", CASE, sets, n=n, T_end=T, variant="W-full"))
        if k == 0 and not OPT.quick:
            out += variant_runs("buchner", f"n{n}", CASE, sets, n=n, T_end=T)
            out.append(Run("buchner", f"n{n}-noshift", CASE, sets + ["stabilisation.shifting=0"],
                           n=n, T_end=T, variant="W-full, no shifting"))
        if n == 40:
            # How much of the late rise the stabilisation's dissipation makes (to t* = 4: the
            # impact window): without the artificial viscosity, and without the density
            # diffusion as well. Reported, not used for the targets.
            sets4 = [f"particles.spacing={H / n:.10g}", f"time.end={IMPACT[1] / TS:.6g}"]
            out.append(Run("buchner", f"n{n}-av0", CASE,
                           sets4 + ["stabilisation.artificial_viscosity=0"], n=n, T_end=IMPACT[1],
                           variant=STAB_VARIANTS[1]))
            out.append(Run("buchner", f"n{n}-av0-dd0", CASE,
                           sets4 + ["stabilisation.artificial_viscosity=0",
                                    "stabilisation.density_diffusion=0"],
                           n=n, T_end=IMPACT[1], variant=STAB_VARIANTS[2]))
            # The same flow with the plain-kernel baseline (docs/formulation.md, Sec. 2): whether
            # the late rise is the MLS formulation's or the model's.
            out.append(Run("buchner", f"n{n}-kernel", CASE,
                           sets4 + ['particles.mls_derivative="kernel"'], n=n, T_end=IMPACT[1],
                           variant=STAB_VARIANTS[3]))
    return out


def signal(run, column="p_P1"):
    c = run.csv()
    return c["time"] * TS, c[column] / (RHO * G * H)


def peak(t, p):
    sel = (t >= IMPACT[0]) & (t <= IMPACT[1])
    k = np.argmax(np.where(sel, p, -np.inf))
    return float(t[k]), float(p[k])


PLATEAU = (3.0, 5.0)  # t* window of the experiment's plateau after the first impact


def plateau(t, p, window=PLATEAU):
    """The mean of p over the plateau window."""
    sel = (t >= window[0]) & (t <= window[1])
    return float(np.mean(p[sel])) if sel.any() else float("nan")


def rise_time(t, p, level):
    """The first t* at which p reaches level (linear interpolation; nan if it never does)."""
    k = np.flatnonzero(p >= level)
    if not len(k):
        return float("nan")
    k = int(k[0])
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (level - p[k - 1]) * (t[k] - t[k - 1]) / (p[k] - p[k - 1]))


def rise_note(main, ref):
    """When the rise arrives on the 9 cm face and on the target's, at H/dx = 40 (or the finest)."""
    r = ([r for r in main if r.meta["n"] == 40] or main[-1:])[0]
    if "p_P1_90mm" not in r.csv():
        return ""
    level = 0.5 * peak(ref["time"], ref["P1"])[1]
    te = rise_time(ref["time"], ref["P1"], level)
    t9, t3 = (rise_time(*signal(r, c), level) for c in ("p_P1_90mm", "p_P1"))
    return (f" Timed by when the reading first reaches half the experiment's peak (the table's "
            f"last column), the rise on the 9 cm face comes at t* = {t9:.3f} at H/dx = "
            f"{r.meta['n']}, {100 * (t9 - te) / te:+.1f} % against the experiment's {te:.3f}, and "
            f"on the target's face at {t3:.3f} ({100 * (t3 - te) / te:+.1f} %): the flow reaches "
            "the wall in time, and the lower part of the wall carries the load early. On the "
            "9 cm face the reading then stays on a plateau, whose largest value (the peak of the "
            "targets' measure) can fall anywhere on it.")


def wall_profile(ax, run, times, sensors):
    """The pressure of the first layer of wall particles behind the downstream wall against
    height, at the frames nearest the t* given: how steeply the wall pressure falls above the
    corner, against the faces the sensors average over."""
    dx = H / run.meta["n"]
    x_wall, faces = case_geometry()
    for T in times:
        t, _ = min(run.frames(), key=lambda f: abs(f[0] * TS - T))
        _, d = run.frame_at(t)
        x, f, p = d["points"], d["fluid"].astype(int).ravel(), d["pressure"].ravel()
        sel = (f < 0) & (x[:, 0] > x_wall) & (x[:, 0] < x_wall + dx) & (x[:, 1] > 0)
        k = np.argsort(x[sel, 1])
        ax.plot(p[sel][k] / (RHO * G * H), x[sel, 1][k], lw=1, label=f"t* = {t * TS:.2f}")
    x0 = ax.get_xlim()[1]
    for k, ((column, label), c) in enumerate(zip(sensors, ("C7", "C3", "C9", "C5"))):
        ax.plot([x0 * (0.8 + 0.05 * k)] * 2, faces[column], color=c, lw=5, solid_capstyle="butt",
                label=f"face {label}")
    ax.set_ylim(0, 0.4)
    ax.set_xlabel("p / (rho g H), first wall layer")
    ax.set_ylabel("y [m]")
    ax.set_title(f"downstream wall, H/dx = {run.meta['n']}", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)


def errors(run, ref, column="p_P1"):
    te, pe = peak(ref["time"], ref["P1"])
    ts, ps = peak(*signal(run, column))
    return abs(ts - te) / te, abs(ps - pe) / pe, ts, ps, te, pe


def tongue(run, T=2.4, x0=2.6, x1=3.0):
    """The depth of the layer approaching the wall at the frame nearest t* = T: the highest fluid
    particle (plus dx/2) over x0 <= x <= x1, against Ritter's dam-break solution there."""
    t, _ = min(run.frames(), key=lambda f: abs(f[0] * TS - T))
    _, d = run.frame_at(t)
    x, f = d["points"], d["fluid"].astype(int).ravel() >= 0
    dx = H / run.meta["n"]
    depth = []
    for xc in np.linspace(x0, x1, 5):
        sel = f & (np.abs(x[:, 0] - xc) < dx)
        depth.append(float(x[sel, 1].max()) + 0.5 * dx if sel.any() else 0.0)
    c = math.sqrt(G * H)
    ritter = [max(0.0, 2 * c - (xc - 2 * H) / t) ** 2 / (9 * G) for xc in (x0, x1)]
    return (f"{min(depth):.3f} to {max(depth):.3f} m deep over {x0:g} <= x <= {x1:g} m at "
            f"t* = {t * TS:.2f} (H/dx = {run.meta['n']}; Ritter's solution: {ritter[0]:.3f} to "
            f"{ritter[1]:.3f} m)")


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
                     pct(ep), f"{plateau(*signal(r)):.3f} / {plateau(ref['time'], ref['P1']):.3f}",
                     fmt(corrections_per_step(r), 2), run_status(s), wall_time(s)])
    # The same face read by the wall-force sensor (P1_force, method = "wall_force"), where the
    # run has it: reported beside the documented rule, not instead of it.
    force_rows = []
    for r in main:
        if "p_P1_force" not in r.csv():
            continue
        et, ep, ts, ps, te, pe = errors(r, ref, "p_P1_force")
        force_rows.append([fmt(r.meta["n"]), fmt(ts, 4), pct(et), fmt(ps, 3), pct(ep)])
    # The reading against the sensor's extent, at every resolution that has the faces; with the
    # time the reading first reaches half the experiment's peak (when the rise arrives: on a
    # flat plateau the time of the largest value can be anywhere on it).
    extent_rows = []
    half = 0.5 * peak(ref["time"], ref["P1"])[1]  # half the experiment's peak
    t_half_exp = rise_time(ref["time"], ref["P1"], half)
    for r in main:
        cols = r.csv()
        for column, label in SENSORS:
            if column not in cols:
                continue
            et, ep, ts, ps, te, pe = errors(r, ref, column)
            extent_rows.append([fmt(r.meta["n"]), label, fmt(ts, 4), pct(et), fmt(ps, 3), pct(ep),
                                f"{plateau(*signal(r, column)):.3f}",
                                f"{rise_time(*signal(r, column), half):.3f} / {t_half_exp:.3f}"])
    ns = [r.meta["n"] for r in main]
    # Self-convergence on the target's face: the whole signal after first contact (mean
    # difference between successive resolutions on the 2 ms rows), the rise time and the
    # plateau mean, with the observed order of their successive differences.
    conv_rows = []
    if len(main) >= 3 and all(b.meta["n"] == 2 * a.meta["n"] for a, b in zip(main, main[1:])):
        tt = np.arange(IMPACT[0], min(r.reached() * TS for r in main[:3]), 0.002 * TS)
        sig = [np.interp(tt, *signal(r)) for r in main[:3]]
        quantities = [
            (f"P1 over {IMPACT[0]:g} <= t* <= {tt[-1]:.2f} (mean abs difference)", None),
            ("t* at half the experiment's peak", [rise_time(*signal(r), half) for r in main[:3]]),
            (f"mean p* over {PLATEAU[0]:g} <= t* <= {PLATEAU[1]:g}",
             [plateau(*signal(r)) for r in main[:3]])]
        for what, q in quantities:
            if q is None:
                d1, d2 = (float(np.mean(np.abs(a - b))) for a, b in zip(sig, sig[1:]))
            else:
                d1, d2 = abs(q[0] - q[1]), abs(q[1] - q[2])
            conv_rows.append([what, " / ".join(fmt(n) for n in ns[:3]), fmt(d1), fmt(d2),
                              fmt(observed_order(d1, d2))])
    # The stabilisation's share of the late rise, on the target's face; and how well the peak
    # time is defined in each of those runs: the largest reading elsewhere in the impact window,
    # away from the peak, against the peak itself (on a flat plateau a small change of the flow,
    # down to round-off from another build, can move the peak from one end of it to the other).
    stab_rows, flat_note = [], []
    for v in STAB_VARIANTS:
        for r in rs:
            if r.meta["n"] != 40 or r.meta["variant"] != v:
                continue
            t, p = signal(r)
            et, ep = errors(r, ref)[:2]
            tp, pp = peak(t, p)
            away = (t >= IMPACT[0]) & (t <= IMPACT[1]) & (np.abs(t - tp) > AWAY)
            if away.any():
                k = int(np.argmax(np.where(away, p, -np.inf)))
                flat_note.append(f"{v}: peak {pp:.3f} at t* = {tp:.3f}, {p[k]:.3f} at "
                                 f"t* = {t[k]:.3f} ({100 * (pp - p[k]) / pp:.1f} % lower)")
            stab_rows.append([v, pct(et), pct(ep),
                              f"{rise_time(t, p, half):.3f} / {t_half_exp:.3f}",
                              f"{plateau(t, p, EARLY):.3f} / {plateau(ref['time'], ref['P1'], EARLY):.3f}",
                              f"{plateau(t, p, QUICK_MEAN):.3f} / "
                              f"{plateau(ref['time'], ref['P1'], QUICK_MEAN):.3f}",
                              run_status(r.summary())])
    if flat_note:
        flat_note = ["How well the targets' peak time is defined at H/dx = 40: the largest reading "
                     f"in the impact window more than {AWAY:g} t* from the peak, against the peak "
                     "(target's face): " + "; ".join(flat_note) + ". Where the two differ by a few "
                     "per cent, a small change of the flow moves the peak time by the distance "
                     "between them, so the time error of a single run is a coarse measure there; "
                     "the rise time (half the experiment's peak) and the plateau mean are the "
                     "steadier ones (the self-convergence table)."]
    stab_note = []
    if len(stab_rows) == len(STAB_VARIANTS):
        rises = [row[3].split(" / ")[0] for row in stab_rows]
        early = [row[4].split(" / ")[0] for row in stab_rows]
        stab_note = [
            "How much of the late rise is the stabilisation's dissipation (table 'Stabilisation "
            f"and the plain-kernel baseline at H/dx = 40'): on the target's face the reading reaches half the experiment's "
            f"peak at t* = {rises[0]} with the case file's artificial viscosity (alpha = 0.05), "
            f"{rises[1]} without it and {rises[2]} without the density diffusion too, against "
            f"{t_half_exp:.3f} measured; its mean over {EARLY[0]:g} <= t* <= {EARLY[1]:g} goes "
            f"from {early[0]} to {early[1]} and {early[2]}, against "
            f"{plateau(ref['time'], ref['P1'], EARLY):.3f} measured. The pairwise viscosity "
            "slows the sheet that turns up the wall, but without any of it the early load on the "
            "face is still a third of the experiment's: most of the shortfall is not the "
            "dissipation's. The case file keeps the default alpha = 0.05, which the surge-front and "
            "hydrostatic cases run with too (choosing it here after seeing the readings would fit "
            "the comparison)."
            + (f" The plain-kernel baseline (symmetric SPH momentum, no MLS fit) reaches half the "
               f"peak at t* = {rises[3]} (MLS: {rises[0]}), with an early mean of {early[3]} "
               f"(MLS: {early[0]}): "
               + ("a standard SPH discretisation of the same model carries about the same early "
                  "load on the face, so the shortfall is not the MLS formulation's."
                  if abs(float(early[3]) - float(early[0]))
                  < 0.1 * plateau(ref["time"], ref["P1"], EARLY) else
                  "the two discretisations differ in the early load on the face by more than a "
                  "tenth of the experiment's."))]
    var_rows = variant_rows([r for r in rs if r.meta["n"] == ns[0]], "n",
                            lambda r: [pct(e) for e in errors(r, ref)[:2]]
                            + [f"{plateau(*signal(r)):.3f}", fmt(corrections_per_step(r), 2)])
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
    figures = [figname]
    prof = [r for r in main if r.meta["n"] == 40] or main[-1:]
    if prof and prof[0].frames():
        fig, ax = p.subplots(figsize=(6, 4.5))
        wall_profile(ax, prof[0], (2.43, 2.83, 3.23, 4.04), SENSORS[:3])
        figures.append(save_figure(fig, figdir, "buchner_wall_profile"))
    targets, checks = [], []
    if OPT.quick:
        t_sim = rise_time(*signal(main[0]), half)
        m_sim, m_exp = plateau(*signal(main[0]), QUICK_MEAN), plateau(ref["time"], ref["P1"], QUICK_MEAN)
        checks += [check("error of the time P1 first reaches half the experiment's peak",
                         abs(t_sim - t_half_exp) / t_half_exp, QUICK_LIMIT_RISE),
                   check(f"error of the mean P1 over {QUICK_MEAN[0]:g} <= t* <= {QUICK_MEAN[1]:g}",
                         abs(m_sim - m_exp) / m_exp, QUICK_LIMIT_MEAN)]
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
             "default stabilised mode with particle shifting A = 1. Probe-averaging rule: P1 is the mean over a 3 cm segment of "
             "the downstream wall surface, 0.13 <= y <= 0.16 m, whose top is at the reference file's "
             "sensor position y = 160/600 H (the file places the sensor's top there, following Adami et al. 2012) "
             "([[probe.segment]]: points at most "
             "dx/2 apart, each the Shepard kernel average of the fluid particles within the kernel "
             "support, its pressure divided by no less than a quarter of a full support's kernel "
             "sum, so that a lone spray particle does not read at full weight: docs/case-files.md), "
             "written every 2 ms. Peak: the largest P1 in the impact window "
             f"{IMPACT[0]:g} <= t sqrt(g/H) <= {IMPACT[1]:g}, for the computation and the "
             "experiment alike; errors relative to the experiment's peak time and value. Reference "
             f"`{ref_path}`. Case file `{CASE}`.")
    notes = ["The sensor's size is not in the reference file; the 3 cm segment is our choice, made "
             "before the comparison and not varied. Earlier versions of the case file centred the face on "
             "y = 0.16 m (0.145 to 0.175 m); the reference file's header puts the sensor's top "
             "there, so the face now ends at 0.16 m, with the same size.",
             "The reading depends strongly on the sensor's extent (table 'P1 against the sensor's "
             "extent', and the wall-pressure figure): above the corner the wall pressure falls "
             "with height over a few layer depths, so a longer face reaching down towards the "
             "corner reads more. The 9 cm face is the one TrixiParticles.jl's set-up of this case "
             "uses now (an earlier version used 9 mm); it is reported, not used for the targets, "
             "because choosing the face after seeing the readings would fit the comparison."
             + rise_note(main, ref),
             "The same averaging rule reads the hydrostatic pressure on the hydrostatic tank's wall "
             "(section above, column 'wall sensor error').",
             "The case runs with particle shifting (A = 1, as the headline case; docs/formulation.md, "
             "Sec. 7). Without it (row 'W-full, no shifting') the layers of particles in the flow "
             "spreading along the floor thin until they reach the wall push-out (Sec. 6), which "
             "removes their normal velocity instead of the pressure: " + "; ".join(
                 f"{corrections_per_step(r):.1f} corrections a step at H/dx = {r.meta['n']}"
                 + (" without shifting" if "no shifting" in r.meta["variant"] else "")
                 for r in sorted(rs, key=lambda r: r.meta["n"])
                 if r.meta["variant"] in ("W-full", "W-full, no shifting"))
             + ". The push-out then carries part of the wall's load: the mean P1 over the plateau "
             "window is " + "; ".join(
                 f"{plateau(*signal(r)):.3f} ({r.meta['variant']})" for r in rs
                 if r.meta["n"] == ns[0] and r.meta["variant"] in ("W-full", "W-full, no shifting"))
             + f" at H/dx = {ns[0]}, against {plateau(ref['time'], ref['P1']):.3f} measured.",
             "The wall-force sensor (table 'P1 from the wall load') reads the same face as the "
             "load the fluid puts on the wall particles behind it, the force of the fluid's "
             "momentum balance. In the impinging jet (cases/impingingjet.toml, "
             "`scripts/impinging-jet`; its figures are in docs/formulation.md, Sec. 6) it carries "
             "more of the momentum flux than the Shepard rule, and it reads the hydrostatic "
             "pressure in a tank at rest (tests/unit/test_wall_load.cpp). The targets stay on the Shepard rule, the one "
             "fixed before the comparison. On the target's face both sensors read far below the "
             "experiment in the impact window, and they agree with each other, so the shortfall "
             "is not the Shepard rule's. It is where the computed load is carried: the layer "
             "that reaches the wall is thin, " + tongue(main[-1]) + ", and the pressure it "
             "raises is concentrated below the face (0.13 <= y <= 0.16 m; the wall-pressure "
             "figure), while the 9 cm face, which reaches down to 0.07 m, reads close to the "
             "experiment (the sensor-extent table)."] + stab_note + flat_note
    return dict(setup=setup, figures=figures,
                tables=[dict(title="Impact peak at P1",
                             columns=["H/dx", "fluid particles", "particles", "reached t*",
                                      "peak t* (sim)", "peak t* (exp)", "time error",
                                      "peak p* (sim)", "peak p* (exp)", "value error",
                                      f"mean p* over {PLATEAU[0]:g} <= t* <= {PLATEAU[1]:g} "
                                      "(sim / exp)", "wall corrections per step", "run",
                                      "wall time [s]"], rows=rows),
                        dict(title="Self-convergence on the target's face (differences "
                                   "between successive resolutions)",
                             columns=["quantity", "H/dx", "coarse - middle", "middle - fine",
                                      "observed order"],
                             rows=conv_rows or [["none (needs three resolutions, each twice "
                                                 "the last)", "", "", "", ""]]),
                        dict(title="P1 from the wall load (wall-force sensor, same face)",
                             columns=["H/dx", "peak t* (sim)", "time error", "peak p* (sim)",
                                      "value error"],
                             rows=force_rows or [["none (runs without the P1_force sensor)",
                                                  "", "", "", ""]]),
                        dict(title="P1 against the sensor's extent (Shepard rule; the targets "
                                   "use the 3 cm face with its top at 0.16 m)",
                             columns=["H/dx", "face", "peak t* (sim)", "time error",
                                      "peak p* (sim)", "value error",
                                      f"mean p* over {PLATEAU[0]:g} <= t* <= {PLATEAU[1]:g}",
                                      "t* at half the experiment's peak (sim / exp)"],
                             rows=extent_rows or [["none (runs without the extra faces)",
                                                   "", "", "", "", "", "", ""]]),
                        dict(title="Stabilisation and the plain-kernel baseline at H/dx = 40 "
                                   f"(target's face; the variants run to t* = {IMPACT[1]:g})",
                             columns=["variant", "time error", "value error",
                                      "t* at half the experiment's peak (sim / exp)",
                                      f"mean p* over {EARLY[0]:g} <= t* <= {EARLY[1]:g} (sim / exp)",
                                      f"mean p* over {QUICK_MEAN[0]:g} <= t* <= {QUICK_MEAN[1]:g} "
                                      "(sim / exp)", "run"],
                             rows=stab_rows or [["none (no H/dx = 40 runs)", "", "", "", "", "",
                                                 ""]]),
                        dict(title=f"MLS variants at H/dx = {ns[0]}",
                             columns=["variant", "H/dx", "time error", "value error",
                                      f"mean p* over {PLATEAU[0]:g} <= t* <= {PLATEAU[1]:g}",
                                      "wall corrections per step", "run", "wall time [s]"],
                             rows=var_rows)],
                targets=targets, checks=checks, notes=notes,
                ran=", ".join(f"H/dx = {r.meta['n']} to t* = {r.reached() * TS:.2f}" for r in main))
