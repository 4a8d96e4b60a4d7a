#!/usr/bin/python3
"""Plot the global time series (NAME_globals.csv) of an mlsph-run: fronts per fluid, energies,
and the free-surface heights of line probes.

    scripts/plot_timeseries.py OUT/NAME_globals.csv --out FIGURE.png

The series is read with mlsph.load (python/mlsph, imported from the repository).
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import mlsph  # noqa: E402

SUFFIX = "_globals.csv"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("csv")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    directory, file = os.path.split(a.csv)
    if not file.endswith(SUFFIX):
        sys.exit(f"plot_timeseries: {a.csv}: not a run's time series NAME{SUFFIX}")
    try:
        cols = mlsph.load(directory or ".", name=file[:-len(SUFFIX)]).series
    except FileNotFoundError as e:
        sys.exit(f"plot_timeseries: {e}")
    t = cols["time"]
    fig, ax = plt.subplots(1, 3, figsize=(14, 4))
    for k in cols:
        if k.startswith("front_max_x_"):
            ax[0].plot(t, cols[k], label="max x, " + k[len("front_max_x_"):])
        if k.startswith("front_min_x_"):
            ax[0].plot(t, cols[k], "--", label="min x, " + k[len("front_min_x_"):])
    ax[0].set_xlabel("t [s]")
    ax[0].set_ylabel("front position [m]")
    ax[0].legend(fontsize=8)
    e0 = cols["total_energy"][0]
    for k in ("kinetic_energy", "potential_energy", "internal_energy", "total_energy"):
        ax[1].plot(t, cols[k] - (cols["potential_energy"][0] if k == "potential_energy" else 0), label=k)
    ax[1].set_xlabel("t [s]")
    ax[1].set_ylabel("energy [J/m] (potential relative to t = 0)")
    ax[1].legend(fontsize=8)
    heights = [k for k in cols if k.startswith("height_")]
    for k in heights:
        ax[2].plot(t, cols[k], label=k)
    ax[2].set_xlabel("t [s]")
    ax[2].set_ylabel("free-surface height [m]")
    if heights:
        ax[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(a.out)


if __name__ == "__main__":
    main()
