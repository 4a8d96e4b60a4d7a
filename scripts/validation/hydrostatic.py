"""Hydrostatic tank (Adami, Hu & Adams 2012, Sec. 6)."""
import math

import numpy as np

from .common import (OPT, Run, check, fmt, order_rows, pct, plt, save_figure, target_below,
                     variant_rows, variant_runs, wall_time)

TITLE = "Hydrostatic tank (Adami, Hu & Adams 2012)"
IMPLEMENTED = True
# The columns of this case's MLS-variants table that measure its error (smaller is better):
# the report's cross-case comparison of the variants reads them.
VARIANT_MEASURES = ("L2 pressure error", "max speed / sqrt(gH)")
CASE = "cases/hydrostatic.toml"
H, G, RHO = 0.9, 9.81, 1000.0
SETTLE = 1.0            # s: the pressure error is taken over the frames after this time
TARGET_P = 0.01         # L2 pressure error
TARGET_V = 0.005        # max spurious speed / sqrt(g H)
# Fast variant (H/dx = 18, 2 s): measured L2 0.89 % and a start-up transient of 1.49 % of
# sqrt(gH) at t = 0.1 s (this script, --quick). A wrong wall pressure, EOS or initialisation
# gives errors of several per cent and speeds of order sqrt(gH) within a second; the limits are
# twice the measured values.
QUICK_LIMIT_P = 0.018
QUICK_LIMIT_V = 0.03


def resolutions():
    if OPT.quick:
        return [(0.05, 2.0)]
    return [(0.1, 10.0), (0.05, 10.0), (0.025, 10.0)]


def runs():
    out = []
    for k, (dx, T) in enumerate(resolutions()):
        sets = [f"particles.spacing={dx:g}", f"time.end={T:g}"]
        out.append(Run("hydrostatic", f"dx{dx:g}", CASE, sets, dx=dx, T_end=T, variant="W-full"))
        if k == 0 and not OPT.quick:  # the MLS variants at the coarsest resolution, cheap first
            out += variant_runs("hydrostatic", f"dx{dx:g}", CASE, sets, dx=dx, T_end=T)
        if dx == 0.05 and not OPT.quick:  # what the case file's reconstructed viscosity changes
            out.append(Run("hydrostatic", f"dx{dx:g}-no-reconstructed", CASE,
                           sets + ["stabilisation.reconstructed_viscosity=0"], dx=dx, T_end=T,
                           variant="no-reconstructed"))
    return out


def pressure_error(run):
    """Largest relative L2 error of the pressure over the fluid, over the frames after SETTLE,
    and the frame at which it occurs."""
    worst, at = 0.0, None
    for t, _ in run.frames():
        if t < SETTLE - 1e-9:
            continue
        tf, d = run.frame_at(t)
        fl = d["kind"] == 0
        y = d["points"][fl, 1]
        p = d["pressure"][fl]
        pe = RHO * G * (H - y)
        e = math.sqrt(np.sum((p - pe) ** 2) / np.sum(pe ** 2))
        if e >= worst:
            worst, at = e, tf
    return worst, at


def speed_error(run, after=0.0):
    """Largest particle speed over the CSV rows at t >= after, over sqrt(gH)."""
    c = run.csv()
    return float(np.max(c["max_speed"][c["time"] >= after - 1e-9])) / math.sqrt(G * H)


def wall_probe_error(run):
    """The wall sensor (left wall, 0.1 <= y <= 0.3 m) against rho g (H - 0.2), averaged over
    the CSV rows after SETTLE, relative to that value."""
    c = run.csv()
    if "p_wall" not in c:
        return float("nan")
    sel = c["time"] >= SETTLE - 1e-9
    exact = RHO * G * (H - 0.2)
    return abs(float(np.mean(c["p_wall"][sel])) - exact) / exact


def analyse(rs, figdir):
    main = [r for r in rs if r.meta["variant"] == "W-full"]
    rows, res = [], {}
    for r in main:
        s = r.summary()
        ep, at = pressure_error(r)
        ev = speed_error(r)
        res[r.meta["dx"]] = (ep, ev)
        rows.append([fmt(r.meta["dx"]), fmt(H / r.meta["dx"]), fmt(s["fluid_particles"]),
                     fmt(s["particles"]), f"{r.reached():g}", pct(ep), fmt(at), pct(ev),
                     pct(speed_error(r, SETTLE)), pct(wall_probe_error(r)), wall_time(s)])
    dxs = sorted(res, reverse=True)
    orders = order_rows(res, zip(dxs, dxs[1:]), lambda a, b: a / b)
    var_rows = variant_rows([r for r in rs if r.meta["dx"] == dxs[0]], "dx",
                            lambda r: [pct(pressure_error(r)[0]), pct(speed_error(r))])

    p = plt()
    fig, (a1, a2) = p.subplots(1, 2, figsize=(10, 4))
    yy = np.linspace(0, H, 50)
    a1.plot(RHO * G * (H - yy) / 1e3, yy, "k-", lw=2, label="rho g (H - y)")
    for r in main:
        tf, d = r.frame_at(r.meta["T_end"])
        fl = d["kind"] == 0
        a1.plot(d["pressure"][fl] / 1e3, d["points"][fl, 1], ".", ms=1.5,
                label=f"dx = {r.meta['dx']:g} m, t = {tf:g} s")
        c = r.csv()
        a2.semilogy(c["time"], c["max_speed"] / math.sqrt(G * H), label=f"dx = {r.meta['dx']:g} m")
    a2.axhline(TARGET_V, color="r", ls="--", lw=0.8, label="target 0.5 %")
    a1.set_xlabel("p [kPa]")
    a1.set_ylabel("y [m]")
    a1.legend(fontsize=8)
    a2.set_xlabel("t [s]")
    a2.set_ylabel("max |v| / sqrt(g H)")
    a2.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    figname = save_figure(fig, figdir, "hydrostatic")

    targets, checks = [], []
    fine = dxs[-1]
    ep, ev = res[fine]
    if OPT.quick:
        checks.append(check("L2 pressure error", ep, QUICK_LIMIT_P))
        checks.append(check("max spurious speed / sqrt(gH)", ev, QUICK_LIMIT_V))
        ew = wall_probe_error(main[0])
        # The sensor averages a linear profile, so it must read its centre value to about the
        # L2 error of the profile itself.
        checks.append(check("wall sensor vs rho g (H - 0.2)", ew, QUICK_LIMIT_P))
    else:
        targets.append(target_below(f"L2 pressure error after t = {SETTLE:g} s (worst frame), "
                                    f"dx = {fine:g}", ep, TARGET_P, "< 1 %"))
        targets.append(target_below(f"max spurious speed over 10 s, dx = {fine:g}", ev, TARGET_V,
                                    "< 0.5 % of sqrt(gH)"))
        checks += [check("L2 pressure error", ep, TARGET_P), check("spurious speed", ev, TARGET_V)]
    setup = (f"Water H = {H} m deep in a tank 2 m wide and 1 m tall (walls left, right, bottom; "
             f"free slip), g = {G} m/s2, rho0 = {RHO:g} kg/m3, c0 = 29.7 m/s = 10 sqrt(gH), run "
             f"for 10 s from the hydrostatic start of the solver (docs/formulation.md Sec. 8: "
             f"no gravity ramp, unlike Adami et al.). Pressure error: relative L2 over the fluid "
             f"particles, sqrt(sum (p - rho0 g (H - y))^2 / sum (rho0 g (H - y))^2), at every "
             f"HDF5 frame (every 0.5 s) after the settling time t = {SETTLE:g} s; the worst "
             f"frame is reported. Spurious speed: the largest particle speed in any CSV row "
             f"(every 0.01 s) over the whole run, divided by sqrt(gH) (the target's measure: it "
             f"includes the start-up transient of the first 0.5 s), and the same after the "
             f"settling time. Wall sensor: the [[probe.segment]] on the left wall over "
             f"0.1 <= y <= 0.3 m (the averaging rule of the Buchner case), its CSV mean after the "
             f"settling time against rho0 g (H - 0.2 m). Case file `{CASE}`.")
    notes = []
    for r in main:
        c = r.csv()
        v = c["max_speed"] / math.sqrt(G * H)
        late = (c["time"] >= SETTLE) & (v > TARGET_V)
        ke = c["kinetic_energy"]
        k2 = np.argmin(np.abs(c["time"] - 2.0))
        first = f"first exceeds 0.5 % of sqrt(gH) after the settling time at t = {c['time'][late][0]:.2f} s" \
            if late.any() else "stays below 0.5 % of sqrt(gH) after the settling time"
        notes.append(f"dx = {r.meta['dx']:g} m: the largest speed {first}; the kinetic energy goes "
                     f"from {ke[k2]:.3g} J/m at t = 2 s to {np.max(ke[k2:]):.3g} J/m (largest "
                     f"later value) and {ke[-1]:.3g} J/m at the end.")
    for r in (r for r in rs if r.meta["variant"] == "no-reconstructed"):
        notes.append(f"The case file sets `stabilisation.reconstructed_viscosity = 1.0` "
                     f"(docs/formulation.md, Sec. 5). The same run at dx = {r.meta['dx']:g} m without "
                     f"it (the global default, 0; run '{r.label}', reached t = {r.reached():g} s): "
                     f"worst L2 pressure error {pct(pressure_error(r)[0])}, max speed "
                     f"{pct(speed_error(r))} of sqrt(gH). There an odd-even mode of the particle "
                     f"layers along the side walls (alternate columns sliding up and down) grows "
                     f"after the start-up transient: the MLS gradient does not see it and the nodal "
                     f"artificial viscosity (0.05) damps it too weakly. The reconstructed form damps "
                     f"that mode fully and leaves a linear velocity field alone.")
    if any("first exceeds" in n for n in notes):
        notes.append("Where the kinetic energy grows after the start-up transient has decayed, the "
                     "column is not at rest but unstable: some mode that the stabilised scheme's "
                     "dissipation does not damp grows (docs/formulation.md, Sec. 7, explains why "
                     "an undamped mode grows under the explicit midpoint rule, by "
                     "1 + (omega dt)^4 / 8 per step).")
    return dict(setup=setup, figures=[figname],
                tables=[dict(title="Pressure and spurious speed",
                             columns=["dx [m]", "H/dx", "fluid particles", "particles", "reached t [s]",
                                      "L2 pressure error", "worst at t [s]", "max speed / sqrt(gH)",
                                      f"same, t >= {SETTLE:g} s", "wall sensor error",
                                      "wall time [s]"], rows=rows),
                        dict(title="Observed order", columns=["dx", "pressure error", "speed"],
                             rows=orders),
                        dict(title=f"MLS variants at dx = {dxs[0]:g} m",
                             columns=["variant", "dx [m]", "L2 pressure error", "max speed / sqrt(gH)",
                                      "run", "wall time [s]"], rows=var_rows)],
                targets=targets, checks=checks, notes=notes,
                ran=", ".join(f"dx = {r.meta['dx']:g} m (H/dx = {H / r.meta['dx']:g}) to t = {r.reached():g} s"
                              for r in main))
