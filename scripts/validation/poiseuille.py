"""Start-up plane Poiseuille flow (Morris, Fox & Zhu 1997) against the series solution."""
import math

import numpy as np

from .common import (OPT, Run, check, fmt, order_rows, pct, plt, run_status, save_figure,
                     target_below, variant_rows, variant_runs, wall_time)

TITLE = "Start-up plane Poiseuille flow (Morris, Fox & Zhu 1997)"
IMPLEMENTED = True
# The columns of this case's MLS-variants table that measure its error (smaller is better):
# the report's cross-case comparison of the variants reads them.
VARIANT_MEASURES = ("steady L2 error",)
CASE = "cases/poiseuille.toml"
D, NU, F = 1.0e-3, 1.0e-6, 2.0e-4
UMAX = F * D * D / (8 * NU)
TIMES = [0.02, 0.05, 0.1, 1.0]   # s; the slowest mode decays as exp(-pi^2 nu t / d^2): 5e-5 at 1 s
TARGET = 0.01
# Fast variant (d/dx = 20, the case file's normalised Morris operator): measured steady L2 error
# 0.41 % (this script, --quick); the MLS operator gives 9.0 % there (an odd-even zigzag between
# particle layers), the plain Morris operator 3.2 % (its lattice bias, docs/formulation.md), and
# free-slip walls (no drag) a plug flow growing as F t, several hundred per cent at 1 s. The
# limit is twice the measured value: it catches a lost normalisation or a broken wall term.
QUICK_LIMIT = 0.008
# The viscous operators compared at the first two resolutions (the case file uses the first).
OPERATORS = ["morris_normalised", "mls", "morris"]


def series(y, t, terms=50):
    u = F / (2 * NU) * y * (D - y)
    for n in range(terms):
        k = 2 * n + 1
        u -= (4 * F * D * D / (NU * math.pi ** 3 * k ** 3) * np.sin(k * math.pi * y / D)
              * math.exp(-(k * math.pi) ** 2 * NU * t / (D * D)))
    return u


def lattice_moment(h_over_dx=1.3):
    """-(1/2) sum_j V_j (dW/dr / r) r^4 / (r^2 + 0.01 h^2) of Wendland C2 on a square lattice: the
    factor by which the plain Morris Laplacian misses (docs/formulation.md, Sec. 4)."""
    h, m = h_over_dx, 0.0
    for a in range(-3, 4):
        for b in range(-3, 4):
            r2 = float(a * a + b * b)
            q = math.sqrt(r2) / h
            if r2 == 0 or q >= 2:
                continue
            dwr = -5 * 7 / (4 * math.pi * h ** 2) * (1 - q / 2) ** 3 / h ** 2  # (dW/dr) / r
            m -= 0.5 * dwr * r2 * r2 / (r2 + 0.01 * h * h)
    return m


def resolutions():
    return [20] if OPT.quick else [20, 40, 80]


def runs():
    out = []
    for k, n in enumerate(resolutions()):
        sets = [f"particles.spacing={D / n:.10g}"]
        out.append(Run("poiseuille", f"n{n}", CASE, sets, n=n, variant="W-full", op=OPERATORS[0]))
        if k <= 1 and not OPT.quick:
            for op in OPERATORS[1:]:
                out.append(Run("poiseuille", f"n{n}-{op}", CASE,
                               sets + [f"physics.viscous_operator={op}"], n=n, variant=f"op {op}",
                               op=op))
        if k == 0 and not OPT.quick:
            out += variant_runs("poiseuille", f"n{n}", CASE, sets, n=n)
    return out


def l2(run, t):
    """Relative L2 error of u over the fluid particles at the frame nearest t, over u_max."""
    tf, d = run.frame_at(t)
    y = d["points"][:, 1]
    u = d["velocity"][:, 0]
    return math.sqrt(np.mean((u - series(y, tf)) ** 2)) / UMAX, tf, d


def zigzag(run, t):
    """Odd-even amplitude of the layer-averaged profile: mean |u_k - (u_{k-1} + u_{k+1}) / 2|
    over the particle layers, over u_max (the exact profile's own second difference is
    F dx^2 / (2 nu), 0.5 % of u_max or less at d/dx >= 20)."""
    _, d = run.frame_at(t)
    dx = D / run.meta["n"]
    k = np.floor(d["points"][:, 1] / dx).astype(int)
    n = run.meta["n"]
    u = np.array([np.mean(d["velocity"][k == j, 0]) for j in range(n)])
    return float(np.mean(np.abs(u[1:-1] - 0.5 * (u[:-2] + u[2:])))) / UMAX


def analyse(rs, figdir):
    main = sorted([r for r in rs if r.meta["variant"] == "W-full"], key=lambda r: r.meta["n"])
    rows, err = [], {}
    for r in main:
        s = r.summary()
        es = [l2(r, t)[0] for t in TIMES]
        err[r.meta["n"]] = es[-1]
        rows.append([fmt(r.meta["n"]), fmt(s["fluid_particles"]), fmt(s["particles"])]
                    + [pct(e) for e in es]
                    + [pct(zigzag(r, TIMES[-1])), run_status(s), wall_time(s)])
    ns = [r.meta["n"] for r in main]
    orders = order_rows(err, zip(ns, ns[1:]), lambda a, b: b / a)
    op_rows = []
    for r in sorted([r for r in rs if "op" in r.meta and (r.meta["variant"] == "W-full"
                                                         or r.meta["variant"].startswith("op "))],
                    key=lambda r: (OPERATORS.index(r.meta["op"]), r.meta["n"])):
        if r.meta["n"] > 40:
            continue
        s = r.summary()
        op_rows.append([f"`{r.meta['op']}`", fmt(r.meta["n"]), pct(l2(r, TIMES[-1])[0]),
                        pct(zigzag(r, TIMES[-1])), run_status(s), wall_time(s),
                        fmt(s["particle_steps_per_second"], 3)])
    var_rows = variant_rows([r for r in rs if r.meta["n"] == ns[0]
                             and not r.meta["variant"].startswith("op ")], "n",
                            lambda r: [pct(l2(r, TIMES[-1])[0])])
    p = plt()
    fig, ax = p.subplots(figsize=(7, 4.5))
    yy = np.linspace(0, D, 200)
    fin = main[-1]
    for t in TIMES:
        _, tf, d = l2(fin, t)
        l, = ax.plot(series(yy, tf) * 1e6, yy * 1e3, "-", lw=1.5, label=f"series, t = {tf:g} s")
        ax.plot(d["velocity"][:, 0] * 1e6, d["points"][:, 1] * 1e3, ".", ms=2, color=l.get_color())
    ax.set_xlabel("u [um/s]")
    ax.set_ylabel("y [mm]")
    ax.set_title(f"d/dx = {fin.meta['n']} (dots: particles)", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    figname = save_figure(fig, figdir, "poiseuille")
    targets, checks = [], []
    e = err[ns[-1]]
    if OPT.quick:
        checks.append(check("steady L2 error", e, QUICK_LIMIT))
    else:
        targets.append(target_below(f"L2 error of the steady profile (t = 1 s), d/dx = {ns[-1]}",
                                    e, TARGET, "< 1 %"))
        checks.append(check("steady L2 error", e, TARGET))
    setup = (f"Channel d = {D * 1e3:g} mm between no-slip walls (`walls.condition = \"no_slip\"`, "
             f"three layers), periodic in x over 0.5 d, water rho0 = 1000 kg/m3, nu = {NU:g} m2/s, "
             f"at rest at t = 0 and driven by the body force F = {F:g} m/s2 along x "
             f"(`physics.gravity`), u_max = F d^2 / (8 nu) = {UMAX:g} m/s; viscous term: the "
             f"normalised pairwise Morris operator (`physics.viscous_operator = \"{OPERATORS[0]}\"`, "
             f"docs/formulation.md, Sec. 4); c0 = 100 u_max, no "
             f"density diffusion (the case file says why). Error: sqrt(mean((u - u_series)^2)) / "
             f"u_max over the fluid particles at the HDF5 frames nearest t = "
             f"{', '.join(f'{t:g}' for t in TIMES)} s; series of analytic-benchmarks.md with 50 "
             f"terms. Case file `{CASE}`.")
    return dict(setup=setup, figures=[figname],
                tables=[dict(title="L2 error of the velocity profile / u_max",
                             columns=["d/dx", "fluid particles", "particles"]
                             + [f"t = {t:g} s" for t in TIMES] + ["odd-even amplitude (steady)", "run",
                                                                  "wall time [s]"], rows=rows),
                        dict(title="Observed order (steady profile)", columns=["d/dx", "order"],
                             rows=orders),
                        dict(title="Viscous operators (`physics.viscous_operator`; the case file "
                                   "uses the first)",
                             columns=["operator", "d/dx", "steady L2 error", "odd-even amplitude",
                                      "run", "wall time [s]", "particle-steps/s"], rows=op_rows),
                        dict(title=f"MLS variants at d/dx = {ns[0]}",
                             columns=["variant", "d/dx", "steady L2 error", "run", "wall time [s]"],
                             rows=var_rows)],
                targets=targets, checks=checks, notes=[
                    "With the paper's viscous term (`mls`) the profile departs from the series as "
                    "an odd-even zigzag between particle layers (column 'odd-even amplitude'): the "
                    "viscous force is the nodal quadrature of the MLS gradient of a stress that is "
                    "itself an MLS gradient (eqs. (9), (11)), and on a regular lattice the "
                    "symmetric MLS gradient of the 2 dx mode (-1)^k is zero, so that mode feels no "
                    "viscosity (the pairwise artificial viscosity would damp it, but it scales with "
                    "c0 h and is negligible here). The pairwise Morris operator sees the mode; as "
                    "printed (`morris`) it is a viscosity too small by the lattice sum of the "
                    f"kernel's second moment ({lattice_moment():.4f} at h = 1.3 dx, docs/formulation.md, Sec. 4), "
                    "an error that does not fall with dx at fixed h / dx; normalised by that sum "
                    "(`morris_normalised`) it converges. The odd-even amplitude of the exact "
                    "profile itself is F dx^2 / (2 nu) / u_max = 4 (dx / d)^2: 1 % at d/dx = 20, "
                    "0.25 % at 40."],
                ran=", ".join(f"d/dx = {r.meta['n']} to t = {r.reached():g} s" for r in main))
