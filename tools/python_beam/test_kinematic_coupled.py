#!/usr/bin/python3
"""The kinematic filament (kinematic_participant.py): its shape, and a coupled run with
ffsi-coupler + ffsi-standin-fluid through `ffsi run` (ctest label coupled).

Checks: the shape is the integral of the unit tangent (straight and on the reference line when
A = 0; particle spacing within h; the sent velocity is the time derivative of the sent positions;
the normal is perpendicular to the local chord); the coupled run completes with one row per
step; each row's summed force and power are what the stand-in fluid's known load law,
F = F0 - kf (x - x_ref) - c v evaluated at the prescribed mid-step state, gives (to 1e-9): the
participant sends the prescribed motion and records the loads of the stage that acts over the
step. Needs FFSI_BINARY_DIR (ctest sets it).
"""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
B = os.environ.get("FFSI_BINARY_DIR") or os.path.join(HERE, "..", "..", "build")
os.environ.setdefault("FFSI_PROTO_PYTHON", os.path.join(B, "python"))

import numpy as np  # noqa: E402

from kinematic_participant import FlappingFilament  # noqa: E402

def read(path):
    with open(path) as f:
        return f.read()


ARGS = dict(amplitude=0.6, frequency=5.0, wavenumber=1.5, ramp=0.0)


class Shape(unittest.TestCase):
    def test_straight_without_amplitude(self):
        f = FlappingFilament(1.0, 10, (0.5, -0.25), 0.0, 1.0, 1.5, 0.0)
        p, v, n = f.state(0.3)
        np.testing.assert_allclose(p[:, 0], 0.5 + (np.arange(10) + 0.5) * 0.1, atol=1e-12)
        np.testing.assert_allclose(p[:, 1], -0.25, atol=1e-12)
        np.testing.assert_allclose(v, 0.0, atol=1e-9)
        np.testing.assert_allclose(n, [[0.0, 1.0]] * 10, atol=1e-12)

    def test_inextensible_and_consistent(self):
        f = FlappingFilament(1.0, 20, (0.0, 0.0), **ARGS)
        for t in (0.01, 0.07, 0.13):
            p, v, n = f.state(t)
            seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
            self.assertTrue(np.all(seg <= f.h * (1 + 1e-12)), seg)
            self.assertTrue(np.all(seg >= f.h * 0.99), seg)  # curvature A/L: chord ~ arc
            d = 1e-5
            fd = (f.positions(t + d) - f.positions(t - d)) / (2 * d)
            np.testing.assert_allclose(v, fd, atol=1e-6 * np.abs(v).max())
            chord = np.diff(p, axis=0)
            mid_n = 0.5 * (n[1:] + n[:-1])
            cos = np.abs((chord * mid_n).sum(axis=1)) / seg / np.linalg.norm(mid_n, axis=1)
            self.assertLess(cos.max(), 1e-3)
            np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)


class Coupled(unittest.TestCase):
    def test_loads_of_the_prescribed_motion(self):
        out = tempfile.mkdtemp(prefix="ffsi-kinematic-")
        try:
            wrapper = os.path.join(out, "structure.sh")
            with open(wrapper, "w") as w:
                w.write('#!/bin/sh\nexec /usr/bin/python3 %s "$@" %s\n' % (
                    os.path.join(HERE, "kinematic_participant.py"),
                    " ".join("--%s %r" % (k, v) for k, v in ARGS.items())))
            os.chmod(wrapper, 0o755)
            env = dict(os.environ, FFSI_COUPLER_EXE=os.path.join(B, "bin", "ffsi-coupler"),
                       FFSI_FLUID_EXE=os.path.join(B, "bin", "ffsi-standin-fluid"),
                       FFSI_SHELL_EXE=wrapper)
            env.pop("FFSI_COUPLING_ENDPOINT", None)
            env.pop("FFSI_RUN_ID", None)
            r = subprocess.run([os.path.join(B, "bin", "ffsi-run"),
                                os.path.join(HERE, "kinematic_standin.case"), "--out",
                                os.path.join(out, "run")], env=env, capture_output=True,
                               text=True, timeout=60)
            logs = r.stderr + "".join(read(os.path.join(out, "run", f))
                                      for f in ("coupler.log", "shell.log", "fluid.log")
                                      if os.path.exists(os.path.join(out, "run", f)))
            self.assertEqual(r.returncode, 0, logs)
            rows = np.genfromtxt(os.path.join(out, "run", "shell", "kinematic_loads.csv"),
                                 delimiter=",", names=True)
            self.assertEqual(len(rows), 40)
            f = FlappingFilament(1.0, 10, (0.0, 0.0), **ARGS)
            ref = f.positions(0.0)
            F0, kf, c = np.array([0.3, -0.2]), 5.0, 0.05  # tests/coupling/standins/fake_fluid.cpp
            for row in rows:
                p, v, _ = f.state(row["t_mid"])
                F = F0 - kf * (p - ref) - c * v
                self.assertAlmostEqual(row["fx"], F[:, 0].sum(), delta=1e-9)
                self.assertAlmostEqual(row["fy"], F[:, 1].sum(), delta=1e-9)
                self.assertAlmostEqual(row["power"], (F * v).sum(), delta=1e-9)
            self.assertGreater(np.abs(rows["power"]).max(), 0.1)
        finally:
            shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    unittest.main(verbosity=2)
