#!/usr/bin/python3
"""scripts/plane_shear_calibration.py: the saturating fit recovers a known curve from synthetic
plane-shear runs (noisy), its inverse gives back mu, and the fit command writes its table,
JSON and figure, skipping runs that did not complete. Usage: test_calibration.py."""
import importlib.util
import json
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "plane_shear_calibration.py")
spec = importlib.util.spec_from_file_location("plane_shear_calibration", SCRIPT)
cal = importlib.util.module_from_spec(spec)
spec.loader.exec_module(cal)

A, B, C = 0.42, 0.11, 0.15  # a da Cruz-like curve: 0.11 frictionless, 0.42 at large mu


def curve(mu):
    return A - (A - B) * math.exp(-mu / C)


class Fit(unittest.TestCase):
    def test_recovers_the_curve_and_its_inverse(self):
        mu = [0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.2]
        a, b, c, rms = cal.fit_saturating(mu, [curve(m) for m in mu])
        self.assertAlmostEqual(a, A, places=6)
        self.assertAlmostEqual(b, B, places=6)
        self.assertAlmostEqual(c, C, places=5)
        self.assertLess(rms, 1e-8)
        self.assertAlmostEqual(cal.inverse(a, b, c, curve(0.58)), 0.58, places=4)
        self.assertIsNone(cal.inverse(a, b, c, 0.5))  # above the limit a

    def test_noise_moves_the_parameters_a_little(self):
        rng = random.Random(3)
        mu = [0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.2]
        a, b, c, rms = cal.fit_saturating(mu, [curve(m) + rng.gauss(0, 0.005) for m in mu])
        self.assertLess(abs(a - A), 0.01)
        self.assertLess(abs(b - B), 0.015)
        self.assertLess(abs(c - C) / C, 0.25)
        self.assertGreater(rms, 0.001)

    def test_needs_three_runs(self):
        with self.assertRaises(ValueError):
            cal.fit_saturating([0.1, 0.2], [0.2, 0.3])


class FitCommand(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp()
        for mu in [0.0, 0.1, 0.3, 0.6, 1.0]:
            d = os.path.join(self.dir, f"mu_{mu:g}")
            os.makedirs(d)
            with open(os.path.join(d, "run.json"), "w") as f:
                json.dump({"status": "completed"}, f)
            with open(os.path.join(d, "history.csv"), "w") as f:
                f.write("step,stage,mu_macro_steady\n0,compress,0\n100,shear,0.3\n")
                f.write(f"200,done,{curve(mu)!r}\n")
        d = os.path.join(self.dir, "mu_2")  # interrupted: left out
        os.makedirs(d)
        with open(os.path.join(d, "run.json"), "w") as f:
            json.dump({"status": "interrupted"}, f)

    def tearDown(self):
        shutil.rmtree(self.dir)

    def test_writes_table_json_and_figure(self):
        out = subprocess.run([sys.executable, SCRIPT, "fit", self.dir, "--target", f"{curve(0.58)!r}"],
                             capture_output=True, text=True, check=True).stdout
        self.assertIn("over 5 runs", out)
        with open(os.path.join(self.dir, "calibration.json")) as f:
            res = json.load(f)
        self.assertEqual(len(res["runs"]), 5)
        self.assertAlmostEqual(res["mu_for_target"], 0.58, places=3)
        self.assertAlmostEqual(res["a"], A, places=5)
        with open(os.path.join(self.dir, "calibration.csv")) as f:
            self.assertEqual(f.readline().strip(), "mu,mu_macro_steady,mu_macro_fit")
        self.assertTrue(os.path.getsize(os.path.join(self.dir, "calibration.png")) > 1000)

    def test_an_empty_folder_is_a_clear_error(self):
        empty = tempfile.mkdtemp()
        try:
            r = subprocess.run([sys.executable, SCRIPT, "fit", empty], capture_output=True, text=True)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("no completed plane shear runs", r.stderr)
        finally:
            shutil.rmtree(empty)


if __name__ == "__main__":
    unittest.main()
