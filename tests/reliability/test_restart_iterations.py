#!/usr/bin/python3
"""A run stopped by a non-converging step resumes with other iteration settings (the tiny
filament coupled implicitly, tests/reliability/data/tiny_filament_implicit.case, 60 steps,
checkpoint every 5):

 1. an uninterrupted run;
 2. the same run with the fluid SIGKILLed after the checkpoint of step >= 20;
 3. a restart with `coupling.iterations { tolerance: 1e-12 max_iterations: 2 }` is accepted
    (these settings are outside the checkpoint's case_hash), its first step cannot converge,
    and the run stops (launcher status 3) with the coupler's named error: the step, the count,
    the residual history and the checkpoint step to resume from, the one it resumed from;
 4. a restart from there with the case's own settings completes, bit-identical to 1;
 5. a restart with another `relaxation` (it shapes the accelerator's stored history) is refused
    as another case.

Usage: test_restart_iterations.py BUILD_DIR OUT_DIR"""
import os
import re
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import runs  # noqa: E402

BASE = os.path.join(runs.HERE, "data", "tiny_filament_implicit.case")
OWN = "iterations { acceleration: IQN_ILS tolerance: 1e-4 reuse_steps: 4 }"


def variant(out, name, iterations):
    text = open(BASE).read()
    assert OWN in text, BASE + ": its iterations block changed; update this test"
    path = os.path.join(out, name + ".case")
    with open(path, "w") as f:
        f.write(text.replace(OWN, iterations))
    return path


def main():
    build, out = sys.argv[1], sys.argv[2]
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    strict = variant(out, "strict", "iterations { acceleration: IQN_ILS tolerance: 1e-12 "
                     "max_iterations: 2 reuse_steps: 4 }")
    other = variant(out, "other_relaxation", "iterations { acceleration: IQN_ILS tolerance: 1e-4 "
                    "reuse_steps: 4 relaxation: 0.3 }")
    ref, cut = os.path.join(out, "uninterrupted"), os.path.join(out, "run")
    runs.CASE = BASE
    failed, _, _ = runs.uninterrupted_and_killed(build, ref, cut)
    if failed:
        print(failed)
        return 1
    step = runs.manifest(cut)["step"]
    print("killed the fluid after the checkpoint of step %d" % step)
    ok = True

    runs.CASE = strict
    rc, text = runs.run(build, cut, "--restart", cut)
    m = re.search(r"step (\d+) \(t = [^)]*\): the coupling iterations did not converge in 2 "
                  r"correctors \(residual [^;]*; history [^)]*\); the last checkpoint is step "
                  r"(\d+): `ffsi run CASE --restart RUN_DIR` resumes from it", text)
    good = rc == 3 and m is not None and int(m.group(1)) == step + 1 and int(m.group(2)) == step
    ok &= good
    print("restart with tolerance 1e-12, max_iterations 2: exit %d, %s %s" % (
        rc, m.group(0)[:150] + "..." if m else "no named error", "ok" if good else
        "FAIL:\n" + text[-1500:]))

    runs.CASE = BASE
    rc, text = runs.run(build, cut, "--restart", cut)
    bad = runs.compare_runs(ref, cut) if rc == 0 else ["restart failed (%d): %s" % (rc, text[-800:])]
    for b in bad:
        print("  DIFFERS: " + b)
    ok &= not bad
    print("restart with the case's own settings from step %d: %s" % (
        step, "bit-identical to the uninterrupted run" if not bad else "FAIL"))

    runs.CASE = other
    rc, text = runs.run(build, cut, "--restart", cut)
    good = rc == 2 and "belongs to another case" in text
    ok &= good
    print("restart with another relaxation: exit %d, %s" % (
        rc, "refused as another case ok" if good else "FAIL: " + text[-500:]))
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
