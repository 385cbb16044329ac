#!/usr/bin/python3
"""The replacement structure of docs/replace-structure.md (spring_body.py) coupled to the real
fluid and coupler through `ffsi run --structure` on plate_on_spring.case (L/dx = 8, 60 steps):

 1. the run: all three exit 0 and the launcher says so; the plate moves (finite, |y| > 1e-4 m)
    under the loads it records: body.csv's y, v replayed step by step with the exact solution
    of M y'' = -K y + F_y under its load_y, to 1e-12 of max |y| (so the balance below is about
    the loads the plate integrated, not only the ones it received);
    the impulse of the loads the plate received, sum_n dt_n F^n, equals the impulse of the
    interface reaction the fluid computed (fluid/filament_series.csv cd, cl times
    q = rho U0^2 L / 2 = 0.5), per axis, to TOL;
 2. coupled implicitly: the same case with a coupling.iterations block (IQN-ILS, tolerance
    1e-4) and a light plate (--mass 0.01, lambda = 0.01): the run completes, steps iterate
    (coupling_steps.csv iterations >= 2, residual <= tolerance, the plate's correctors per step
    = the coupler's), and the loads balance as in 1: the plate integrates each step under the
    fluid's last CORRECT loads (the series' cd, cl), whatever the number of correctors;
 3. the three misbehaviours (--misbehave): wrong protocol version in the Handshake and in a
    later message, an array one particle short, silence past the heartbeat limit: each ends the
    run within its time limit, with the named error in the launcher's message and in all three
    logs, and the launcher's exit status (4 for the refused Handshake, 3 for the others).

Usage: test_spring_body.py BUILD_DIR OUT_DIR"""
import csv
import math
import os
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
CASE = os.path.join(HERE, "plate_on_spring.case")
STEPS = 60
HEARTBEAT_TIMEOUT = 1.5  # the case's coupling.heartbeat_timeout
# The fluid sums its pairwise reactions in float32 (eps 6e-8) over 8 interface particles, the
# plate sums the same float values in double: the impulses differ by <= 8 eps = 5e-7 of the
# impulse of |F| (test_real_coupled.py gives the reasoning). A lost or doubled stage fails by
# far more (>= 1e-2).
TOL = 1e-6
ITERATIONS = "iterations { acceleration: IQN_ILS tolerance: 1e-4 }"
# name: (launcher status, words in every log, time limit in s). The silent plate
# sleeps 2 heartbeat limits + 1 s, then reads why the run ended; the others end at once.
MISBEHAVIOURS = {
    "handshake-version": (4, "protocol version 2, coupler speaks 1", 5.0),
    "late-version": (3, "protocol version 2, this side speaks 1", 5.0),
    "short-array": (3, "interface_state.position has 14 values, expected 16", 5.0),
    "silence": (3, "structure participant (spring-body 1.0) silent for",
                2 * HEARTBEAT_TIMEOUT + 1 + 3.0),
}


def run(build, out, *extra, case=CASE):
    env = dict(os.environ, FFSI_PROTO_PYTHON=os.path.join(build, "python"), OMP_NUM_THREADS="1",
               OMP_WAIT_POLICY="passive")
    for k in ("FFSI_COUPLING_ENDPOINT", "FFSI_RUN_ID", "FFSI_SHELL_EXE", "FFSI_FLUID_EXE"):
        env.pop(k, None)
    body = "/usr/bin/python3 " + os.path.join(HERE, "spring_body.py")
    t0 = time.time()
    p = subprocess.run([os.path.join(build, "bin", "ffsi"), "run", case, "--out", out,
                        "--structure", " ".join((body,) + extra)], env=env,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120)
    return p.returncode, p.stdout, time.time() - t0


def column(path, name):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    key = [k for k in rows[0] if k.split(" ")[0] == name][0]
    return [float(r[key]) for r in rows]


def replayed(body, mass, frequency=0.5):
    """Largest |y, v dt| difference of body.csv from its own loads replayed exactly."""
    w, y0, v0, worst = 2 * math.pi * frequency, 0.0, 0.0, 0.0
    for dt, y, v, f in zip(*(column(body, k) for k in ("dt", "y", "v", "load_y"))):
        c, s, e = math.cos(w * dt), math.sin(w * dt), y0 - f / (mass * w * w)
        y1, v1 = f / (mass * w * w) + e * c + v0 / w * s, -e * w * s + v0 * c
        worst, y0, v0 = max(worst, abs(y1 - y), abs(v1 - v) * dt), y, v
    return worst


def coupled(build, out, implicit=False):
    d = os.path.join(out, "implicit" if implicit else "coupled")
    case, extra, mass = CASE, (), 1.5  # spring_body.py's default mass
    if implicit:
        case, extra, mass = d + ".case", ("--mass", "0.01"), 0.01
        with open(CASE) as f, open(case, "w") as g:
            g.write(f.read().replace("coupling {", "coupling {\n  " + ITERATIONS, 1))
    rc, text, took = run(build, d, *extra, case=case)
    print("%s run: exit %d in %.1f s" % ("implicit" if implicit else "coupled", rc, took))
    if rc != 0 or "exit status: coupler 0, fluid 0, shell 0" not in text:
        print(text[-3000:])
        return False
    ok = True
    body = os.path.join(d, "shell", "body.csv")
    y = column(body, "y")
    moved = len(y) == STEPS and all(math.isfinite(v) for v in y) and max(map(abs, y)) > 1e-4
    replay = replayed(body, mass) / max(map(abs, y))
    moved &= replay <= 1e-12
    ok &= moved
    print("plate motion: %d rows, max |y| %.4g m, replayed from its loads to %.3g of it %s" % (
        len(y), max(map(abs, y)), replay, "ok" if moved else "FAIL"))
    series = os.path.join(d, "fluid", "filament_series.csv")
    dt_fluid, dt_body = column(series, "dt"), column(body, "dt")
    same_dt = len(dt_fluid) == STEPS and dt_fluid == dt_body
    ok &= same_dt
    if implicit:
        steps = os.path.join(d, "coupling_steps.csv")
        its, res = column(steps, "iterations"), column(steps, "residual")
        good = (len(its) == STEPS and min(its) >= 2 and max(res) <= 1e-4 and
                column(body, "correctors") == its)
        ok &= good
        print("iterations: mean %.2f, max %d, min %d, residual max %.3g %s" % (
            sum(its) / len(its), max(its), min(its), max(res), "ok" if good else "FAIL"))
    for axis, coefficient in (("x", "cd"), ("y", "cl")):
        fluid = [0.5 * c for c in column(series, coefficient)]
        plate = column(body, "load_" + axis)
        i_fluid = sum(f * h for f, h in zip(fluid, dt_fluid))
        i_plate = sum(f * h for f, h in zip(plate, dt_body))
        scale = sum(abs(f) * h for f, h in zip(fluid, dt_fluid))
        rel = abs(i_plate - i_fluid) / scale
        good = same_dt and scale > 1e-3 and rel <= TOL
        ok &= good
        print("load balance %s: plate %.12g, fluid reaction %.12g, |diff|/sum|F|dt %.3g (<= %g) "
              "%s" % (axis, i_plate, i_fluid, rel, TOL, "ok" if good else "FAIL"))
    return ok


def misbehaviour(build, out, name):
    status, words, limit = MISBEHAVIOURS[name]
    d = os.path.join(out, name)
    rc, text, took = run(build, d, "--misbehave", name)
    problems = []
    if rc != status:
        problems.append("launcher exit %d, expected %d" % (rc, status))
    if took > limit:
        problems.append("took %.1f s, limit %.1f s" % (took, limit))
    if "run aborted: " not in text or words not in text.split("run aborted: ")[-1]:
        problems.append("the launcher's message does not name it")
    for log in ("coupler", "fluid", "shell"):
        with open(os.path.join(d, log + ".log")) as f:
            if words not in f.read():
                problems.append("%s.log does not name it" % log)
    print("%-17s exit %d in %.2f s: %s" % (name, rc, took, "; ".join(problems) or "ok"))
    if problems:
        print(text[-2000:])
    return not problems


def main():
    build, out = sys.argv[1], sys.argv[2]
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    ok = coupled(build, out)
    ok &= coupled(build, out, implicit=True)
    for name in MISBEHAVIOURS:
        ok &= misbehaviour(build, out, name)
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
