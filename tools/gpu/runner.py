#!/usr/bin/env python3
"""Runs a list of GPU jobs one at a time before a deadline, resuming checkpointed runs.

    tools/gpu/runner.py JOBS --deadline SECONDS --out DIR [--carry .carry/gpu] [--inbox DIR]

JOBS holds one job per line (blank lines and '#' comments skipped); NAME@SECONDS caps a job's
time below what is left (so that later jobs still run):

    NAME run CASE [ffsi run flags]   a coupled run (`ffsi run`) in WORK/NAME; resumed with
                                     `ffsi run --restart` when WORK/NAME or INBOX/NAME.ckpt.tgz
                                     holds a checkpoint
    NAME cmd SHELL-COMMAND           anything else (tests, benchmarks), output in NAME.log

A job gets the time left before the deadline less a reserve for packing; at its limit it is
stopped (SIGTERM to its process group, SIGKILL 10 s later). Every job's results are packed
into OUT/NAME.tgz: logs, series, diagnostics, metrics, figures and the last two field
snapshots. A run stopped before its end also leaves OUT/NAME.ckpt.tgz, the run directory
without field snapshots, which the next call resumes from when it lands in INBOX. An archive
over 15 MB is sent in parts NAME.tgz.part00, .part01, ... (a file over 16 MiB does not come
back; `cat NAME.tgz.part* > NAME.tgz` joins them, and INBOX takes the parts as they are). Nothing but
the one job runs on the GPU at a time: two processes sharing it run ten times slower.
Environment given to jobs: C (the carry), O (the output folder: files a cmd job leaves there come
back), LD_LIBRARY_PATH, FFSI_SOURCE_DIR, PYTHON.
"""
import argparse
import glob
import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import tarfile
import time

RESERVE_S = 40  # packing and the transfer back
WORK = "/tmp/ffsi-jobs"
RESULT_GLOBS = ["*.log", "metrics.json", "case.resolved.case", "coupling_steps.csv",
                "fluid/*.csv", "fluid/*.json", "fluid/*.png", "shell/*.csv", "*.png",
                "checkpoint/manifest.json"]


def log(msg):
    print(f"[runner {time.strftime('%H:%M:%S')}] {msg}", flush=True)


def parse_jobs(path):
    jobs = []
    for ln, line in enumerate(open(path), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.split(None, 2)
        if len(parts) < 3 or parts[1] not in ("run", "cmd"):
            sys.exit(f"{path}:{ln}: expected 'NAME run CASE [flags]' or 'NAME cmd COMMAND'")
        name, _, cap = parts[0].partition("@")
        try:
            cap = float(cap) if cap else None
        except ValueError:
            sys.exit(f"{path}:{ln}: NAME@SECONDS expects a number after @, got {parts[0]!r}")
        jobs.append((name, parts[1], parts[2], cap))
    return jobs


def run_limited(argv, limit, logpath, env, shell=False):
    with open(logpath, "a") as logf:
        p = subprocess.Popen(argv, stdout=logf, stderr=subprocess.STDOUT, env=env, shell=shell,
                             start_new_session=True)
        try:
            return p.wait(timeout=max(1, limit))
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGTERM)
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
            return "timeout"


# A file over the limit on what comes back from the GPU machine (16 MiB) is left out there:
# archives are sent as NAME.tgz.part00, .part01, ... of at most PART_BYTES each
# (`cat NAME.tgz.part* > NAME.tgz` joins them; the inbox accepts either form).
PART_BYTES = 15_000_000


def split_large(path):
    if os.path.getsize(path) <= PART_BYTES:
        return
    with open(path, "rb") as f:
        k = 0
        while True:
            chunk = f.read(PART_BYTES)
            if not chunk:
                break
            with open(f"{path}.part{k:02d}", "wb") as g:
                g.write(chunk)
            k += 1
    os.remove(path)


def joined_inbox(path):
    """path itself, or path joined from its .partNN pieces when only those are there."""
    parts = sorted(glob.glob(path + ".part[0-9][0-9]"))
    if os.path.exists(path) or not parts:
        return path
    with open(path, "wb") as g:
        for part in parts:
            with open(part, "rb") as f:
                shutil.copyfileobj(f, g)
    return path


def pack(name, rundir, out, finished):
    files = []
    for g in RESULT_GLOBS:
        files += glob.glob(os.path.join(rundir, g))
    snaps = sorted(glob.glob(os.path.join(rundir, "fluid/fields/*.h5")))[-2:]
    snaps += sorted(glob.glob(os.path.join(rundir, "shell/fields/*.h5")))[-2:]
    with tarfile.open(os.path.join(out, f"{name}.tgz"), "w:gz") as t:
        for f in sorted(set(files + snaps)):
            t.add(f, arcname=os.path.join(name, os.path.relpath(f, rundir)))
    split_large(os.path.join(out, f"{name}.tgz"))
    if finished or not os.path.exists(os.path.join(rundir, "checkpoint/manifest.json")):
        return
    # The checkpoint the manifest names, not the older one beside it (size: 16 MiB a file).
    keep = set(json.load(open(os.path.join(rundir, "checkpoint/manifest.json")))["files"].values())

    def wanted(ti):
        if "/fields/" in ti.name or ti.name.endswith(".sock"):
            return None
        if "/checkpoint/" in ti.name and ti.isfile():
            base = os.path.basename(ti.name)
            return ti if base == "manifest.json" or base in keep else None
        return ti

    with tarfile.open(os.path.join(out, f"{name}.ckpt.tgz"), "w:gz") as t:
        t.add(rundir, arcname=name, filter=wanted)
    split_large(os.path.join(out, f"{name}.ckpt.tgz"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("jobs")
    ap.add_argument("--deadline", type=float, required=True, help="seconds from now")
    ap.add_argument("--out", required=True)
    ap.add_argument("--carry", default=".carry/gpu")
    ap.add_argument("--inbox", default="gpu-inbox")
    a = ap.parse_args()
    end = time.time() + a.deadline
    os.makedirs(a.out, exist_ok=True)
    os.makedirs(WORK, exist_ok=True)
    carry = os.path.abspath(a.carry)
    env = dict(os.environ, C=carry, O=os.path.abspath(a.out), LD_LIBRARY_PATH=os.path.join(carry, "lib"),
               FFSI_SOURCE_DIR=os.getcwd(), PYTHON=os.environ.get("PYTHON", "python3"),
               OMP_WAIT_POLICY="passive")
    ffsi = os.path.join(carry, "bin/ffsi")
    for name, kind, rest, cap in parse_jobs(a.jobs):
        left = end - time.time() - RESERVE_S
        if cap is not None:
            left = min(left, cap)
        if left < 20:
            log(f"{name}: skipped, {left:.0f} s left")
            continue
        rundir = os.path.join(WORK, name)
        logpath = os.path.join(a.out if kind == "cmd" else WORK, f"{name}.log")
        t0 = time.time()
        if kind == "cmd":
            rc = run_limited(rest, left, logpath, env, shell=True)
            log(f"{name}: rc={rc} in {time.time() - t0:.0f} s")
            continue
        inbox = joined_inbox(os.path.join(a.inbox, f"{name}.ckpt.tgz"))
        if not os.path.exists(rundir) and os.path.exists(inbox):
            with tarfile.open(inbox) as t:
                t.extractall(WORK)
            log(f"{name}: unpacked {inbox}")
        if os.path.exists(os.path.join(rundir, "checkpoint/manifest.json")):
            argv = [ffsi, "run"] + shlex.split(rest) + ["--restart", rundir]
        else:
            argv = [ffsi, "run"] + shlex.split(rest) + ["--out", rundir]
        log(f"{name}: {' '.join(argv)} (limit {left:.0f} s)")
        rc = run_limited(argv, left, logpath, env)
        log(f"{name}: rc={rc} in {time.time() - t0:.0f} s")
        os.makedirs(rundir, exist_ok=True)
        os.replace(logpath, os.path.join(rundir, f"{name}.log")) if os.path.exists(logpath) else None
        pack(name, rundir, a.out, finished=(rc == 0))
    log("done")


if __name__ == "__main__":
    main()
