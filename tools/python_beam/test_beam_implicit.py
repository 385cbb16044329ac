#!/usr/bin/python3
"""Coupled test (ctest label coupled): the Python beam coupled implicitly (docs/protocol.md,
"Implicit coupling"), through `ffsi run`.

 1. Stand-in fluid, beam_standin.case + coupling.iterations (IQN-ILS, tolerance 1e-6): the run
    completes; every step iterates (coupling_steps.csv: iterations >= 2, residual <= tolerance)
    and the beam ran exactly the coupler's correctors; the impulse of the loads the beam
    integrated equals the stand-in's impulse dt x (f^n + f^{n+1}_last) / 2 (pairwise loads, to
    1e-12): the beam used the committed iteration's loads, not the first or a sum; momentum =
    load + clamp reaction impulse (1e-12). Tip motion against the explicit run of the same case:
    both schemes are second order in the coupled step, so they differ by about (omega_1 dt)^2 =
    (99.4 rad/s x 0.63 ms)^2 = 4e-3 of the response; limit 4e-3 of the largest tip deflection.
 2. The real fluid, tests/reliability/data/tiny_filament.case (lambda = 1.5, L/dx = 8, 60
    steps) with an iterations block (IQN-ILS, tolerance 1e-6): the beam's implicit run
    completes and iterates; its tip (fluid/filament_series.csv tip_x, tip_y), with E = the
    tip's largest y excursion (0.029 L):
    - against the beam's explicit run: within 1 % of E (the requirement at lambda = 1.5: every
      scheme the same flapping within 1 %; measured 0.16 %; ffsi-shell's own implicit-explicit
      difference is 0.21 %);
    - against ffsi-shell: the beam (a Kirchhoff rod) and the shell (TL-SPH) are different
      models, 7.5 % of E apart (tip x) in the explicit runs (3.5 % in amplitude on the long
      filament run of docs/python_beam.md). Coupled implicitly that difference must stay the
      models': the implicit beam-shell difference within 1 % of E of the explicit one
      (measured: 1e-5 L apart).
 3. The real fluid on cases/validation/filament_light.case (lambda = 0.03, IQN-ILS, tolerance
    1e-3), where the explicit scheme stops at t = 0.39 (coupling.light_structure_explicit_fails):
    the beam reaches t U0/L = 2 with fewer than 4 correctors per step on average (the
    validation's bar; measured 2.73, ffsi-shell 3.0).
 4. The beam with --no-implicit (no coupling.implicit in its Handshake) on the implicit case:
    refused at the handshake, the reason naming the capability in the launcher's message and
    in the coupler's and the beam's logs; all three exit nonzero (launcher 4) within 10 s.
Needs FFSI_BINARY_DIR (ctest sets it) with bin/ffsi, ffsi-run, ffsi-coupler, ffsi-fluid,
ffsi-shell, ffsi-standin-fluid and python/ffsi/*_pb2.py.
"""
import csv
import json
import os
import re
import shutil
import subprocess
import tempfile
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
B = os.environ.get("FFSI_BINARY_DIR") or os.path.join(ROOT, "build")
BEAM = os.path.join(HERE, "ffsi-python-beam")
TOLERANCE = 1e-6
ITERATIONS = "iterations { acceleration: IQN_ILS tolerance: %g reuse_steps: 4 }"


def slurp(path):
    with open(path) as f:
        return f.read()


def implicit_case(text, tolerance):
    """The case with a coupling.iterations block (and a heartbeat limit that a loaded 2-core
    machine does not trip: the fluid's heartbeat thread was starved for 1.5 s under load)."""
    text = re.sub(r"heartbeat_timeout:[^\n]*", "heartbeat_timeout: 10", text)
    return text.replace("coupling {", "coupling {\n  " + ITERATIONS % tolerance, 1)


def columns(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    head = [h.split(" ")[0] for h in rows[0]]
    return {h: [float(r[i]) for r in rows[1:]] for i, h in enumerate(head)}


def env_for(**extra):
    env = dict(os.environ, FFSI_COUPLER_EXE=os.path.join(B, "bin", "ffsi-coupler"),
               FFSI_PROTO_PYTHON=os.path.join(B, "python"), OMP_NUM_THREADS="1",
               OMP_WAIT_POLICY="passive")
    for k in ("FFSI_COUPLING_ENDPOINT", "FFSI_RUN_ID", "FFSI_FLUID_EXE", "FFSI_SHELL_EXE"):
        env.pop(k, None)
    env.update(extra)
    return env


def launch(case, out, structure=None, timeout=300, **env):
    cmd = [os.path.join(B, "bin", "ffsi-run"), case, "--out", out]
    if structure:
        cmd += ["--structure", structure]
    t0 = time.time()
    r = subprocess.run(cmd, env=env_for(**env), stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=timeout)
    return r.returncode, r.stdout, time.time() - t0


class ImplicitBeam(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="ffsi-pybeam-implicit-")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def write(self, name, text):
        path = os.path.join(self.tmp, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def assert_iterated(self, out, steps):
        s = columns(os.path.join(out, "coupling_steps.csv"))
        it = s["iterations"]
        self.assertEqual(len(it), steps)
        self.assertGreaterEqual(min(it), 2, "every step should need a second corrector")
        self.assertLessEqual(max(s["residual"]), TOLERANCE)
        m = json.loads(slurp(os.path.join(out, "shell", "beam_momentum.json")))
        self.assertTrue(m["implicit"])
        self.assertEqual(m["correctors"], sum(it), "the beam answered every corrector once")
        self.assertEqual(m["rejected_messages"], 0)
        print("%s: %d steps, correctors per step mean %.2f, max %d, final residual max %.3g" % (
            os.path.basename(out), len(it), sum(it) / len(it), max(it), max(s["residual"])))
        return m

    def test_standin_fluid(self):
        explicit = os.path.join(HERE, "beam_standin.case")
        case = self.write("implicit.case", implicit_case(slurp(explicit), TOLERANCE))
        fluid = os.path.join(B, "bin", "ffsi-standin-fluid")
        runs = {}
        for name, c in (("explicit", explicit), ("implicit", case)):
            out = os.path.join(self.tmp, name)
            rc, text, took = launch(c, out, FFSI_FLUID_EXE=fluid, FFSI_SHELL_EXE=BEAM)
            self.assertEqual(rc, 0, text)
            runs[name] = [[float(v) for v in r.split(",")]
                          for r in slurp(os.path.join(out, "shell", "beam.csv")).split()[1:]]
        out = os.path.join(self.tmp, "implicit")
        m = self.assert_iterated(out, 80)
        impulse = [float(v) for v in slurp(os.path.join(out, "fluid", "fluid_impulse.txt")).split()]
        for k in range(2):
            self.assertGreater(abs(impulse[k]), 0.01)
            self.assertAlmostEqual(m["load_impulse"][k], impulse[k], delta=1e-12 * abs(impulse[k]))
            self.assertAlmostEqual(m["momentum"][k], m["load_impulse"][k] +
                                   m["reaction_impulse"][k], delta=1e-12 * abs(impulse[k]))
        exp, imp = runs["explicit"], runs["implicit"]
        self.assertEqual(len(exp), 5)
        self.assertEqual([r[0] for r in exp], [r[0] for r in imp])
        deflection = max(abs(r[2]) for r in exp)
        diff = max(abs(a[i] - b[i]) for a, b in zip(exp, imp) for i in (1, 2))
        print("stand-in fluid: tip implicit - explicit %.3g m, %.3g of the largest deflection "
              "%.4g m (limit 4e-3)" % (diff, diff / deflection, deflection))
        self.assertGreater(deflection, 1e-3)
        self.assertLess(diff, 4e-3 * deflection)

    def test_real_fluid_heavy_filament(self):
        text = slurp(os.path.join(ROOT, "tests", "reliability", "data", "tiny_filament.case"))
        text = re.sub(r"\n\s*checkpoint_every_steps:[^\n]*", "", text)  # the beam writes none
        explicit = self.write("explicit.case", re.sub(r"heartbeat_timeout:[^\n]*",
                                                      "heartbeat_timeout: 10", text))
        case = self.write("implicit.case", implicit_case(text, TOLERANCE))
        tips = {}
        for name, c, structure in (("beam_explicit", explicit, BEAM), ("beam", case, BEAM),
                                   ("shell_explicit", explicit, None), ("shell", case, None)):
            out = os.path.join(self.tmp, name)
            rc, text, took = launch(c, out, structure)
            self.assertEqual(rc, 0, text)
            print("%s: %.1f s" % (name, took))
            tips[name] = columns(os.path.join(out, "fluid", "filament_series.csv"))
            self.assertEqual(len(tips[name]["tip_y"]), 60, name)
        self.assert_iterated(os.path.join(self.tmp, "beam"), 60)

        def apart(a, b):
            return max(abs(p - q) for k in ("tip_x", "tip_y")
                       for p, q in zip(tips[a][k], tips[b][k]))
        ref = tips["beam_explicit"]["tip_y"]
        excursion = max(abs(y - ref[0]) for y in ref)
        self.assertGreater(excursion, 0.01)
        schemes = apart("beam", "beam_explicit")
        models_exp, models_imp = apart("beam_explicit", "shell_explicit"), apart("beam", "shell")
        print("real fluid: beam implicit - explicit %.3g = %.3g E (limit 0.01), E = %.4g; beam - "
              "shell explicit %.4g, implicit %.4g: %.3g E apart (limit 0.01)" % (
                  schemes, schemes / excursion, excursion, models_exp, models_imp,
                  abs(models_imp - models_exp) / excursion))
        self.assertLess(schemes, 0.01 * excursion)
        self.assertLess(abs(models_imp - models_exp), 0.01 * excursion)

    def test_light_filament_where_explicit_fails(self):
        case = os.path.join(ROOT, "cases", "validation", "filament_light.case")
        out = os.path.join(self.tmp, "light")
        rc, text, took = launch(case, out, BEAM)
        self.assertEqual(rc, 0, text[-3000:])
        s = columns(os.path.join(out, "coupling_steps.csv"))
        it = s["iterations"]
        print("filament_light: t = %g in %d steps, %.1f s, correctors per step mean %.2f, max %d"
              % (s["time"][-1], len(it), took, sum(it) / len(it), max(it)))
        self.assertAlmostEqual(s["time"][-1], 2.0, delta=1e-9)
        self.assertLess(sum(it) / len(it), 4)
        self.assertLessEqual(max(s["residual"]), 1e-3)

    def test_beam_without_capability_is_refused(self):
        case = self.write("implicit.case", implicit_case(
            slurp(os.path.join(HERE, "beam_standin.case")), TOLERANCE))
        out = os.path.join(self.tmp, "refused")
        rc, text, took = launch(case, out, BEAM + " --no-implicit",
                                FFSI_FLUID_EXE=os.path.join(B, "bin", "ffsi-standin-fluid"))
        words = "does not announce the capability 'coupling.implicit'"
        print("without coupling.implicit: ffsi run exit %d in %.2f s" % (rc, took))
        self.assertEqual(rc, 4, text)
        self.assertLess(took, 10.0)
        self.assertIn(words, text.split("run aborted: ")[-1])
        self.assertRegex(text, r"exit status: coupler [1-9]\d*, fluid [1-9]\d*, shell [1-9]\d*")
        for log in ("coupler", "shell"):
            self.assertIn(words, slurp(os.path.join(out, log + ".log")), log)


if __name__ == "__main__":
    unittest.main(verbosity=2)
