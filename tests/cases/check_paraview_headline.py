"""Runs scripts/paraview-headline on a run's output and checks its PNGs (run with /usr/bin/python3):

    check_paraview_headline.py SCRIPT OUTDIR PNGDIR --time T [--size WxH]

renders time T from the .xdmf and from the .pvd (each into its own folder under PNGDIR), and checks
that each of the four PNGs (fluid and pressure per format) exists, has the requested size and is
not blank: more than MIN_COLOURS distinct colours and more than MIN_INK of its pixels differing
from the white background. Measured on the coarse headline fixture (dx = 0.08 m) at t = 1.5 s
and 600x450: 9.5 % non-white pixels, 528 colours (fluid) and 2382 (pressure), the same from both
formats; the thresholds are about a fifth of that (2 %, 100 colours). Also checks
that a missing directory and a time outside the output's range exit 2.
"""
import argparse
import os
import subprocess
import sys

import matplotlib.image as mpimg
import numpy as np

MIN_INK = 0.02
MIN_COLOURS = 100

ap = argparse.ArgumentParser()
ap.add_argument("script")
ap.add_argument("outdir")
ap.add_argument("pngdir")
ap.add_argument("--time", type=float, default=1.5)
ap.add_argument("--size", default="600x450")
a = ap.parse_args()
w, h = (int(x) for x in a.size.split("x"))
problems = []

for fmt in ("xdmf", "pvd"):
    out = os.path.join(a.pngdir, fmt)
    r = subprocess.run([a.script, a.outdir, "--format", fmt, "--times", f"{a.time:g}", "--out", out,
                        "--size", a.size], capture_output=True, text=True)
    sys.stdout.write(r.stdout)
    if r.returncode != 0:
        problems.append(f"{fmt}: exit {r.returncode}: {r.stderr.strip()[-2000:]}")
        continue
    for field in ("fluid", "pressure"):
        png = os.path.join(out, f"paraview_t{a.time:g}_{field}.png")
        if not os.path.isfile(png):
            problems.append(f"{png}: not written")
            continue
        img = mpimg.imread(png)
        if img.shape[0] != h or img.shape[1] != w:
            problems.append(f"{png}: {img.shape[1]}x{img.shape[0]}, asked for {w}x{h}")
        rgb = np.round(img[..., :3] * 255).astype(np.uint8)
        ink = float(np.mean(np.any(rgb < 250, axis=2)))
        colours = len(np.unique(rgb.reshape(-1, 3), axis=0))
        print(f"{png}: {img.shape[1]}x{img.shape[0]}, {100 * ink:.2f} % non-white pixels, "
              f"{colours} colours")
        if ink <= MIN_INK:
            problems.append(f"{png}: {100 * ink:.2f} % non-white pixels (needs > {100 * MIN_INK:g} %)")
        if colours <= MIN_COLOURS:
            problems.append(f"{png}: {colours} colours (needs > {MIN_COLOURS})")

for args, what in (([os.path.join(a.pngdir, "no_such_dir"), "--times", "1"], "missing directory"),
                   ([a.outdir, "--times", "1e6"], "time outside the output")):
    r = subprocess.run([a.script] + args + ["--out", os.path.join(a.pngdir, "bad")],
                       capture_output=True, text=True)
    if r.returncode != 2 or "paraview-headline:" not in r.stderr:
        problems.append(f"{what}: exit {r.returncode} (want 2 with a message), stderr {r.stderr.strip()[-500:]!r}")
    else:
        print(f"{what}: exit 2, {r.stderr.strip()}")

if problems:
    print("FAILED:\n  " + "\n  ".join(problems))
    sys.exit(1)
