#!/usr/bin/python3
"""Checks of the study tooling that need no solver run (seconds; ctest tools.study)."""
import os
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import casetext  # noqa: E402
import classify  # noqa: E402
import portable  # noqa: E402
import sweep  # noqa: E402
from studies import STUDIES  # noqa: E402

CASE = os.path.join(HERE, "..", "..", "cases", "filament.case")


def changed_lines(a, b):
    la, lb = a.splitlines(), b.splitlines()
    return [x for x in lb if x not in la], [x for x in la if x not in lb]


class CaseText(unittest.TestCase):
    def setUp(self):
        with open(CASE) as f:
            self.text = f.read()

    def test_replace_nested_and_inline(self):
        t = casetext.set_field(self.text, "shell.nondimensional.mass_ratio", "10")
        self.assertEqual(casetext.get_field(t, "shell.nondimensional.mass_ratio"), "10")
        t = casetext.set_field(t, "output.field_interval", "0")  # inside a one-line block
        self.assertIn("output { field_interval: 0 series_interval: 0 }", t)
        added, removed = changed_lines(self.text, t)
        self.assertEqual(len(added), 2)
        self.assertEqual(len(removed), 2)

    def test_insert_absent_field_and_message(self):
        t = casetext.set_field(self.text, "fluid.cfl", "0.5")
        self.assertEqual(casetext.get_field(t, "fluid.cfl"), "0.5")
        t = casetext.set_field(t, "fluid.turbulence", "{ model: K_EPSILON }")
        self.assertEqual(casetext.get_field(t, "fluid.turbulence"), "{ model: K_EPSILON }")
        added, removed = changed_lines(self.text, t)
        self.assertEqual(removed, [])
        self.assertEqual(len(added), 2)

    def test_drop_block_and_errors(self):
        t = casetext.drop_field(self.text, "validation")
        self.assertIsNone(casetext.get_field(t, "validation"))
        self.assertIsNotNone(casetext.get_field(t, "coupling.force_model"))
        with self.assertRaises(ValueError):
            casetext.set_field(self.text, "nosuch.cfl", "1")
        with self.assertRaises(ValueError):
            casetext.set_field(self.text, "validation.metric.name", "x")  # repeated block

    def test_every_variant_changes_one_field(self):
        for name, S in STUDIES.items():
            base = sweep.study_base(self.text, "12", "0.5")
            for v in S["variants"]:
                t = sweep.variant_text(base, v)
                added, removed = changed_lines(base, t)
                added = [x for x in added if not x.startswith("# study variant")]
                self.assertLessEqual(len(added), 1 + len(v.permit), (name, v.name, added))
                if v.field:
                    self.assertEqual(casetext.get_field(t, v.field), v.value)


def write(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


def series(path, t, cl):
    rows = ["t_star [1],tip_x [L],tip_y [L],cd [1],cl [1],dt [s]"]
    for ti, ci in zip(t, cl):
        rows.append("%g,1,%g,0.5,%g,%g" % (ti, 0.3 * np.sin(2 * np.pi * 0.3 * ti), ci, t[1] - t[0]))
    write(path, "\n".join(rows) + "\n")


class Classify(unittest.TestCase):
    def test_noise_ratio_separates_clean_from_noisy(self):
        t = np.arange(0, 10, 1e-3)
        clean = np.sin(2 * np.pi * 0.3 * t) + 0.1 * np.sin(2 * np.pi * 0.9 * t)
        rng = np.random.default_rng(1)
        noisy = clean + 0.5 * rng.standard_normal(len(t))
        self.assertLess(classify.noise_ratio(t, clean), 0.02)
        self.assertGreater(classify.noise_ratio(t, noisy), classify.NOISE_RATIO)
        # White noise of RMS 0.5 sampled at 1 kHz: the part above 2 of 500 Hz is ~0.5.
        self.assertAlmostEqual(classify.noise_rms(t, noisy), 0.5, delta=0.02)
        self.assertLess(classify.noise_rms(t, clean), 0.01)

    def test_blowup_timeout_survival_and_penetration(self):
        with tempfile.TemporaryDirectory() as d:
            t = np.arange(0.001, 1.0005, 0.001)
            a = os.path.join(d, "a")
            series(os.path.join(a, "fluid", "filament_series.csv"), t[:300], np.sin(t[:300]))
            write(os.path.join(a, "fluid.log"), "progress\rffsi-fluid: step 301 (t = 0.301): "
                  "particle id 1234: field rho = 0.698 outside [0.7, 1.3]\n")
            r = classify.classify(a, 1.0, 1, False, 12)
            self.assertEqual(r["outcome"], "blew_up")
            self.assertEqual(r["blowup"]["step"], 301)
            self.assertEqual(r["blowup"]["particle"], 1234)
            self.assertEqual(r["blowup"]["field"], "rho")
            self.assertNotIn("position", r["blowup"])
            # The current message names the position too.
            write(os.path.join(a, "fluid.log"), "ffsi-fluid: step 301 (t = 0.301): particle id "
                  "1234 at x = (0.25, -1.5): field rho = 1.31 outside [0.7, 1.3]\n")
            r = classify.classify(a, 1.0, 1, False, 12)
            self.assertEqual(r["blowup"]["particle"], 1234)
            self.assertEqual(r["blowup"]["position"], [0.25, -1.5])
            self.assertEqual(r["blowup"]["field"], "rho")

            b = os.path.join(d, "b")
            series(os.path.join(b, "fluid", "filament_series.csv"), t, np.sin(t))
            rows = ["t_star [1],guard_hits [1],sort [s],prepass [s],rates [s],update [s],loads [s]"]
            rows += ["%g,%d,0,0,0,0,0" % (ti, 5 * i) for i, ti in enumerate(t)]
            write(os.path.join(b, "fluid", "diagnostics.csv"), "\n".join(rows) + "\n")
            r = classify.classify(b, 1.0, 0, False, 12)
            self.assertEqual(r["outcome"], "survived")
            self.assertAlmostEqual(r["guard_rate"], 5 * 999 / 1000 / 12, places=6)
            # The base's rate grows with time: a tenth of this run's rate up to t = 0.5, then
            # far more. A run that stopped at t = 0.4 is judged against the early rate (10x:
            # flagged); one that ran to t = 1 against the whole run (not flagged).
            g = r["guard_rate"]
            base = dict(name="base", guard_rate=1e6, resolution=12.0, flags=[],
                        outcome="survived", guard_curve=[[0.1, 100, 0.1 * g * 100 * 12],
                                                         [0.5, 500, 0.1 * g * 500 * 12],
                                                         [1.0, 1000, 1e9]])
            same = dict(name="same", guard_rate=g, flags=[], outcome="survived", t_reached=1.0)
            r["name"], r["t_reached"] = "hot", 0.4
            classify.flag_penetration([base, same, r])
            self.assertAlmostEqual(r["guard_rate_rel"], 10.0, places=6)
            self.assertEqual(r["status"], "survived + wall_penetration")
            self.assertEqual(same["flags"], [])

            r = classify.classify(b, 2.0, 0, True, 12)
            self.assertEqual(r["outcome"], "timeout")

            c = os.path.join(d, "c")
            write(os.path.join(c, "fluid.log"),
                  "x.case:17:3: fluid.sound_speed: Mach number U/c = 0.2 exceeds 0.1\n")
            r = classify.classify(c, 1.0, 1, False, 12)
            self.assertEqual(r["outcome"], "error")
            self.assertIn("sound_speed", r["message"])

    def test_momentum_mismatch(self):
        with tempfile.TemporaryDirectory() as d:
            t = np.arange(0.001, 1.0005, 0.001)
            series(os.path.join(d, "fluid", "filament_series.csv"), t, np.sin(t))
            rows = ["time [s],tip_x [m],tip_y [m],load_x [N/m],load_y [N/m]"]
            rows += ["%g,1,0,%g,%g" % (ti, 0.25, 0.5 * np.sin(ti)) for ti in t]  # Cd 0.5 * q
            write(os.path.join(d, "shell", "tip.csv"), "\n".join(rows) + "\n")
            m = classify.momentum_balance(d, q=0.5)
            self.assertAlmostEqual(m["mismatch_x"], 0.0, places=9)
            self.assertAlmostEqual(m["mismatch_y"], 0.0, places=6)  # %g rows
            self.assertAlmostEqual(m["cd_shell_mean"], 0.5, places=9)


class Portable(unittest.TestCase):
    """Committed reports name no directory of the machine a study ran on."""

    def test_command_line(self):
        root = portable.ROOT
        cmd = [os.path.join(root, "tools", "study", "sweep.py"), "stability", "--bin",
               "/scratch/x/build/bin", "--out=/scratch/runs", "--resolution", "27"]
        self.assertEqual(portable.command(cmd), "tools/study/sweep.py stability --bin BIN "
                         "--out=OUT --resolution 27")
        # A checkout elsewhere: the repository's own file keeps its relative path.
        self.assertEqual(portable.command("/elsewhere/ffsi/tools/study/sweep.py cost --bin "
                                          "build/bin --out runs"),
                         "tools/study/sweep.py cost --bin build/bin --out runs")

    def test_messages(self):
        dirs = portable.dirs_of("sweep.py force_model --bin b --out /scratch/st")
        self.assertEqual(portable.text("error: /scratch/st/force_model/cases/k.case:29:14: "
                                       "fluid.turbulence", dirs),
                         "error: OUT/force_model/cases/k.case:29:14: fluid.turbulence")
        self.assertEqual(portable.text("f / 2, p2p/L, logs in /scratch/other/run.log"),
                         "f / 2, p2p/L, logs in run.log")


if __name__ == "__main__":
    unittest.main()
