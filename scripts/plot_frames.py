#!/usr/bin/python3
"""Plot particle frames written by mlsph-run (the HDF5 files of a run) as PNG images.

    scripts/plot_frames.py OUTDIR BASENAME [--times 0 0.5 1.0] [--field fluid|pressure|speed|density]
                           [--out PREFIX] [--xlim a b] [--ylim a b] [--grid]

For each requested time the nearest frame is drawn (fluid particles coloured by the field, wall
particles grey). --grid puts all requested times into one figure PREFIX_grid.png.
Runs under Debian's /usr/bin/python3 (numpy, matplotlib, h5py); reads the run with mlsph.load
(python/mlsph, imported from the repository).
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


def frames(outdir, base):
    """The run's HDF5 frames (mlsph.Frame: time, points, fields), in time order."""
    try:
        fr = mlsph.load(outdir, name=base).frames
    except FileNotFoundError as e:
        sys.exit(f"plot_frames: {e}")
    if not fr:
        sys.exit(f"plot_frames: no HDF5 frames of {base} in {outdir} (was hdf5 among [output] formats?)")
    return fr


def load(frame):
    d = frame.read()
    d["time"] = frame.time
    return d


def draw(ax, d, field, dx_marker, vmin=None, vmax=None):
    pts = d["points"]
    kind = d.get("kind")
    fluid = d["fluid"]
    wall = fluid < 0 if kind is None else kind == 1
    ax.scatter(pts[wall, 0], pts[wall, 1], s=dx_marker, c="0.6", marker="s", linewidths=0)
    fl = ~wall
    if field == "fluid":
        colours = np.array(["tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple"])
        c = colours[fluid[fl] % len(colours)]
        sc = ax.scatter(pts[fl, 0], pts[fl, 1], s=dx_marker, c=c, linewidths=0)
        return None
    if field == "speed":
        val = np.linalg.norm(d["velocity"][fl], axis=1)
    else:
        val = d[field][fl]
    sc = ax.scatter(pts[fl, 0], pts[fl, 1], s=dx_marker, c=val, cmap="viridis", vmin=vmin,
                    vmax=vmax, linewidths=0)
    return sc


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("outdir")
    ap.add_argument("basename")
    ap.add_argument("--times", type=float, nargs="*")
    ap.add_argument("--field", default="fluid")
    ap.add_argument("--out", default=None)
    ap.add_argument("--xlim", type=float, nargs=2)
    ap.add_argument("--ylim", type=float, nargs=2)
    ap.add_argument("--grid", action="store_true")
    ap.add_argument("--marker", type=float, default=2.0)
    a = ap.parse_args()
    fr = frames(a.outdir, a.basename)
    ft = [f.time for f in fr]
    times = a.times if a.times else ft
    chosen = []
    for t in times:
        k = int(np.argmin([abs(x - t) for x in ft]))
        chosen.append(fr[k])
    prefix = a.out or os.path.join(a.outdir, a.basename + "_" + a.field)
    data = [load(f) for f in chosen]
    if a.grid:
        n = len(data)
        cols = min(n, 3)
        rows = (n + cols - 1) // cols
        fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.9 * rows), squeeze=False)
        for ax in axes.flat[n:]:
            ax.axis("off")
        for ax, d in zip(axes.flat, data):
            draw(ax, d, a.field, a.marker)
            ax.set_title(f"t = {d['time']:.2f} s")
            ax.set_aspect("equal")
            if a.xlim:
                ax.set_xlim(*a.xlim)
            if a.ylim:
                ax.set_ylim(*a.ylim)
        fig.tight_layout()
        fig.savefig(prefix + "_grid.png", dpi=110)
        print(prefix + "_grid.png")
        return
    for d in data:
        fig, ax = plt.subplots(figsize=(6, 5.5))
        sc = draw(ax, d, a.field, a.marker)
        if sc is not None:
            fig.colorbar(sc, ax=ax, label=a.field)
        ax.set_aspect("equal")
        ax.set_title(f"{a.basename}  t = {d['time']:.3f} s")
        if a.xlim:
            ax.set_xlim(*a.xlim)
        if a.ylim:
            ax.set_ylim(*a.ylim)
        name = f"{prefix}_t{d['time']:07.3f}.png"
        fig.savefig(name, dpi=110)
        plt.close(fig)
        print(name)


if __name__ == "__main__":
    main()
