"""Dam break surge front against Martin & Moyce (1952) and Koshizuka & Oka (1996)."""
import math

import numpy as np

from .common import (OPT, Run, check, corrections_per_step, fmt, observed_order, pct, plt,
                     read_reference, run_status, save_figure, target_below, variant_rows,
                     variant_runs, wall_time)

TITLE = "Dam break surge front (Martin & Moyce 1952, Koshizuka & Oka 1996)"
IMPLEMENTED = True
# The columns of this case's MLS-variants table that measure its error (smaller is better):
# the report's cross-case comparison of the variants reads them.
VARIANT_MEASURES = ("error vs K&O", "error vs M&M")
CASE = "cases/damfront.toml"
# The reference-data files analyse() reads (scripts/validate skips the case when one is missing).
REFERENCES = ("martin_moyce_1952_front_a2.25in_n2sq2.csv", "koshizuka_oka_1996_front.csv")
A, G = 1.0, 9.81
T_SCALE = math.sqrt(2 * G / A)   # T = t sqrt(2 g / a)
T_CMP = 3.0                      # compare up to T = 3 (the front reaches the far wall at T ~ 3.3)
# The gate-opening correction published with the Lethe project's dam-break example: the
# simulation's curve is shifted later by 0.175 in T (the simulated front at T_sim is compared with
# the experiment at T_sim + 0.175), which takes off the lead a computation released at once has
# over experiments whose gate takes a finite time to lift.
T_GATE = 0.175
TARGET_GATE = 0.04               # mean relative front error against each experiment, corrected, a/dx = 50
# Fast variant (a/dx = 12.5, to T = 3): measured 5.5 % against K&O uncorrected (this script,
# --quick; 5.0 % before the case file turned particle shifting on), and with the gate correction
# 7.2 % against K&O and 4.1 % against M&M (at this resolution the gate-corrected error against
# K&O is the larger: the coarse front leads less). A broken pressure gradient or
# gravity moves the front by order one; the limits are twice the measured values.
QUICK_LIMIT_KO = 0.11
QUICK_LIMIT_GATE_KO, QUICK_LIMIT_GATE_MM = 0.144, 0.082


def resolutions():
    # (a/dx, end T): the coarsest runs on to T = 8, past the impact on the far wall (T ~ 3.3);
    # the finer ones stop at T = 3, the end of the comparison, to save CPU
    if OPT.quick:
        return [(12.5, 3.0)]
    return [(25, 8.0), (50, 3.0), (100, 3.0)]


def runs():
    out = []
    for k, (n, T) in enumerate(resolutions()):
        dx = A / n
        out.append(Run("damfront", f"adx{n:g}", CASE,
                       [f"particles.spacing={dx:.10g}", f"time.end={T / T_SCALE:.6g}"],
                       adx=n, dx=dx, T_end=T, variant="W-full"))
        if k == 0 and not OPT.quick:  # the MLS variants at the coarsest resolution, cheap first
            sets = [f"particles.spacing={dx:.10g}", f"time.end={T_CMP / T_SCALE:.6g}"]
            out += variant_runs("damfront", f"adx{n:g}", CASE, sets, adx=n, dx=dx, T_end=T_CMP)
            out.append(Run("damfront", f"adx{n:g}-noshift", CASE,
                           sets + ["stabilisation.shifting=0"], adx=n, dx=dx, T_end=T_CMP,
                           variant="W-full, no shifting"))
    return out


def front_curve(t, x_max, dx):
    """(T, Z) from the times t [s] and the largest x of a fluid particle, measured from the
    left wall's face: the front is the outermost particle plus half a spacing (the lattice cell
    edge, as for the initial column: Z = 1 at T = 0). scripts/bench-peers reads PySPH's output
    with it too."""
    return np.asarray(t) * T_SCALE, (np.asarray(x_max) + 0.5 * dx) / A


def front(run):
    """(T, Z) of a run, inside the tank."""
    c = run.csv()
    return front_curve(c["time"], c["front_max_x_water"], run.meta["dx"])


def curve_at_points(T, Z, ref, shift=0.0):
    """(T, Z_exp, Z_sim) at the experimental points compared: 0 < T <= T_CMP, within the
    curve (T, Z). With `shift`, the curve is moved later by that much in T: the experiment at T
    is compared with the simulated front at T - shift (the column at rest, Z = 1, before T = 0)."""
    sel = (ref["T"] > 0) & (ref["T"] <= T_CMP) & (ref["T"] - shift <= T[-1])
    te = ref["T"][sel]
    zs = np.where(te - shift < T[0], 1.0, np.interp(te - shift, T, Z))
    return te, ref["Z"][sel], zs


def at_points(run, ref, shift=0.0):
    return curve_at_points(*front(run), ref, shift)


def curve_errors(T, Z, ref, shift=0.0):
    """(mean |Z_sim - Z_exp| / Z_exp, number of points) of the curve (T, Z) against `ref`."""
    _, ze, zs = curve_at_points(T, Z, ref, shift)
    return float(np.mean(np.abs(zs - ze) / ze)), len(ze)


def errors(run, ref, shift=0.0):
    return curve_errors(*front(run), ref, shift)


def between(a, b):
    """The same measure between two experiments: b's curve (with Z = 1 at T = 0) linearly
    interpolated at a's points with 0 < T <= T_CMP, mean |Z_b - Z_a| / Z_a."""
    sel = (a["T"] > 0) & (a["T"] <= T_CMP) & (a["T"] <= b["T"].max())
    tb, zb = np.concatenate(([0.0], b["T"])), np.concatenate(([1.0], b["Z"]))
    k = np.argsort(tb)
    zi = np.interp(a["T"][sel], tb[k], zb[k])
    return float(np.mean(np.abs(zi - a["Z"][sel]) / a["Z"][sel])), int(sel.sum())


def front_speed(T, Z, lo=1.5, hi=T_CMP):
    """dZ/dT of a least-squares line through the front over lo <= T <= hi (Ritter's inviscid
    shallow-water front of a column 2a tall: x = a + 2 sqrt(2 g a) t, so Z = 1 + 2 T, dZ/dT = 2)."""
    sel = (T >= lo) & (T <= hi)
    return float(np.polyfit(T[sel], Z[sel], 1)[0]) if sel.sum() >= 2 else float("nan")


def analyse(rs, figdir):
    mm, mm_path = read_reference("martin_moyce_1952_front_a2.25in_n2sq2.csv")
    ko, ko_path = read_reference("koshizuka_oka_1996_front.csv")
    main = [r for r in rs if r.meta["variant"] == "W-full"]
    rows, errs = [], {}
    for r in main:
        s = r.summary()
        e_mm, n_mm = errors(r, mm)
        e_ko, n_ko = errors(r, ko)
        g_mm, g_ko = errors(r, mm, T_GATE)[0], errors(r, ko, T_GATE)[0]
        errs[r.meta["adx"]] = (e_mm, e_ko, g_mm, g_ko)
        rows.append([fmt(r.meta["adx"]), fmt(s["fluid_particles"]), fmt(s["particles"]),
                     f"{r.reached() * T_SCALE:.2f} (of {r.meta['T_end']:g})",
                     run_status(s), pct(e_mm), pct(e_ko), pct(g_mm), pct(g_ko), wall_time(s)])
    # observed order of the self-convergence of the front curve (T <= 3)
    order_rows = []
    curves = {r.meta["adx"]: front(r) for r in main}
    Tg = np.linspace(0.2, T_CMP, 60)
    res = sorted(curves)
    diffs = []
    for a, b in zip(res, res[1:]):
        za = np.interp(Tg, *curves[a])
        zb = np.interp(Tg, *curves[b])
        diffs.append((a, b, float(np.mean(np.abs(za - zb)))))
    for (a, b, d1), (_, c, d2) in zip(diffs, diffs[1:]):
        order_rows.append([f"{a:g} / {b:g} / {c:g}", fmt(d1), fmt(d2),
                           fmt(observed_order(d1, d2, b / a))])
    # Where the error is: each experimental point at the target's resolution (or the finest).
    tr = ([r for r in main if r.meta["adx"] == 50] or main[-1:])[0]
    point_rows = [[name, f"{te:.3f}", f"{ze:.3f}", f"{zs:.3f}", f"{100 * (zs - ze) / ze:+.1f} %",
                   f"{zg:.3f}", f"{100 * (zg - ze) / ze:+.1f} %"]
                  for name, ref in (("Martin & Moyce", mm), ("Koshizuka & Oka", ko))
                  for (te, ze, zs), zg in zip(zip(*at_points(tr, ref)),
                                              at_points(tr, ref, T_GATE)[2])]
    ko_diff = [(te, (zs - ze) / ze) for te, ze, zs in zip(*at_points(tr, ko))]
    # the MLS variants at the coarsest resolution
    var_rows = variant_rows([r for r in rs if r.meta["adx"] == res[0]], "adx",
                            lambda r: [pct(errors(r, mm)[0]), pct(errors(r, ko)[0])])

    p = plt()
    fig, ax = p.subplots(figsize=(7, 4.5))
    for r in main:
        T, Z = front(r)
        ax.plot(T, Z, label=f"mlsph a/dx = {r.meta['adx']:g}")
    T, Z = front(tr)
    ax.plot(T + T_GATE, Z, "k--", lw=0.8,
            label=f"mlsph a/dx = {tr.meta['adx']:g}, shifted later by {T_GATE:g} (gate correction)")
    ax.plot(mm["T"], mm["Z"], "ks", mfc="none", label="Martin & Moyce (1952)")
    ax.plot(ko["T"], ko["Z"], "r^", mfc="none", label="Koshizuka & Oka (1996)")
    ax.axvline(T_CMP, color="0.7", lw=0.8, ls="--")
    ax.set_xlim(0, max(r.meta["T_end"] for r in main))
    ax.set_ylim(0.8, 4.2)
    ax.set_xlabel("T = t sqrt(2g/a)")
    ax.set_ylabel("Z = x_front / a")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    figname = save_figure(fig, figdir, "damfront")

    targets, checks, notes = [], [], []
    if OPT.quick:
        e_mm, e_ko, g_mm, g_ko = errs[res[0]]
        checks += [check(f"mean relative front error vs Koshizuka & Oka, a/dx = {res[0]:g}",
                         e_ko, QUICK_LIMIT_KO),
                   check(f"the same with the gate correction ({T_GATE:g} in T), a/dx = {res[0]:g}",
                         g_ko, QUICK_LIMIT_GATE_KO),
                   check(f"mean relative front error vs Martin & Moyce with the gate correction, "
                         f"a/dx = {res[0]:g}", g_mm, QUICK_LIMIT_GATE_MM)]
    if 50 in errs:
        e_mm, e_ko, g_mm, g_ko = errs[50]
        for name, g in (("Koshizuka & Oka", g_ko), ("Martin & Moyce", g_mm)):
            targets.append(target_below(f"mean relative front error vs {name} at a/dx = 50, "
                                        f"gate correction {T_GATE:g} in T", g, TARGET_GATE,
                                        "< 4 %"))
            checks.append(check(f"front error vs {name} at a/dx = 50, gate-corrected", g,
                                TARGET_GATE))
    for r in main:
        if r.meta["T_end"] >= 8:
            ok = r.summary()["exit_code"] == 0
            targets.append(dict(what=f"runs to T = 8 without blowing up, a/dx = {r.meta['adx']:g}",
                                value=f"reached T = {r.reached() * T_SCALE:.2f}", target="T = 8",
                                met=ok, note=""))
            checks.append(check(f"reached T = 8 at a/dx = {r.meta['adx']:g}", ok, True, ok=ok))
    sign = []
    for r in main:
        _, ze, zs = at_points(r, ko)
        d = zs - ze
        sign.append(f"a/dx = {r.meta['adx']:g}: mean Z_sim - Z_exp = {np.mean(d):+.3f} (K&O)")
    notes.append("Sign of the difference (positive: the computed front leads): " + "; ".join(sign) + ".")
    byvar = {r.meta["variant"]: front(r) for r in rs if r.meta["adx"] == res[0]}
    if "W-full" in byvar and "WV-full" in byvar:
        Tg = np.linspace(0.2, T_CMP, 200)
        dz = np.max(np.abs(np.interp(Tg, *byvar["W-full"]) - np.interp(Tg, *byvar["WV-full"])))
        notes.append(f"W and W_V (full derivative) fronts differ by at most {dz:.2e} a over T <= 3: "
                     "the weightings differ only through V_j = m_j / rho_j, which varies by the "
                     "weak compression (about 1 % at Mach 0.1).")
    speeds = [f"a/dx = {r.meta['adx']:g}: {front_speed(*front(r)):.2f}" for r in main]
    notes.append("Front speed dZ/dT over 1.5 <= T <= 3 (least-squares line): " + ", ".join(speeds)
                 + f"; Koshizuka & Oka {front_speed(ko['T'], ko['Z']):.2f}, Martin & Moyce "
                 f"{front_speed(mm['T'], mm['Z']):.2f}; Ritter's inviscid shallow-water front "
                 "2 (for the column's height 2a), which a finite column approaches only once the "
                 "flow has become shallow. The computed front runs faster than both experiments "
                 "and slower than Ritter's. Bottom friction, the turbulent nose of a real surge "
                 "and the gate (below) slow the experimental fronts, and none of them is in this "
                 "free-slip, inviscid model. The error grows with resolution while the front "
                 "curve converges (the self-convergence table): the computation converges to the "
                 "front of the inviscid model, which runs ahead of the experiments.")
    shifted = [r for r in rs if r.meta["variant"] in ("W-full", "W-full, no shifting")
               and r.meta["adx"] == res[0]]
    notes.append("The case runs with particle shifting (A = 1, docs/formulation.md, Sec. 7): "
                 "without it the particle layers of the spreading flow thin until the wall push-out "
                 "removes their normal velocity (" + "; ".join(
                     f"{corrections_per_step(r, T_CMP / T_SCALE):.1f} corrections a step to T = {T_CMP:g}, "
                     f"{r.meta['variant']}" for r in shifted)
                 + f", at a/dx = {res[0]:g}). The error against K&O is "
                 + "; ".join(f"{pct(errors(r, ko)[0])} ({r.meta['variant']})" for r in shifted)
                 + ".")
    d_ko_mm, n1 = between(ko, mm)
    d_mm_ko, n2 = between(mm, ko)
    raw = errs.get(tr.meta["adx"], (float("nan"),) * 4)
    gate = ("The gate is lifted in a finite time in both experiments, while the computation "
            "releases the column at once, so the experimental fronts start late and the computed "
            "one leads (the sign note). The correction published with the Lethe project's "
            f"dam-break example takes {T_GATE:g} in T off that lead: the simulation's curve is "
            f"shifted later by {T_GATE:g} (the simulated front at T_sim is compared with the "
            f"experiment at T_sim + {T_GATE:g}). Shifting it later is the direction that reduces "
            "a lead: a front that is ahead of the experiment at the same T is, with the shift, "
            "compared with the experiment's front at a later T, which is further on. The shift "
            "is the published one, not fitted here. Columns 'gate-corrected' of the first "
            "table, and the last two of the per-point table.")
    if len(ko_diff) >= 2:
        gate += (f" Uncorrected, at a/dx = {tr.meta['adx']:g} the computed front is "
                 f"{100 * ko_diff[0][1]:+.1f} % off Koshizuka & Oka at T = {ko_diff[0][0]:.2f} "
                 f"and {100 * ko_diff[-1][1]:+.1f} % at T = {ko_diff[-1][0]:.2f}: the lead "
                 "does not shrink with the distance run, as a late start alone would make it, "
                 "so part of it is a faster front (the front-speed note), which the correction "
                 "does not remove.")
    notes.append(gate)
    notes.append(
        "Why the raw 5 % target against Koshizuka & Oka is retired: no published simulation "
        "matches Martin & Moyce or Koshizuka & Oka within 5 % over 0 < T <= 3 without a time "
        "correction (issue 18), and the two experiments disagree with each other by a "
        "comparable amount. With this section's measure (mean |Z_b - Z_a| / Z_a at a's points with 0 < T <= 3, b "
        f"linearly interpolated, Z = 1 at T = 0), Martin & Moyce read at Koshizuka & Oka's "
        f"{n1} points differ from them by {pct(d_ko_mm)}, and Koshizuka & Oka read at Martin & "
        f"Moyce's {n2} points by {pct(d_mm_ko)}. A raw target of a few per cent, about the "
        "experiments' own spread, cannot tell the solver's error from the gate's delay. The "
        "target is now the gate-corrected "
        f"error, below {pct(TARGET_GATE)} against each experiment at a/dx = 50; the raw errors "
        f"stay in the tables (at a/dx = {tr.meta['adx']:g}: {pct(raw[0])} against Martin & "
        f"Moyce, {pct(raw[1])} against Koshizuka & Oka). The gate-corrected error by resolution: "
        + "; ".join(f"a/dx = {n:g}: {pct(errs[n][2])} (M&M), {pct(errs[n][3])} (K&O)"
                    for n in sorted(errs))
        + ". Like the raw error it does not fall with resolution: the front converges to the "
        "inviscid model's, which runs faster than the experiments (front-speed note), and the "
        "correction takes off a fixed delay, not a faster front.")
    setup = (f"Column a x 2a, a = 1 m, against the left wall of a tank 4a long (walls left, right, "
             f"bottom; free slip), water rho0 = 1000 kg/m3, c0 = 62.6 m/s = 10 sqrt(2 g 2a), "
             f"Wendland C2, h = 1.3 dx, default stabilised mode with particle shifting A = 1. Front: the largest x of a fluid "
             f"particle inside the tank plus dx/2 (CSV column front_max_x_water), Z = front / a, "
             f"T = t sqrt(2g/a). Error: mean over the experimental points with 0 < T <= {T_CMP:g} "
             f"of |Z_sim(T) - Z_exp| / Z_exp, Z_sim linearly interpolated in T (the CSV rows are "
             f"every 5 ms); gate-corrected: the same with Z_sim taken at T - {T_GATE:g} (the Lethe "
             f"project's correction, below). References: `{mm_path}`, `{ko_path}`. Case file `{CASE}`.")
    return dict(
        setup=setup, figures=[figname],
        tables=[dict(title="Front error against the experiments (T <= 3)",
                     columns=["a/dx", "fluid particles", "particles", "reached T", "run",
                              "error vs M&M", "error vs K&O",
                              f"error vs M&M, gate-corrected ({T_GATE:g})",
                              f"error vs K&O, gate-corrected ({T_GATE:g})", "wall time [s]"],
                     rows=rows),
                dict(title="Self-convergence of the front curve (mean |Z_coarse - Z_fine| over 0.2 <= T <= 3)",
                     columns=["a/dx", "diff coarse", "diff fine", "observed order"], rows=order_rows),
                dict(title=f"Front at each experimental point (a/dx = {tr.meta['adx']:g}; "
                           "difference relative to the experiment, positive: the computed front "
                           "leads)",
                     columns=["experiment", "T", "Z (exp)", "Z (sim)", "difference",
                              f"Z (sim) at T - {T_GATE:g}", "difference, gate-corrected"],
                     rows=point_rows),
                dict(title=f"MLS variants at a/dx = {res[0]:g} (to T = 3)",
                     columns=["variant", "a/dx", "error vs M&M", "error vs K&O", "run", "wall time [s]"],
                     rows=var_rows)],
        targets=targets, checks=checks, notes=notes,
        ran=", ".join(f"a/dx = {r.meta['adx']:g} to T = {r.reached() * T_SCALE:.2f}" for r in main))
