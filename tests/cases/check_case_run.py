#!/usr/bin/python3
"""Checks of a finished mlsph-run: its summary JSON and CSV time series.

    check_case_run.py OUTDIR BASENAME --fluids A B --end T

Fails (exit 1) unless: the run ended normally at its end time; no particle was lost; no fluid
particle came closer to a wall than the solver's margin; each fluid's mass is constant (to
round-off: masses are fixed per particle, so the sum can only change by summation order); the
total energy never rose above its start by more than 1 % of the initial potential energy (above
the lowest fluid particle); no value in the time series is NaN. The checks shared with
tests/stress/check_stress_run.py are in tests/support/run_checks.py.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from run_checks import (argument_parser, energy_rise, load_run, series_problems,  # noqa: E402
                        summary_problems)


def main():
    ap = argument_parser()
    ap.add_argument("--max-escaped", type=int, default=0)
    a = ap.parse_args()
    s, rows = load_run(a.outdir, a.basename)
    problems = summary_problems(s, a.end, max_escaped=a.max_escaped)
    rise = energy_rise(s)
    if rise > 0.01:
        problems.append(f"total energy rose by {rise:.3%} of the potential energy")
    problems += series_problems(rows)
    for fl in a.fluids:
        m = [float(r["mass_" + fl]) for r in rows]
        if max(m) - min(m) > 1e-12 * max(m):
            problems.append(f"mass of {fl} varies in the time series: {min(m)} .. {max(m)}")
    print(f"{a.basename}: {s['steps']} steps to t = {s['simulated_time']}, energy rise {rise:.3e}, "
          f"closest wall approach {s['min_wall_distance_dx']:.3f} dx, fallbacks {s['mls_fallbacks']}, "
          f"wall corrections {s['wall_corrections']}")
    if problems:
        print("FAILED:\n  " + "\n  ".join(problems))
        sys.exit(1)


if __name__ == "__main__":
    main()
