"""The two-fluid dam break (cases/dambreak2fluid.toml): fronts and the time they meet."""
import numpy as np

from .common import (OPT, Run, check, fmt, observed_order, plt, save_figure, variant_rows,
                     variant_runs, wall_time)

TITLE = "Two-fluid dam break: fronts and the time they meet (convergence)"
IMPLEMENTED = True
# The columns of this case's MLS-variants table that measure its error (smaller is better):
# the report's cross-case comparison of the variants reads them.
VARIANT_MEASURES = ("difference [s]",)
CASE = "cases/dambreak2fluid.toml"
T_END = 0.45  # s: the fronts meet near 0.37 s
# Fast variant (dx = 0.08 m): measured meeting time 0.369 s (this script, --quick). Without a
# pressure gradient the columns fall without spreading and never meet (nan), a wrong sign of
# (9) blows them apart at once; the limit is the measured value +- 10 %.
QUICK_MEET = (0.33, 0.41)


def resolutions():
    return [0.08] if OPT.quick else [0.08, 0.04, 0.02]


def runs():
    out = []
    for k, dx in enumerate(resolutions()):
        sets = [f"particles.spacing={dx:g}", f"time.end={T_END:g}", "output.interval=0.1",
                "output.csv_interval=0.002", 'output.formats=["hdf5"]']
        out.append(Run("dambreak2fluid", f"dx{dx:g}", CASE, sets, dx=dx, variant="W-full"))
        if k == 0 and not OPT.quick:  # the MLS variants at the coarsest resolution
            out += variant_runs("dambreak2fluid", f"dx{dx:g}", CASE, sets, dx=dx)
    return out


def fronts(run):
    """t, the right edge of A and the left edge of B (outermost particle plus dx/2)."""
    c = run.csv()
    h = 0.5 * run.meta["dx"]
    return c["time"], c["front_max_x_A"] + h, c["front_min_x_B"] - h


def meet_time(run):
    """First time the two edges touch, interpolated linearly between CSV rows (every 2 ms)."""
    t, a, b = fronts(run)
    gap = b - a
    k = np.argmax(gap <= 0)
    if gap[k] > 0:
        return float("nan")
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (t[k] - t[k - 1]) * gap[k - 1] / (gap[k - 1] - gap[k]))


def analyse(rs, figdir):
    main = sorted([r for r in rs if r.meta["variant"] == "W-full"], key=lambda r: -r.meta["dx"])
    rows, tm = [], {}
    T_CMP = 0.25  # s: the fronts compared before they meet
    for r in main:
        s = r.summary()
        t, a, b = fronts(r)
        tm[r.meta["dx"]] = (meet_time(r), float(np.interp(T_CMP, t, a)), float(np.interp(T_CMP, t, b)))
        rows.append([fmt(r.meta["dx"]), fmt(1.0 / r.meta["dx"]), fmt(s["fluid_particles"]),
                     fmt(s["particles"]), f"{r.reached():g}", fmt(tm[r.meta["dx"]][0], 4),
                     fmt(tm[r.meta["dx"]][1], 4), fmt(tm[r.meta["dx"]][2], 4), wall_time(s)])
    order_rows = []
    dxs = [r.meta["dx"] for r in main]
    for a, b, c in zip(dxs, dxs[1:], dxs[2:]):
        for j, what in enumerate(["meeting time", f"front of A at t = {T_CMP:g} s",
                                  f"front of B at t = {T_CMP:g} s"]):
            d1, d2 = abs(tm[a][j] - tm[b][j]), abs(tm[b][j] - tm[c][j])
            order_rows.append([what, f"{a:g} / {b:g} / {c:g}", fmt(d1), fmt(d2),
                               fmt(observed_order(d1, d2, b / c))])
    var_rows = variant_rows([r for r in rs if r.meta["dx"] == dxs[0]], "dx",
                            lambda r: [fmt(meet_time(r), 4),
                                       fmt(abs(meet_time(r) - tm[dxs[-1]][0]), 3)])
    p = plt()
    fig, ax = p.subplots(figsize=(7, 4.5))
    for r in main:
        t, a, b = fronts(r)
        l, = ax.plot(t, a, label=f"dx = {r.meta['dx']:g} m (a/dx = {1 / r.meta['dx']:g})")
        ax.plot(t, b, color=l.get_color(), ls="--")
        ax.axvline(meet_time(r), color=l.get_color(), lw=0.6, ls=":")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("front position x [m] (solid: A, dashed: B)")
    ax.set_xlim(0, T_END)
    ax.set_ylim(0.9, 3.1)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    figname = save_figure(fig, figdir, "dambreak2fluid")
    checks, targets, notes = [], [], []
    if OPT.quick:
        m = tm[dxs[0]][0]
        checks.append(check("meeting time [s]", m, list(QUICK_MEET),
                            ok=QUICK_MEET[0] < m < QUICK_MEET[1]))
    elif len(dxs) >= 3:
        d1, d2 = abs(tm[dxs[0]][0] - tm[dxs[1]][0]), abs(tm[dxs[1]][0] - tm[dxs[2]][0])
        conv = d2 < d1
        targets.append(dict(what="meeting time converges (successive differences shrink)",
                            value=f"{fmt(d1)} s then {fmt(d2)} s", target="converging",
                            met=conv, note="" if conv else "the differences do not shrink"))
        checks.append(check("meeting time differences shrink", [d1, d2], "d2 < d1", ok=conv))
    notes.append("No experiment exists for this case (the paper's set-up figure is missing from "
                 "our copy, docs/dambreak2fluid.md): this is a self-convergence study only.")
    setup = ("The headline case (docs/dambreak2fluid.md): fluids of 1000 and 2000 kg/m3 in 1 m x 2 m "
             "columns at both ends of a 4 m tank, released at t = 0, run to "
             f"t = {T_END:g} s at dx = {', '.join(f'{d:g}' for d in dxs)} m. Fronts: the largest x of "
             "fluid A plus dx/2 and the smallest x of fluid B minus dx/2 (CSV, every 2 ms); they "
             "meet when the two edges touch (linear interpolation of the gap between rows). "
             "Observed order p = ln(abs(q1 - q2) / abs(q2 - q3)) / ln 2 for the three resolutions. "
             f"Case file `{CASE}` with --set overrides.")
    return dict(setup=setup, figures=[figname],
                tables=[dict(title="Fronts and meeting time",
                             columns=["dx [m]", "a/dx", "fluid particles", "particles", "reached t [s]",
                                      "meeting time [s]", f"A front at {T_CMP:g} s [m]",
                                      f"B front at {T_CMP:g} s [m]", "wall time [s]"], rows=rows),
                        dict(title="Observed order", columns=["quantity", "dx [m]", "abs(q1 - q2)",
                                                              "abs(q2 - q3)", "observed order"],
                             rows=order_rows),
                        dict(title=f"MLS variants at dx = {dxs[0]:g} m (difference: to the finest W-full meeting time)",
                             columns=["variant", "dx [m]", "meeting time [s]", "difference [s]", "run",
                                      "wall time [s]"], rows=var_rows)],
                targets=targets, checks=checks, notes=notes,
                ran=", ".join(f"dx = {r.meta['dx']:g} m to t = {r.reached():g} s" for r in main))
