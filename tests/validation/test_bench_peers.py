#!/usr/bin/python3
"""Checks of scripts/bench-peers that need neither the network nor PySPH: the patch of PySPH's
dam break (on a stand-in text), the two errors on synthetic data (the same function and the same
answer for both codes' conventions), and the command line's refusals. No test times anything."""
import importlib.machinery
import importlib.util
import math
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                      "bench-peers")
loader = importlib.machinery.SourceFileLoader("bench_peers", SCRIPT)
spec = importlib.util.spec_from_loader("bench_peers", loader)
bp = importlib.util.module_from_spec(spec)
loader.exec_module(bp)
damfront, taylorgreen = bp.damfront, bp.taylorgreen

# A stand-in with the two statements the patch edits, in the form PySPH 1.0b2's example has them:
# module-level h and m from a hard-coded dx, used for both particle arrays.
STAND_IN = """
dx = 0.03
ro = 1000.0
hdx = 1.3
h = hdx * dx
m = dx**2 * ro
made = []

def get_particle_array(**kw):
    made.append(kw)

class App:
    def __init__(self, dx):
        self.dx = dx
        self.h = hdx * dx

    def solver_options(self):
        return dict(tf=2.5, output_at_times=[0.4, 0.6, 0.8, 1.0])

    def create_particles(self):
        get_particle_array(name='fluid', x=0, y=0, h=h, m=m, rho=ro)
        get_particle_array(name='boundary', x=0, y=0, h=h, m=m,
                           rho=ro)
"""

# Koshizuka & Oka's points in the form of the reference file (T, Z).
KO = {"T": np.array([0.0, 0.381, 0.769, 1.153, 1.537, 1.935, 2.323, 2.719, 3.096]),
      "Z": np.array([1.0, 1.111, 1.252, 1.505, 1.892, 2.241, 2.615, 3.003, 3.624])}


def dense_curve(scale, dx):
    """Times [s] and the physical front (from the wall's face) scale * Z_exp, linear between
    the experimental points: samples at those points and between them."""
    T = np.union1d(np.linspace(0.0, 3.0, 301), KO["T"][KO["T"] <= 3.0])
    F = scale * np.interp(T, KO["T"], KO["Z"]) * damfront.A
    return T / damfront.T_SCALE, F


class Patch(unittest.TestCase):
    def test_h_and_m_follow_dx_and_the_output_times_are_set(self):
        text = bp.patch_dam_break_2d(STAND_IN, [0.1, 0.25])
        ns = {}
        exec(compile(text, "patched", "exec"), ns)
        app = ns["App"](0.02)
        app.create_particles()
        for kw in ns["made"]:
            self.assertAlmostEqual(kw["h"], 1.3 * 0.02, places=15)
            self.assertAlmostEqual(kw["m"], 0.02 ** 2 * 1000.0, places=12)
        self.assertEqual(len(ns["made"]), 2)
        self.assertEqual(app.solver_options()["output_at_times"], [0.1, 0.25])

    def test_the_stock_file_would_have_kept_dx_0_03(self):
        ns = {}
        exec(compile(STAND_IN, "stock", "exec"), ns)
        ns["App"](0.02).create_particles()
        self.assertAlmostEqual(ns["made"][0]["m"], 0.03 ** 2 * 1000.0, places=12)

    def test_an_unexpected_file_is_refused(self):
        with self.assertRaises(bp.Failure) as e:
            bp.patch_dam_break_2d(STAND_IN.replace("h=h, m=m,", "h=h1, m=m1,", 1), [0.1])
        self.assertEqual(e.exception.code, 3)
        self.assertIn("1 matches", str(e.exception))


class FrontError(unittest.TestCase):
    dx = 0.02

    def test_both_conventions_give_the_same_curve(self):
        # the same physical front F: mlsph's outermost particle at F - dx/2 (wall face x = 0),
        # PySPH's at F (wall particles at x <= 0, first fluid column at dx: its face at dx/2)
        t, F = dense_curve(1.0, self.dx)
        Tm, Zm = damfront.front_curve(t, F - 0.5 * self.dx, self.dx)
        Tp, Zp = bp.pysph_front(t, F, self.dx)
        np.testing.assert_allclose(Tm, Tp, rtol=0, atol=1e-14)
        np.testing.assert_allclose(Zm, Zp, rtol=0, atol=1e-14)

    def test_exact_and_ten_percent_ahead(self):
        for scale, want in ((1.0, 0.0), (1.1, 0.1)):
            t, F = dense_curve(scale, self.dx)
            e, g, n = bp.front_errors(*bp.pysph_front(t, F, self.dx), KO)
            self.assertEqual(n, 7)  # 0 < T <= 3
            self.assertAlmostEqual(e, want, places=12)
            self.assertGreater(g, 0.0)  # shifted later, the curve misses the points

    def test_the_output_times_hit_the_points(self):
        ts = bp.front_output_times(KO, 3.0 / damfront.T_SCALE)
        for T in KO["T"][(KO["T"] > 0) & (KO["T"] <= 3)]:
            self.assertTrue(any(abs(t - T / damfront.T_SCALE) < 1e-8 for t in ts))
            self.assertTrue(any(abs(t - (T - damfront.T_GATE) / damfront.T_SCALE) < 1e-8
                                for t in ts))
        self.assertEqual(len(ts), 14)
        self.assertTrue(all(0 < t <= 3.0 / damfront.T_SCALE for t in ts))
        # sampled only there, the curve gives the error of the dense one
        t, F = dense_curve(1.05, self.dx)
        tt = np.concatenate(([0.0], ts))
        e_dense = bp.front_errors(*bp.pysph_front(t, F, self.dx), KO)[0]
        e_sparse = bp.front_errors(*bp.pysph_front(tt, np.interp(tt, t, F), self.dx), KO)[0]
        self.assertAlmostEqual(e_sparse, e_dense, places=12)


class L1Error(unittest.TestCase):
    def test_exact_field_and_two_percent_fast(self):
        rng = np.random.default_rng(1)
        x, y = rng.random(2000), rng.random(2000)
        t = 0.5
        u, v = taylorgreen.exact_velocity(x, y, t)
        self.assertAlmostEqual(taylorgreen.l1_velocity(x, y, u, v, t), 0.0, places=14)
        self.assertAlmostEqual(taylorgreen.l1_velocity(x, y, 1.02 * u, 1.02 * v, t), 0.02,
                               places=12)
        # the field of another time is detected: e^{b dt} - 1 for dt = 0.1
        e = taylorgreen.l1_velocity(x, y, u, v, t - 0.1)
        self.assertAlmostEqual(e, 1.0 - math.exp(taylorgreen.B * 0.1), places=12)


class CommandLine(unittest.TestCase):
    def run_script(self, *args):
        return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True,
                              timeout=120)

    def test_a_venv_that_cannot_be_made_stops_with_its_step(self):
        with tempfile.TemporaryDirectory() as d:
            blocker = os.path.join(d, "a-file")
            open(blocker, "w").close()
            r = self.run_script("--only", "tg50", "--mlsph", sys.executable, "--venv",
                                os.path.join(blocker, "venv"), "--out", os.path.join(d, "out"))
        self.assertEqual(r.returncode, 3, r.stdout + r.stderr)
        self.assertIn("could not make the virtual environment", r.stderr)

    def test_a_missing_spheric_case_is_skipped(self):
        with tempfile.TemporaryDirectory() as d:
            r = self.run_script("--only", "spheric", "--spheric-case",
                                os.path.join(d, "spheric_test2.toml"), "--out", d)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("spheric: skipped: mlsph's case file", r.stdout)

    def test_bad_options(self):
        r = self.run_script("--only", "dambreak,cavity")
        self.assertEqual(r.returncode, 2)
        self.assertIn("--only dambreak,cavity", r.stderr)
        r = self.run_script("--repeats", "0")
        self.assertEqual(r.returncode, 2)
        with tempfile.TemporaryDirectory() as d:
            r = self.run_script("--only", "tg50", "--mlsph", os.path.join(d, "none"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("does not exist", r.stderr)


if __name__ == "__main__":
    unittest.main()
