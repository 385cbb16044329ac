#!/usr/bin/python3
"""A finished run is extended by restarting it with a later end (tiny filament, CPU):

 1. the uninterrupted run of tests/reliability/data/tiny_filament.case (60 steps);
 2. the same case stopped at coupling.max_steps 30 (its last checkpoint is step 30), then
    `ffsi run CASE --restart DIR` with the original case: the series, coupler steps and every
    particle snapshot must equal the uninterrupted run's bit for bit;
 3. a restart of the finished 60-step run with the same end is refused (nothing left to run).

Usage: test_restart_extend.py BUILD_DIR OUT_DIR"""
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import runs  # noqa: E402


def main():
    build, out = sys.argv[1], sys.argv[2]
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    full, short = os.path.join(out, "uninterrupted"), os.path.join(out, "extended")
    with open(runs.CASE) as f:
        text = f.read()
    assert "max_steps: 60" in text, runs.CASE + ": its max_steps changed; update this test"
    short_case = os.path.join(out, "short.case")
    with open(short_case, "w") as f:
        f.write(text.replace("max_steps: 60", "max_steps: 30"))
    rc, log = runs.run(build, full)
    if rc != 0:
        print("uninterrupted run failed (%d):\n%s" % (rc, log[-2000:]))
        return 1
    original = runs.CASE
    runs.CASE = short_case
    rc, log = runs.run(build, short)
    runs.CASE = original
    if rc != 0 or runs.manifest(short)["step"] != 30:
        print("the 30-step run failed or did not checkpoint step 30 (%d):\n%s" % (rc, log[-2000:]))
        return 1
    rc, log = runs.run(build, short, "--restart", short)
    if rc != 0:
        print("extending the run failed (%d):\n%s" % (rc, log[-2000:]))
        return 1
    bad = runs.compare_runs(full, short)
    for b in bad:
        print("  DIFFERS: " + b)
    print("extended 30 -> 60 steps: %s" % ("bit-identical" if not bad else "DIFFERENT"))
    rc, log = runs.run(build, full, "--restart", full)
    refused = rc == 2 and "nothing to resume" in log and "extends it" in log
    print("restart of a finished run with the same end: exit %d %s" %
          (rc, "refused with the reason" if refused else "NOT refused as expected: " + log[-500:]))
    return 0 if not bad and refused else 1


if __name__ == "__main__":
    sys.exit(main())
