#!/usr/bin/python3
"""Checks of a finished mlsph-run: its summary JSON and CSV time series.

    check_case_run.py OUTDIR BASENAME --fluids A B --end T

Fails (exit 1) unless: the run ended normally at its end time; no particle was lost; no fluid
particle came closer to a wall than the solver's margin; each fluid's mass is constant (to
round-off: masses are fixed per particle, so the sum can only change by summation order); the
total energy never rose above its start by more than 1 % of the initial potential energy (above
the lowest fluid particle); no value in the time series is NaN.
"""
import argparse
import csv
import json
import math
import os
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("outdir")
    ap.add_argument("basename")
    ap.add_argument("--fluids", nargs="+", required=True)
    ap.add_argument("--end", type=float, required=True)
    ap.add_argument("--max-escaped", type=int, default=0)
    a = ap.parse_args()
    problems = []
    with open(os.path.join(a.outdir, a.basename + "_summary.json")) as f:
        s = json.load(f)
    if s["exit_code"] != 0:
        problems.append(f"exit code {s['exit_code']}: {s['error']}")
    if abs(s["simulated_time"] - a.end) > 1e-9 * a.end:
        problems.append(f"stopped at t = {s['simulated_time']} instead of {a.end}")
    if s["particles_lost"] != 0:
        problems.append(f"{s['particles_lost']} particles lost")
    if s["particles_escaped"] > a.max_escaped:
        problems.append(f"{s['particles_escaped']} particles escaped over a wall")
    if s["min_wall_distance_dx"] < s["wall_margin_dx"] * (1 - 1e-9):
        problems.append(f"a fluid particle came within {s['min_wall_distance_dx']} dx of a wall "
                        f"(margin {s['wall_margin_dx']} dx)")
    for name, dm in zip(s["fluids"], s["mass_change"]):
        if abs(dm) > 1e-12:
            problems.append(f"mass of fluid {name} changed by {dm}")
    rise = (s["energy_max"] - s["energy_start"]) / s["energy_scale"]
    if rise > 0.01:
        problems.append(f"total energy rose by {rise:.3%} of the potential energy")
    rows = list(csv.DictReader(open(os.path.join(a.outdir, a.basename + "_globals.csv"))))
    if len(rows) < 3:
        problems.append(f"only {len(rows)} rows in the time series")
    for r in rows:
        for k, v in r.items():
            if not math.isfinite(float(v)):
                problems.append(f"non-finite {k} at t = {r['time']}")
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
