#!/usr/bin/env python3
"""The kinematic filament's loads per period of its prescribed motion.

    tools/analysis/kinematic_summary.py RUN [RUN ...] [--window 6 30] [--frequency 0.33]

RUN is a run of the kinematic filament (tools/python_beam/kinematic_participant.py), whose
RUN/shell/kinematic_loads.csv holds the fluid's force on the wall and the power the wall puts
into the fluid at each step's midpoint. Over the whole periods of the motion that fit in the
window, per period: the mean drag coefficient Cd = 2 F_x / (rho U^2 L), the amplitude of the
first harmonic of the lift coefficient, and the mean power into the fluid (in rho U^3 L). Each
is printed as its mean over the periods with the standard error of that mean, the noise against
which a change (of the step, of the model) must be judged. Units: L = U = rho = 1, as in the
study cases (cases/studies/shifting_dt/kinematic_filament_cfl*.case).
"""
import argparse
import os

import numpy as np


def per_period(path, w0, w1, f):
    d = np.genfromtxt(os.path.join(path, "shell", "kinematic_loads.csv"), delimiter=",",
                      names=True)
    t, period, om = d["t_mid"], 1.0 / f, 2 * np.pi * f
    cd, cl, power = [], [], []
    for k in range(int((w1 - w0) // period)):
        m = (t >= w0 + k * period) & (t < w0 + (k + 1) * period)
        tt, fy = t[m], d["fy"][m]
        c = np.trapz(fy * np.cos(om * tt), tt) * 2 / period
        s = np.trapz(fy * np.sin(om * tt), tt) * 2 / period
        cd.append(2 * d["fx"][m].mean())
        cl.append(2 * np.hypot(c, s))
        power.append(-d["power"][m].mean())  # the csv has the power the fluid gives the wall
    return cd, cl, power


def mean_se(v):
    v = np.asarray(v)
    return v.mean(), (v.std(ddof=1) / np.sqrt(len(v)) if len(v) > 1 else float("nan"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--window", type=float, nargs=2, default=[6.0, 30.0])
    ap.add_argument("--frequency", type=float, default=0.33, help="of the motion, U/L")
    a = ap.parse_args()
    for r in a.runs:
        cd, cl, power = per_period(r, a.window[0], a.window[1], a.frequency)
        if not cd:
            raise SystemExit("%s: no whole period in the window %g-%g" % (r, *a.window))
        print("%-28s periods %2d  Cd %.4f ± %.4f  Cl1 %.4f ± %.4f  power %.5f ± %.5f" % (
            os.path.basename(os.path.normpath(r)), len(cd), *mean_se(cd), *mean_se(cl),
            *mean_se(power)))


if __name__ == "__main__":
    main()
