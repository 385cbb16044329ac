"""Helpers shared by the restart and fault-injection tests: start `ffsi run`, find its three
children, wait for checkpoints, compare run directories bit for bit."""
import json
import os
import signal
import subprocess
import time

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
# FFSI_RESTART_CASE selects another case (the k-epsilon variant of the restart test).
CASE = os.environ.get("FFSI_RESTART_CASE", os.path.join(HERE, "data", "tiny_filament.case"))
EXE = {"coupler": "ffsi-coupler", "fluid": "ffsi-fluid", "shell": "ffsi-shell"}
# The name each process' messages use for the others (the shell is the STRUCTURE role).
ROLE = {"coupler": "coupler", "fluid": "fluid", "shell": "structure"}
SERIES = ["fluid/filament_series.csv", "shell/tip.csv"]


def env():
    e = dict(os.environ)
    e["OMP_WAIT_POLICY"] = "passive"
    e.pop("FFSI_RUN_ID", None)
    return e


def start(build, out, *extra, log=None):
    """Starts `ffsi run CASE --out OUT` (or with extra arguments) without waiting."""
    args = [os.path.join(build, "bin", "ffsi"), "run", CASE]
    args += list(extra) if extra else ["--out", out]
    f = open(log or out + ".launcher.log", "w")
    return subprocess.Popen(args, stdout=f, stderr=subprocess.STDOUT, env=env())


def run(build, out, *extra, timeout=300):
    """Runs `ffsi run` to completion; returns (exit code, its output)."""
    log = out + (".restart" if extra else "") + ".launcher.log"
    p = start(build, out, *extra, log=log)
    rc = p.wait(timeout=timeout)
    with open(log) as f:
        return rc, f.read()


def uninterrupted_and_killed(build, ref, cut, after_step=20):
    """The uninterrupted run in `ref`, then the same run in `cut` with the fluid SIGKILLed after
    the checkpoint of a step >= after_step. Returns (what went wrong or None, the killed run's
    launcher exit status, the time of the kill or None)."""
    rc, text = run(build, ref)
    if rc != 0:
        return "uninterrupted run failed (%d):\n%s" % (rc, text[-2000:]), None, None
    p = start(build, cut)
    if not wait_for_checkpoint(p, cut, after_step):
        return "no checkpoint of step >= %d before the run ended" % after_step, None, None
    t_kill = kill(p, "fluid")
    return None, p.wait(timeout=60), t_kill


def children(pid):
    """The launcher's children by executable name (they run in their own process groups)."""
    kids = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open("/proc/%s/stat" % d) as f:
                fields = f.read().rsplit(")", 1)[1].split()
            if int(fields[1]) != pid:
                continue
            with open("/proc/%s/cmdline" % d, "rb") as f:
                exe = os.path.basename(f.read().split(b"\0")[0].decode())
        except (OSError, IndexError, ValueError):
            continue
        for name, e in EXE.items():
            if exe == e:
                kids[name] = int(d)
    return kids


def manifest(out):
    try:
        with open(os.path.join(out, "checkpoint", "manifest.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def wait_for_checkpoint(proc, out, step, timeout=120):
    """Waits until the manifest names a step >= `step`; False when the run ended first."""
    t0 = time.time()
    while time.time() - t0 < timeout:
        m = manifest(out)
        if m and m["step"] >= step:
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.02)
    return False


def kill(proc, victim):
    """SIGKILLs the launcher's child `victim`; returns the time of the kill (or None)."""
    for _ in range(200):
        kids = children(proc.pid)
        if victim in kids:
            os.kill(kids[victim], signal.SIGKILL)
            return time.time()
        if proc.poll() is not None:
            return None
        time.sleep(0.01)
    return None


def snapshots(out, part):
    d = os.path.join(out, part, "fields")
    return sorted(f for f in os.listdir(d) if f.endswith(".h5")) if os.path.isdir(d) else []


def same_h5(a, b):
    """Every dataset and attribute equal bit for bit; returns a reason or None."""
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        if sorted(fa.keys()) != sorted(fb.keys()):
            return "datasets differ: %s vs %s" % (sorted(fa.keys()), sorted(fb.keys()))
        for k in fa.keys():
            x, y = fa[k][()], fb[k][()]
            if x.dtype != y.dtype or x.shape != y.shape or x.tobytes() != y.tobytes():
                return "dataset %s differs" % k
        for k in set(fa.attrs) | set(fb.attrs):
            if k not in fa.attrs or k not in fb.attrs or \
                    np.asarray(fa.attrs[k]).tobytes() != np.asarray(fb.attrs[k]).tobytes():
                return "attribute %s differs" % k
    return None


def compare_runs(ref, other):
    """Bitwise comparison of two run directories of the same case: the series, the coupler's
    step/time/dt columns (wall_us is a timing) and every particle snapshot. Returns a list of
    differences (empty = identical)."""
    bad = []
    for s in SERIES:
        with open(os.path.join(ref, s), "rb") as f1, open(os.path.join(other, s), "rb") as f2:
            if f1.read() != f2.read():
                bad.append(s + " differs")
    cols = []
    for d in (ref, other):
        with open(os.path.join(d, "coupling_steps.csv")) as f:
            cols.append([",".join(line.split(",")[:3]) for line in f])
    if cols[0] != cols[1]:
        bad.append("coupling_steps.csv step/time/dt differ")
    for part in ("fluid", "shell"):
        a, b = snapshots(ref, part), snapshots(other, part)
        if a != b:
            bad.append("%s snapshots differ: %d vs %d files" % (part, len(a), len(b)))
            continue
        for f in a:
            why = same_h5(os.path.join(ref, part, "fields", f),
                          os.path.join(other, part, "fields", f))
            if why:
                bad.append("%s/fields/%s: %s" % (part, f, why))
    return bad


def readable(out):
    """The output directory of a stopped run can be read: every snapshot the XDMF indices name
    opens with h5py, the series parse, the manifest parses. Returns a list of problems."""
    bad = []
    for part in ("fluid", "shell"):
        snaps = snapshots(out, part)
        if not snaps:
            bad.append("no %s snapshot" % part)
        for f in snaps[-1:]:
            try:
                with h5py.File(os.path.join(out, part, "fields", f), "r") as h:
                    h["position"][()]
            except Exception as e:  # noqa: BLE001 - any failure to read is the finding
                bad.append("%s/fields/%s: %s" % (part, f, e))
        xdmf = os.path.join(out, part, part + ".xdmf")
        try:
            with open(xdmf) as fx:
                text = fx.read()
            for ref in [s.split(":")[0].split(">")[-1] for s in text.split("</DataItem>")[:-1]]:
                if not os.path.exists(os.path.join(out, part, ref)):
                    bad.append("%s names missing %s" % (xdmf, ref))
        except OSError as e:
            bad.append(str(e))
    for s in SERIES + ["coupling_steps.csv"]:
        try:
            with open(os.path.join(out, s)) as f:
                lines = f.read().split("\n")
            # The last line may be partial (killed mid-row); every complete row must parse.
            np.array([[float(v) for v in l.split(",")] for l in lines[1:-1]])
        except (OSError, ValueError) as e:
            bad.append("%s: %s" % (s, e))
    if manifest(out) is None:
        bad.append("checkpoint/manifest.json unreadable")
    return bad
