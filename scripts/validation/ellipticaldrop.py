"""Elliptical drop (Monaghan 1994) against the ODE of analytic-benchmarks.md."""
import numpy as np

from .common import (OPT, Run, check, fmt, order_rows, pct, plt, run_status, save_figure,
                     target_below, variant_rows, variant_runs, wall_time)

TITLE = "Elliptical drop (Monaghan 1994)"
IMPLEMENTED = True
# The columns of this case's MLS-variants table that measure its error (smaller is better):
# the report's cross-case comparison of the variants reads them.
VARIANT_MEASURES = ("error",)
CASE = "cases/ellipticaldrop.toml"
T_END = 0.0076
A0 = 100.0
TARGET = 0.01
# Fast variant (dx = 0.05, to t = 0.0076 s): measured semi-major axis error 2.8 % (this script,
# --quick). Without the pressure the drop would keep the initial strain (the axis grows as
# e^{A0 t} = 2.14 instead of 1.94, 10 %); the limit lies between the two.
QUICK_LIMIT = 0.06


def ode(t_end, n=20000):
    """RK4 of dA/dt = A^2 (a^4 - 1)/(a^4 + 1), da/dt = -a A, A(0) = A0, a(0) = 1."""
    def f(y):
        A, a = y
        return np.array([A * A * (a ** 4 - 1) / (a ** 4 + 1), -a * A])
    y = np.array([A0, 1.0])
    h = t_end / n
    ts, ys = [0.0], [y.copy()]
    for k in range(n):
        k1 = f(y)
        k2 = f(y + 0.5 * h * k1)
        k3 = f(y + 0.5 * h * k2)
        k4 = f(y + h * k3)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        ts.append((k + 1) * h)
        ys.append(y.copy())
    return np.array(ts), np.array(ys)


def resolutions():
    return [0.05] if OPT.quick else [0.04, 0.02, 0.01]


def runs():
    out = []
    for k, dx in enumerate(resolutions()):
        out.append(Run("ellipticaldrop", f"dx{dx:g}", CASE, [f"particles.spacing={dx:g}"], dx=dx,
                       variant="W-full"))
        if k == 0 and not OPT.quick:  # the MLS variants at the coarsest resolution
            out += variant_runs("ellipticaldrop", f"dx{dx:g}", CASE, [f"particles.spacing={dx:g}"],
                                dx=dx)
    return out


def axes(run):
    """(t, semi-major along y, semi-minor along x) from the HDF5 frames: the outermost particle
    plus dx/2, as for the initial disc (1 at t = 0)."""
    out = []
    for t, _ in run.frames():
        _, d = run.frame_at(t)
        x = d["points"]
        out.append((t, np.max(np.abs(x[:, 1])) + 0.5 * run.meta["dx"],
                    np.max(np.abs(x[:, 0])) + 0.5 * run.meta["dx"]))
    return np.array(out)


def error(run, ts, ys):
    ax = axes(run)
    k = np.argmin(np.abs(ax[:, 0] - T_END))
    exact = 1.0 / np.interp(ax[k, 0], ts, ys[:, 1])
    return abs(ax[k, 1] - exact) / exact, ax[k, 1], exact, ax[k, 0]


def analyse(rs, figdir):
    ts, ys = ode(T_END)
    main = sorted([r for r in rs if r.meta["variant"] == "W-full"], key=lambda r: -r.meta["dx"])
    rows, err = [], {}
    for r in main:
        s = r.summary()
        e, b, bx, tf = error(r, ts, ys)
        err[r.meta["dx"]] = e
        rows.append([fmt(r.meta["dx"]), fmt(s["fluid_particles"]), f"{tf:g}", fmt(b, 5), fmt(bx, 5),
                     pct(e), run_status(s), wall_time(s)])
    dxs = [r.meta["dx"] for r in main]
    orders = order_rows(err, zip(dxs, dxs[1:]), lambda a, b: a / b)
    var_rows = variant_rows([r for r in rs if r.meta["dx"] == dxs[0]], "dx",
                            lambda r: [pct(error(r, ts, ys)[0])])
    p = plt()
    fig, (a1, a2) = p.subplots(1, 2, figsize=(10, 4))
    a1.plot(ts * 1e3, 1 / ys[:, 1], "k-", lw=2, label="ODE: semi-major 1/a")
    a1.plot(ts * 1e3, ys[:, 1], "k--", lw=1, label="ODE: semi-minor a")
    for r in main:
        ax = axes(r)
        l, = a1.plot(ax[:, 0] * 1e3, ax[:, 1], "o", ms=3, mfc="none", label=f"dx = {r.meta['dx']:g}")
        a1.plot(ax[:, 0] * 1e3, ax[:, 2], "s", ms=3, mfc="none", color=l.get_color())
    a1.set_xlabel("t [ms]")
    a1.set_ylabel("semi-axes [m]")
    a1.legend(fontsize=8)
    a1.grid(alpha=0.3)
    fin = main[-1]
    _, d = fin.frame_at(T_END)
    a2.plot(d["points"][:, 0], d["points"][:, 1], ".", ms=0.5)
    th = np.linspace(0, 2 * np.pi, 200)
    a_end = np.interp(T_END, ts, ys[:, 1])
    a2.plot(a_end * np.cos(th), np.sin(th) / a_end, "r-", lw=1, label="ODE ellipse")
    a2.set_aspect("equal")
    a2.set_title(f"t = {T_END * 1e3:g} ms, dx = {fin.meta['dx']:g}", fontsize=9)
    a2.legend(fontsize=8)
    figname = save_figure(fig, figdir, "ellipticaldrop")
    targets, checks = [], []
    if OPT.quick:
        e = err[dxs[0]]
        checks.append(check("semi-major axis error at t = 0.0076 s", e, QUICK_LIMIT))
    else:
        e = err[dxs[-1]]
        targets.append(target_below(f"semi-major axis at t = 0.0076 s vs the ODE, dx = {dxs[-1]:g}",
                                    e, TARGET, "< 1 %"))
        checks.append(check("semi-major axis error", e, TARGET))
    setup = ("A unit disc (box [-1, 1]^2 cut by `inside = \"x^2 + y^2 < 1\"`) of inviscid fluid, "
             "rho0 = 1, c0 = 1400 m/s, gamma = 7, no walls, no gravity, with u = -100 x, v = 100 y and "
             "p = rho0 A0^2 (1 - x^2 - y^2) / 2 from the region's `velocity` and `pressure` expressions; "
             "default stabilised mode. The ODE of analytic-benchmarks.md is integrated by RK4 (20000 "
             "steps). Semi-major axis: the largest |y| of a particle plus dx/2 (1 at t = 0), from the "
             "HDF5 frame at t = 0.0076 s. Error: |b - 1/a(t)| / (1/a(t)). "
             f"Case file `{CASE}`.")
    return dict(setup=setup, figures=[figname],
                tables=[dict(title="Semi-axes at t = 0.0076 s",
                             columns=["dx [m]", "particles", "frame t [s]", "semi-major b [m]",
                                      "1/a (ODE) [m]", "error", "run", "wall time [s]"], rows=rows),
                        dict(title="Observed order", columns=["dx", "order"], rows=orders),
                        dict(title=f"MLS variants at dx = {dxs[0]:g}",
                             columns=["variant", "dx", "error", "run", "wall time [s]"], rows=var_rows)],
                targets=targets, checks=checks, notes=[],
                ran=", ".join(f"dx = {r.meta['dx']:g} ({r.summary()['fluid_particles']} particles)"
                              for r in main))
