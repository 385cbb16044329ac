#!/usr/bin/python3
"""A step that does not converge stops the run with the last committed state written, and the
run resumes from it with other iteration settings (the tiny filament coupled implicitly,
tests/reliability/data/tiny_filament_implicit.case, 60 steps, checkpoint every 5):

 1. an uninterrupted run;
 2. the same run with the fluid SIGKILLed after the checkpoint of step >= 20;
 3. a restart with `coupling.iterations { tolerance: 1e-12 max_iterations: 2 }` is accepted
    (these settings are outside the checkpoint's case_hash), its first step cannot converge,
    and the run stops (launcher status 3; fluid and shell exit 0) with the coupler's named
    error: the step, the count, the residual history and the committed step it wrote, the one
    it resumed from;
 4. a restart from there with the case's own settings completes, bit-identical to 1;
 5. with open boundaries (inflow and outflow buffers instead of the periodic x axis) and a
    tolerance of 3e-5 (at 1e-4 and 5e-5 no step after the first needed more correctors than it
    did, so none could be the first to need more; at 3e-5 step 11 is the first to need 6): an
    uninterrupted run; then a fresh run with max_iterations one below the most correctors a step
    of it took stops at the first such step s, writing the state of step s - 1 (off the
    every-5 schedule when s - 1 is), and a restart from it with the case's own settings is
    bit-identical to the uninterrupted run. (That the fluid's state, taken back to the start of
    a step whose start emitted, resumes bit-identically is the unit test
    OpenBoundaries.StateOfAnAbandonedStepResumesBitIdentically.)
 6. a restart with another `relaxation` (it shapes the accelerator's stored history) is refused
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


OPEN_X = ("periodic: [true, true]", "periodic: [false, true]\n"
          "  inflow { axis: 0 face: LO velocity: 1 }\n  outflow { axis: 0 face: HI pressure: 0 }")

WROTE = (r"step (\d+) \(t = [^)]*\): the coupling iterations did not converge in (\d+) "
         r"correctors \(residual [^;]*; history [^)]*\); the state of the last committed step "
         r"(\d+) is written: `ffsi run CASE --restart RUN_DIR` resumes from it")


def stopped_writing(rc, text, out, step, correctors):
    """The run stopped at `step` after `correctors` correctors, having written step - 1: the
    launcher's status 3 and the coupler's reason, the participants' status 0, the manifest."""
    m = re.search(WROTE, text)
    good = (rc == 3 and m is not None and int(m.group(1)) == step and
            int(m.group(2)) == correctors and int(m.group(3)) == step - 1 and
            "exit status: coupler 3, fluid 0, shell 0" in text and
            runs.manifest(out)["step"] == step - 1)
    return good, (m.group(0)[:160] + "..." if m else "no named error")


def open_boundaries(build, out):
    """Stage 5 (see above); returns whether it passed."""
    text = open(BASE).read()
    assert OPEN_X[0] in text, BASE + ": its periodic line changed; update this test"
    assert OWN in text, BASE + ": its iterations line changed; update this test"
    own_open = OWN.replace("tolerance: 1e-4", "tolerance: 3e-5")
    own = os.path.join(out, "open.case")
    with open(own, "w") as f:
        f.write(text.replace(*OPEN_X).replace(OWN, own_open))
    ref, cut = os.path.join(out, "open_uninterrupted"), os.path.join(out, "open_run")
    runs.CASE = own
    rc, text = runs.run(build, ref)
    if rc != 0:
        print("open boundaries: uninterrupted run failed (%d): %s" % (rc, text[-1500:]))
        return False
    with open(os.path.join(ref, "coupling_steps.csv")) as f:
        counts = [int(line.split(",")[4]) for line in list(f)[1:]]
    most = max(counts)
    step = 1 + next(i for i, n in enumerate(counts) if n == most)
    if most < 2 or step < 2:
        print("open boundaries: FAIL: the run took at most %d correctors (step %d); the test needs"
              " a later step with more than one" % (most, step))
        return False
    with open(own.replace(".case", "_fewer.case"), "w") as f:
        f.write(open(own).read().replace(own_open, own_open.replace(
            "reuse_steps", "max_iterations: %d reuse_steps" % (most - 1))))
    runs.CASE = f.name
    rc, text = runs.run(build, cut)
    good, said = stopped_writing(rc, text, cut, step, most - 1)
    print("open boundaries, max_iterations %d: exit %d, %s %s" % (
        most - 1, rc, said, "ok" if good else "FAIL:\n" + text[-1500:]))
    if not good:
        return False
    runs.CASE = own
    rc, text = runs.run(build, cut, "--restart", cut)
    bad = runs.compare_runs(ref, cut) if rc == 0 else ["restart failed (%d): %s" % (rc, text[-800:])]
    for b in bad:
        print("  DIFFERS: " + b)
    print("open boundaries: restart with the case's own settings from the written step %d (%s): "
          "%s" % (step - 1, "on the checkpoint schedule" if (step - 1) % 5 == 0 else
                  "off the checkpoint schedule",
                  "bit-identical to the uninterrupted run" if not bad else "FAIL"))
    return not bad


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
    good, said = stopped_writing(rc, text, cut, step + 1, 2)
    ok &= good
    print("restart with tolerance 1e-12, max_iterations 2: exit %d, %s %s" % (
        rc, said, "ok" if good else "FAIL:\n" + text[-1500:]))

    runs.CASE = BASE
    rc, text = runs.run(build, cut, "--restart", cut)
    bad = runs.compare_runs(ref, cut) if rc == 0 else ["restart failed (%d): %s" % (rc, text[-800:])]
    for b in bad:
        print("  DIFFERS: " + b)
    ok &= not bad
    print("restart with the case's own settings from step %d: %s" % (
        step, "bit-identical to the uninterrupted run" if not bad else "FAIL"))

    ok &= open_boundaries(build, out)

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
