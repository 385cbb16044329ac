#!/usr/bin/env python3
"""The explicit scheme's failure on cases/validation/filament_light.case (lambda = 0.03): the same
case without its coupling.iterations block must stop before its end time with the fluid's named
error (step, particle, field), all three processes ending nonzero. `ffsi validate
filament_light` (validation.filament_light) checks that the implicit run reaches the end.

  test_light_structure.py BUILD_DIR OUT_DIR
"""
import os
import re
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tools", "study"))
import casetext  # noqa: E402


def main():
    build, out = sys.argv[1], os.path.abspath(sys.argv[2])
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    text = open(os.path.join(ROOT, "cases", "validation", "filament_light.case")).read()
    explicit = casetext.drop_field(casetext.drop_field(text, "coupling.iterations"), "validation")
    assert "iterations" not in explicit.split("coupling {", 1)[1], "iterations block still there"
    case = os.path.join(out, "filament_light_explicit.case")
    with open(case, "w") as f:
        f.write(explicit)
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    env.pop("FFSI_RUN_ID", None)
    p = subprocess.run([os.path.join(build, "bin", "ffsi"), "run", case, "--out",
                        os.path.join(out, "run")], capture_output=True, text=True, env=env,
                       timeout=600)
    log = p.stdout + p.stderr
    print(log[-2000:])
    ok = True
    if p.returncode == 0:
        print("FAIL: the explicit run reached its end (exit 0)")
        ok = False
    m = re.search(r"run aborted: .*step (\d+) \(t = ([0-9.e+-]+)\): particle id \d+ .*field rho = "
                  r"[0-9.e+-]+ outside", log)
    if not m:
        print("FAIL: no named fluid error (step, particle, field) in ffsi run's output")
        ok = False
    else:
        step, t = int(m.group(1)), float(m.group(2))
        print("explicit run stopped at step %d, t = %g (end time 2)" % (step, t))
        ok &= t < 2
    if not re.search(r"exit status: coupler [1-9]\d*, fluid [1-9]\d*, shell [1-9]\d*", log):
        print("FAIL: not all three processes ended nonzero")
        ok = False
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
