#!/usr/bin/python3
"""Checks of scripts/validation/report.py: the cross-case comparison of the MLS variants reads
each case's own variants table (the columns its module names) and counts right."""
import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from validation import report  # noqa: E402


def section(title, columns, rows):
    """A case section with one variants table, as report._table writes it."""
    return (["## X", "", "**Set-up.** text", ""]
            + report._table(dict(title=title, columns=columns, rows=rows)) + ["a note", ""])


class VariantComparison(unittest.TestCase):
    def test_reads_the_named_columns_and_counts_the_winners(self):
        damfront = section("MLS variants at a/dx = 25 (to T = 3)",
                           ["variant", "a/dx", "error vs M&M", "error vs K&O", "run", "wall time [s]"],
                           [["W-full", "25", "12.00 %", "9.00 %", "ok", "90"],
                            ["W-diffuse", "25", "13.00 %", "10.00 %", "ok", "27"],
                            ["WV-full", "25", "12.00 %", "8.00 %", "ok", "18"],
                            ["WV-diffuse", "25", "11.00 %", "10.00 %", "ok", "18"],
                            ["W-full, no shifting", "25", "1.00 %", "1.00 %", "ok", "20"]])
        # Taylor-Green's table has more variants, and a second W-full row at a finer lattice.
        taylorgreen = section("Variants at 50 x 50 (MLS variants, ...)",
                              ["variant", "lattice", "L1 velocity error", "decay rate error", "run",
                               "wall time [s]"],
                              [["W-full", "50 x 50", "0.48 %", "0.73 %", "ok", "8"],
                               ["W-diffuse", "50 x 50", "0.61 %", "0.38 %", "ok", "8"],
                               ["WV-full", "50 x 50", "0.48 %", "0.75 %", "ok", "8"],
                               ["WV-diffuse", "50 x 50", "0.61 %", "0.40 %", "ok", "8"],
                               ["op mls", "50 x 50", "0.01 %", "0.01 %", "ok", "7"],
                               ["W-full", "100 x 100", "0.01 %", "0.01 %", "ok", "60"]])
        lines = report._variant_comparison({"damfront": damfront, "taylorgreen": taylorgreen},
                                           ["damfront", "taylorgreen"])
        rows = [ln for ln in lines if ln.startswith("| ") and not ln.startswith("| case")]
        self.assertEqual(rows[0], "| Dam break surge front | error vs K&O | 9.00 % | 10.00 % | "
                                  "8.00 % | 10.00 % | WV-full |")
        self.assertEqual(rows[1], "| Dam break surge front | error vs M&M | 12.00 % | 13.00 % | "
                                  "12.00 % | 11.00 % | WV-diffuse |")
        # The first row of a variant counts, not the finer W-full or the other variants.
        self.assertEqual(rows[2], "| Taylor-Green vortex | L1 velocity error | 0.48 % | 0.61 % | "
                                  "0.48 % | 0.61 % | W-full, WV-full |")
        self.assertEqual(len(rows), 4)
        text = lines[-2]
        # Full against diffuse, per weighting: K&O 2-0, M&M 1-1, L1 2-0, decay 0-2.
        self.assertIn("over 8 comparisons: the full derivative has the smaller error in 5, the "
                      "diffuse in 3, the same figure in 0", text)
        # W against W_V: the largest gap is M&M diffuse, 2 of 13.
        self.assertIn("at most 15.4 % (Dam break surge front, error vs M&M)", text)

    def test_a_case_without_all_four_variants_is_left_out(self):
        partial = section("MLS variants at dx = 0.04", ["variant", "dx", "error", "run", "wall time [s]"],
                          [["W-full", "0.04", "2.14 %", "ok", "12"],
                           ["W-diffuse", "0.04", "2.12 %", "ok", "12"]])
        lines = report._variant_comparison({"ellipticaldrop": partial}, ["ellipticaldrop"])
        self.assertFalse([ln for ln in lines if ln.startswith("| Elliptical")])


class PushOutAndEnergy(unittest.TestCase):
    def test_rates_targets_and_the_residual(self):
        base = dict(fluid_particles=100, steps=1000, energy_start=50.0)
        lines = report.push_out_and_energy({
            # 5 corrections in 1e5 fluid particle-steps: 5e-5, under the target
            "a/n1": dict(base, wall_corrections=5, energy_residual=0.25,
                         energy_time_integration=0.2),
            # 20 in 1e5: 2e-4, over it; made before the budget: no residual
            "b/n2": dict(base, wall_corrections=20),
        })
        rows = [ln for ln in lines if ln.startswith("| a/") or ln.startswith("| b/")]
        self.assertEqual(rows[0], "| a/n1 | 100 | 1000 | 5.00e-05 | yes | +5.00e-03 | 0.800 |")
        self.assertEqual(rows[1], "| b/n2 | 100 | 1000 | 2.00e-04 | no | - | - |")
        self.assertIn("1 of 2 runs exceed the push-out target", "\n".join(lines))


if __name__ == "__main__":
    unittest.main()
