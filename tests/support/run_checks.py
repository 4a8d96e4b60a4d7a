"""Checks of a finished mlsph-run shared by tests/cases/check_case_run.py and
tests/stress/check_stress_run.py: its NAME_summary.json and NAME_globals.csv.

Each check returns a list of problems (strings); an empty list means it passed. The entry points
decide which checks apply and with which limits, print, and set the exit code.
"""
import argparse
import csv
import json
import math
import os


def argument_parser():
    """The arguments every checker takes: OUTDIR BASENAME --fluids A [B ...] --end T."""
    ap = argparse.ArgumentParser()
    ap.add_argument("outdir")
    ap.add_argument("basename")
    ap.add_argument("--fluids", nargs="+", required=True)
    ap.add_argument("--end", type=float, required=True)
    return ap


def load_run(outdir, basename):
    """The run's summary (dict) and its time series (a list of dicts of strings)."""
    with open(os.path.join(outdir, basename + "_summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(outdir, basename + "_globals.csv")) as f:
        rows = list(csv.DictReader(f))
    return summary, rows


def summary_problems(s, end, max_escaped=None):
    """The run ended normally at `end`; no particle was lost; no fluid particle came closer to a
    wall than the solver's margin; each fluid's mass is constant to round-off (masses are fixed
    per particle, so the sum can only change by summation order). With `max_escaped`, at most
    that many particles were thrown over a wall (None: any number)."""
    problems = []
    if s["exit_code"] != 0:
        problems.append(f"exit code {s['exit_code']}: {s['error']}")
    if abs(s["simulated_time"] - end) > 1e-9 * end:
        problems.append(f"stopped at t = {s['simulated_time']} instead of {end}")
    if s["particles_lost"] != 0:
        problems.append(f"{s['particles_lost']} particles lost")
    if max_escaped is not None and s["particles_escaped"] > max_escaped:
        problems.append(f"{s['particles_escaped']} particles escaped over a wall")
    if s["min_wall_distance_dx"] < s["wall_margin_dx"] * (1 - 1e-9):
        problems.append(f"a fluid particle came within {s['min_wall_distance_dx']} dx of a wall "
                        f"(margin {s['wall_margin_dx']} dx)")
    for name, dm in zip(s["fluids"], s["mass_change"]):
        if abs(dm) > 1e-12:
            problems.append(f"mass of fluid {name} changed by {dm}")
    # The push-out's firing rate: its corrections over the fluid particle-steps of the run
    n = s["fluid_particles"] * s["steps"]
    rate = s["wall_corrections"] / n if n else 0.0
    if abs(s["wall_corrections_per_fluid_step"] - rate) > 1e-12 * max(rate, 1e-300):
        problems.append(f"wall_corrections_per_fluid_step {s['wall_corrections_per_fluid_step']} is "
                        f"not wall_corrections / (fluid particles x steps) = {rate}")
    return problems


def energy_rise(s):
    """The largest rise of the total energy above its start, over the potential-energy scale."""
    return (s["energy_max"] - s["energy_start"]) / s["energy_scale"]


def series_problems(rows):
    """At least 3 rows in the time series, and no value in it NaN or infinite."""
    problems = []
    if len(rows) < 3:
        problems.append(f"only {len(rows)} rows in the time series")
    for r in rows:
        for k, v in r.items():
            if not math.isfinite(float(v)):
                problems.append(f"non-finite {k} at t = {r['time']}")
    return problems
