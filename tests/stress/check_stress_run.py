#!/usr/bin/python3
"""Checks of a stress run (tests/stress/CMakeLists.txt, docs/robustness.md).

    check_stress_run.py OUTDIR BASENAME --fluids A B --end T [--max-volume-drift 0.01]
                        [--max-energy-rise 0.01]

Fails (exit 1) unless: the run ended normally at its end time; no particle was lost and no fluid
particle came closer to a wall than the solver's margin (no penetration); each fluid's mass is
constant to round-off; no value in the time series is NaN; and each fluid's volume stayed within
--max-volume-drift of its start at every row. The default 1 % is the weakly compressible design
criterion: every stress case has c0 >= 10 U_max, so density (and, with constant masses, volume)
varies by about Ma^2 = 1 %. Particles thrown over a wall are allowed. With --max-energy-rise R the
total energy must also never exceed its start by more than R times the potential-energy scale
(the energy of a closed system cannot rise; 1 % is the solver's acceptance criterion). Without it
the rise is only printed: the two-fluid row at coarse resolution gains energy
(docs/robustness.md), which the stress matrix reports. The checks shared with
tests/cases/check_case_run.py are in tests/support/run_checks.py.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from run_checks import (argument_parser, energy_rise, load_run, series_problems,  # noqa: E402
                        summary_problems)


def main():
    ap = argument_parser()
    ap.add_argument("--max-volume-drift", type=float, default=0.01)
    ap.add_argument("--max-energy-rise", type=float, default=None)
    a = ap.parse_args()
    s, rows = load_run(a.outdir, a.basename)
    problems = summary_problems(s, a.end)  # particles thrown over a wall are allowed
    problems += series_problems(rows)
    for fl in a.fluids:
        v = [float(r["volume_" + fl]) for r in rows]
        worst = max(abs(x / v[0] - 1.0) for x in v)
        print(f"{a.basename}: volume of {fl} within {worst:.3%} of its start "
              f"(limit {a.max_volume_drift:.1%})")
        if not worst <= a.max_volume_drift:
            problems.append(f"volume of {fl} drifted by {worst:.3%}")
    rise = energy_rise(s)
    limit = ("not checked" if a.max_energy_rise is None else f"limit {a.max_energy_rise:.1%}")
    print(f"{a.basename}: {s['steps']} steps to t = {s['simulated_time']}, closest wall approach "
          f"{s['min_wall_distance_dx']:.3f} dx, lost {s['particles_lost']}, escaped "
          f"{s['particles_escaped']}, energy rise {rise:.3%} of the potential energy ({limit})")
    if a.max_energy_rise is not None and not rise <= a.max_energy_rise:
        problems.append(f"total energy rose {rise:.3%} of the potential energy above its start")
    for p in problems:
        print("FAIL:", p)
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
