#!/usr/bin/python3
"""The Python package python/mlsph, installed with pip, reads what mlsph-run writes.

    test_python_reader.py --binary MLSPH_RUN --case CASE.toml --package python/ --work DIR

Writes a tiny run of the case into DIR/out, installs the package with
`pip install --no-build-isolation --no-deps --target DIR/site` (no network; numpy and h5py come
from the system), then runs the unittest below in a fresh interpreter that sees only DIR/site:
frame count, times and steps, points and every field against h5py read directly, the series
against the CSV, the summary against the JSON, the case text, and the errors. A last test checks
that these checks fail on a run whose frames are swapped. Exit 77 (skipped) without pip.
"""
import argparse
import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

NAME = "dambreak2fluid"
END, INTERVAL = 0.05, 0.01  # frames at 0, 0.01, ..., 0.05
FRAMES = 6


def setup(a):
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    out, site, src = (os.path.join(a.work, d) for d in ("out", "site", "src"))
    if subprocess.run([sys.executable, "-m", "pip", "--version"], capture_output=True).returncode:
        print("pip is not available to", sys.executable, "- skipped")
        sys.exit(77)
    subprocess.run([a.binary, a.case, "-o", out, "-q", "--set", "particles.spacing=0.08",
                    "--set", f"time.end={END}", "--set", f"output.interval={INTERVAL}"], check=True)
    # A copy of the package, so that pip's build files stay out of the source tree.
    shutil.copytree(a.package, src, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-build-isolation", "--no-deps",
                    "--no-index", "--target", site, src], check=True)
    env = dict(os.environ, PYTHONPATH=site, MLSPH_TEST_OUT=out, MLSPH_TEST_SITE=site,
               MLSPH_TEST_CASE=a.case)
    rc = subprocess.run([sys.executable, "-s", os.path.abspath(__file__), "--check", "-v"],
                        env=env, cwd=a.work).returncode
    sys.exit(rc)


def check_run(tc, run, out):
    """The checks of a run's output against the files read directly; AssertionError if any fails."""
    import h5py
    import numpy as np

    files = sorted(glob.glob(os.path.join(out, NAME + "_[0-9]*.h5")))
    tc.assertEqual(len(files), FRAMES)
    tc.assertEqual(len(run.frames), FRAMES)
    times = [f.time for f in run.frames]
    tc.assertTrue(all(b > a for a, b in zip(times, times[1:])), f"times not increasing: {times}")
    tc.assertAlmostEqual(times[-1], END, places=9)
    with open(os.path.join(out, NAME + "_summary.json")) as f:
        summary = json.load(f)
    for k, (frame, path) in enumerate(zip(run.frames, files)):
        with h5py.File(path, "r") as h:
            tc.assertEqual(frame.index, k)
            tc.assertEqual(frame.time, float(h.attrs["time"]))
            tc.assertEqual(frame.step, int(h.attrs["step"]))
            pts = frame.points
            tc.assertEqual(pts.shape, (summary["particles"], 3))
            np.testing.assert_array_equal(pts, h["points"][()])
            tc.assertEqual(list(frame.fields), list(h["fields"]))
            for name in h["fields"]:
                got = frame.fields[name]
                tc.assertEqual(got.dtype, h["fields"][name].dtype)
                np.testing.assert_array_equal(got, h["fields"][name][()])
            d = frame.read()
            np.testing.assert_array_equal(d["pressure"], h["fields/pressure"][()])
    tc.assertEqual(summary["steps"], run.frames[-1].step)

    csv = os.path.join(out, NAME + "_globals.csv")
    with open(csv) as f:
        head = f.readline().strip().split(",")
    body = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
    tc.assertEqual(list(run.series), head)
    for k in ("time", "step", "total_energy", "mass_A", "mass_B"):
        tc.assertIn(k, run.series)
    tc.assertEqual({len(v) for v in run.series.values()}, {body.shape[0]})
    for i, k in enumerate(head):
        np.testing.assert_array_equal(run.series[k], body[:, i])

    tc.assertEqual(run.summary, summary)
    for k in ("case", "exit_code", "steps", "simulated_time", "particles", "energy_start"):
        tc.assertIn(k, run.summary)


class Reader(unittest.TestCase):
    out = os.environ.get("MLSPH_TEST_OUT", "")

    def test_installed_package_is_used(self):
        import mlsph
        site = os.path.realpath(os.environ["MLSPH_TEST_SITE"])
        self.assertTrue(os.path.realpath(mlsph.__file__).startswith(site + os.sep), mlsph.__file__)

    def test_run(self):
        import mlsph
        run = mlsph.load(self.out)
        self.assertEqual(run.name, NAME)
        check_run(self, run, self.out)
        self.assertEqual(mlsph.load(self.out, name=NAME).summary["case"], NAME)

    def test_frame_at(self):
        import mlsph
        run = mlsph.load(self.out)
        self.assertEqual(run.frame_at(0.021).index, 2)
        self.assertEqual(run.frame_at(1e9).index, FRAMES - 1)

    def test_case_text(self):
        # mlsph-run copies no case file; the text is the one stored in the checkpoint
        import mlsph
        with open(os.environ["MLSPH_TEST_CASE"]) as f:
            self.assertEqual(mlsph.load(self.out).case_text, f.read())

    def test_errors(self):
        import mlsph
        with tempfile.TemporaryDirectory() as tmp:
            missing = os.path.join(tmp, "nothing-here")
            with self.assertRaises(FileNotFoundError) as e:
                mlsph.load(missing)
            self.assertIn(missing, str(e.exception))
            with self.assertRaises(FileNotFoundError) as e:  # a directory without mlsph output
                mlsph.load(tmp)
            self.assertIn(tmp, str(e.exception))
            with self.assertRaises(FileNotFoundError):
                mlsph.load(self.out, name="other")
            # two runs in one directory: the name is needed
            shutil.copy(os.path.join(self.out, NAME + "_summary.json"), os.path.join(tmp, "a_summary.json"))
            shutil.copy(os.path.join(self.out, NAME + "_summary.json"), os.path.join(tmp, "b_summary.json"))
            with self.assertRaises(ValueError):
                mlsph.load(tmp)
            b = mlsph.load(tmp, name="b")
            self.assertEqual(b.summary["case"], NAME)
            self.assertEqual(b.frames, ())
            self.assertIsNone(b.case_text)
            with self.assertRaises(FileNotFoundError) as e:
                b.series
            self.assertIn(os.path.join(tmp, "b_globals.csv"), str(e.exception))

    def test_checks_catch_wrong_data(self):
        """The checks above fail on a run that gives two frames swapped, or another column."""
        import mlsph
        swapped = mlsph.load(self.out)
        fr = list(swapped.frames)
        fr[1], fr[2] = fr[2], fr[1]
        swapped._frames = tuple(fr)
        with self.assertRaises(AssertionError):
            check_run(self, swapped, self.out)
        shifted = mlsph.load(self.out)
        s = dict(shifted.series)
        s["total_energy"] = s["kinetic_energy"]
        shifted._series = s
        with self.assertRaises(AssertionError):
            check_run(self, shifted, self.out)


if __name__ == "__main__":
    if "--check" in sys.argv:
        sys.argv.remove("--check")
        unittest.main()
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", required=True)
    ap.add_argument("--case", required=True)
    ap.add_argument("--package", required=True)
    ap.add_argument("--work", required=True)
    setup(ap.parse_args())
