#!/usr/bin/python3
"""ffsi STRUCTURE participant whose interface follows a prescribed flapping motion: a filament
of length L clamped at the origin whose tangent angle is

    theta(s, t) = r(t) A (s / L) sin(omega t - k s / L),   r(t) = ramp from 0 to 1 over t_ramp,

an inextensible shape (positions are the integral of the unit tangent), i.e. the kind of
motion the free filament settles into, with its amplitude, frequency and phase lag fixed.

    kinematic_participant.py CASE --out DIR [--amplitude A] [--frequency F] [--wavenumber K]
                             [--ramp T]

The loads do not move it, so the fluid's answer to a given wall motion can be checked on its
own: the time step, a wall treatment or a resolution must not change the loads or the power the
wall puts into the fluid (docs/filament.md, "The answer and the step"). The case's `shell.beam`
gives L, the origin and the number of particles (`resolution`); the angle is taken as 0.

Writes DIR/kinematic_loads.csv: per committed step, t at the middle of the step, the summed
force (Fx, Fy) of the last CORRECT's loads (they act at t^n+1/2) and the power they do on the
wall, sum_i F_i . v_i(t^n+1/2) (negative: the wall works on the fluid). Uses the protocol code
of beam_participant.py (the same checks and heartbeats).
"""
import argparse
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

from beam_participant import (Participant, connect_endpoint, curve_keys, failed,  # noqa
                              interface_state, load_case, log, pb)


class FlappingFilament:
    """Midpoint particles of n equal segments; positions by Gauss quadrature of the tangent."""

    def __init__(self, length, n, origin, amplitude, frequency, wavenumber, ramp):
        self.L, self.n, self.origin = length, n, np.asarray(origin, dtype=float)
        self.A, self.omega, self.k, self.ramp = amplitude, 2 * math.pi * frequency, wavenumber, ramp
        self.h = length / n
        self.s = (np.arange(n) + 0.5) * self.h
        # 8-point Gauss-Legendre on each of 64 sub-intervals of [0, s_i]: exact to round-off
        # for the smooth integrand.
        g, w = np.polynomial.legendre.leggauss(8)
        m = 64
        a = np.linspace(0, 1, m + 1)
        nodes = (0.5 * (a[:-1, None] + a[1:, None]) + 0.5 * (a[1:, None] - a[:-1, None]) * g)
        self.q = nodes.ravel()                                        # on [0, 1]
        self.qw = (0.5 * (a[1:, None] - a[:-1, None]) * w).ravel()    # weights on [0, 1]

    def ramp_factor(self, t):
        if self.ramp <= 0 or t >= self.ramp:
            return 1.0
        return 0.5 * (1 - math.cos(math.pi * max(t, 0.0) / self.ramp))

    def theta(self, s, t):
        return self.ramp_factor(t) * self.A * (s / self.L) * np.sin(self.omega * t - self.k * s / self.L)

    def positions(self, t):
        ss = self.s[:, None] * self.q[None, :]
        th = self.theta(ss, t)
        wt = self.s[:, None] * self.qw[None, :]
        x = (wt * np.cos(th)).sum(axis=1)
        y = (wt * np.sin(th)).sum(axis=1)
        return self.origin + np.stack([x, y], axis=1)

    def state(self, t):
        eps = 1e-6
        pos = self.positions(t)
        vel = (self.positions(t + eps) - self.positions(t - eps)) / (2 * eps)
        th = self.theta(self.s, t)
        nrm = np.stack([-np.sin(th), np.cos(th)], axis=1)  # tangent (cos, sin) turned by +90 deg
        return pos, vel, nrm


def state_message(f, t):
    return interface_state(*f.state(t), t)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("case")
    ap.add_argument("--out", default=".")
    ap.add_argument("--backend", default="cpu", help="ignored")
    ap.add_argument("--amplitude", type=float, default=0.55, help="A, tip tangent angle (rad)")
    ap.add_argument("--frequency", type=float, default=0.33, help="f (1/s)")
    ap.add_argument("--wavenumber", type=float, default=1.5, help="k, phase lag over L (rad)")
    ap.add_argument("--ramp", type=float, default=2.0, help="amplitude ramp time (s)")
    a = ap.parse_args(argv)
    try:
        case = load_case(a.case)
        b = case.shell.beam
        n = int(round(case.resolution))  # particles along the filament, as the Python beam
        f = FlappingFilament(b.length, n, tuple(b.origin) or (0.0, 0.0), a.amplitude,
                             a.frequency, a.wavenumber, a.ramp)
        endpoint = connect_endpoint(case)
        curve = curve_keys(case, endpoint)
    except Exception as err:  # bad input: no coupler contact yet
        log("%s: %s" % (a.case, err))
        return 2
    os.makedirs(a.out, exist_ok=True)
    run_id = os.environ.get("FFSI_RUN_ID") or case.coupling.run_id
    d = pb.InterfaceDefinition()
    d.reference_position.extend(f.positions(0.0).ravel().tolist())
    d.area.extend([f.h] * n)
    d.thickness.extend([case.shell.nondimensional.thickness or 0.01] * n)
    d.id.extend(range(n))
    log("kinematic filament: %d particles, A=%g f=%g k=%g ramp=%g" % (
        n, a.amplitude, a.frequency, a.wavenumber, a.ramp))
    p = None
    try:
        p = Participant(endpoint, run_id, case.coupling.connect_timeout or 30.0, curve)
        p.initialize(n, 2, d, state_message(f, 0.0), 1.0, implicit=False)
        csv = open(os.path.join(a.out, "kinematic_loads.csv"), "w")
        csv.write("t_mid,fx,fy,power\n")
        last = None
        while True:
            stage, step, sc, loads = p.next()
            if stage == pb.COMMIT:
                if last is not None:
                    csv.write("%.17g,%.17g,%.17g,%.17g\n" % last)
                p.committed(1.0)
                if sc.stop:
                    break
                continue
            tau = 0.5 * sc.dt if stage == pb.PREDICT else sc.dt
            if stage == pb.CORRECT:
                F = np.asarray(loads.force, dtype=float).reshape(n, 2)
                tm = sc.time + 0.5 * sc.dt
                v = f.state(tm)[1]
                last = (tm, F[:, 0].sum(), F[:, 1].sum(), float((F * v).sum()))
            p.send_state(state_message(f, sc.time + tau))
        csv.close()
        p.close()
        return 0
    except Exception as err:
        return failed(p, err)


if __name__ == "__main__":
    sys.exit(main())
