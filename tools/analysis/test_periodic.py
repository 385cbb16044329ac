"""Checks the periodic-signal metrics on a synthetic signal with known answers and on the
published reference curves, whose frequency, amplitude and mean Cd benchmarks.md states."""
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from periodic import load_columns, mean_over_periods, periodic_metrics  # noqa: E402

DATA = os.path.join(os.path.dirname(__file__), "..", "..", "cases", "reference_data")


class Synthetic(unittest.TestCase):
    def test_sine(self):
        t = np.linspace(0, 20, 801)  # coarse: 25 samples per period
        y = 0.3 + 0.5 * np.sin(2 * np.pi * 1.25 * t / 1.0 * 0.25)  # f = 0.3125
        m = periodic_metrics(t, y, 2.0)
        self.assertAlmostEqual(m["frequency"], 0.3125, delta=1e-4)
        self.assertAlmostEqual(m["amplitude"], 1.0, delta=2e-3)
        self.assertAlmostEqual(m["mean"], 0.3, delta=5e-3)

    def test_cycle_to_cycle_spread(self):
        # Peak-to-peak alternating 0.8, 1.2 (a crest every period, the trough scaled with it):
        # mean 1.0; the standard error is std(ddof=1) / sqrt(n) of those values. A pure sine
        # has none.
        t = np.linspace(0, 32, 3201)
        env = np.where(np.floor(t / 4.0) % 2 == 0, 0.4, 0.6)
        m = periodic_metrics(t, env * np.sin(2 * np.pi * t / 4.0), 0.0)
        p2p = np.array([c[1] - tr[1] for c, tr in zip(m["crests"], m["troughs"])])
        self.assertEqual(m["cycles"], 8)
        self.assertAlmostEqual(m["amplitude"], 1.0, delta=1e-3)
        expect = np.std(p2p, ddof=1) / np.sqrt(len(p2p))
        self.assertAlmostEqual(m["amplitude_sem"], expect, delta=1e-12)
        self.assertAlmostEqual(m["amplitude_sem"], 0.2 * np.sqrt(8.0 / 7.0) / np.sqrt(8.0),
                               delta=2e-3)
        y = np.sin(2 * np.pi * t / 4.0)
        self.assertLess(periodic_metrics(t, y, 0.0)["amplitude_sem"], 1e-4)

    def test_no_periodic_state_is_an_error(self):
        t = np.linspace(0, 10, 200)
        with self.assertRaises(ValueError):
            periodic_metrics(t, np.exp(-t), 0.0)


class ReferenceCurves(unittest.TestCase):
    def test_huang_tip(self):
        d = load_columns(os.path.join(DATA, "huang2007_tip_y.txt"))
        m = periodic_metrics(d[:, 0], d[:, 1], 20.0)
        # benchmarks.md: period ~3.2 L/U0 (fL/U0 ~ 0.31), peak-to-peak ~0.67 L
        self.assertAlmostEqual(m["frequency"], 0.31, delta=0.01)
        self.assertAlmostEqual(m["amplitude"], 0.67, delta=0.02)

    def test_detullio_cd(self):
        d = load_columns(os.path.join(DATA, "detullio2016_cd.txt"))
        # Cd oscillates at twice the flapping frequency; mean over one flapping period ~0.67
        period = 1 / 0.31
        mean, _ = mean_over_periods(d[:, 0], d[:, 1], period)
        self.assertAlmostEqual(mean, 0.67, delta=0.03)


if __name__ == "__main__":
    unittest.main()
