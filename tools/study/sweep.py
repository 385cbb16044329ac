#!/usr/bin/python3
"""Runs one filament study: generates the variant cases from cases/filament.case, runs them with
`ffsi run`, classifies each run and writes OUT/STUDY/{results.json, results.csv}, plus a small
`pack/` (decimated series, log tails) for the trip back from the GPU machine.

  sweep.py STUDY --bin DIR [--out OUT] [--backend cpu|cuda] [--resolution K] [--end-time T]
           [--jobs N] [--threads T] [--deadline SECONDS] [--only a,b] [--res-list 27,53]
           [--dry-run]

STUDY: stability | speed_accuracy | force_model | cost (tools/study/studies.py). Timed studies
(speed_accuracy, force_model, cost) run one at a time whatever --jobs says, so their wall times
are not shared; stability runs --jobs at once. --deadline is wall seconds from the start for the
whole study: a run still going then is stopped and classified `timeout` with the time it
reached; runs not started are `not_run`. Needs only the standard library and numpy.
"""
import argparse
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(ROOT, "tools", "analysis"))
import casetext  # noqa: E402
import classify  # noqa: E402
import portable  # noqa: E402
from studies import STUDIES, Variant  # noqa: E402

STOP_GRACE = 8.0  # seconds before the deadline at which running jobs are stopped
PACK_ROWS = 4000  # rows kept per series in the pack (full-rate numbers are in results.json)


def study_base(text, resolution, end_time):
    """The study's base: resolution and end time set, only the final fields written (the studies
    need series, not snapshots), no validation block (no post-processing, which needs h5py)."""
    text = casetext.set_field(text, "resolution", resolution)
    text = casetext.set_field(text, "end_time", end_time)
    text = casetext.set_field(text, "output.field_interval", "0")
    return casetext.drop_field(text, "validation")


def variant_text(base, v):
    text = base
    if v.field:
        text = casetext.set_field(text, v.field, v.value)
    for f, val in v.permit.items():
        text = casetext.set_field(text, f, val)
    return "# study variant %s: %s = %s%s\n%s" % (
        v.name, v.field or "(none)", v.value, "".join(", %s = %s (permission)" % kv
                                                        for kv in v.permit.items()), text)


def periodic(series, end_time, window_frac=0.6):
    """frequency, amplitude (free end y) and mean Cd over the last 40 % (filament_plots.py's
    default window), or the reason there are none."""
    try:
        from periodic import mean_over_periods, periodic_metrics
        t = series["t_star"]
        w0 = t[0] + window_frac * (t[-1] - t[0])
        m = periodic_metrics(t, series["tip_y"], w0)
        sel = t >= w0
        cd, _ = mean_over_periods(t[sel], series["cd"][sel], m["period"])
        return dict(frequency=m["frequency"], amplitude=m["amplitude"], cd_mean=cd,
                    window=[float(w0), float(t[-1])])
    except Exception as e:  # noqa: BLE001 - a non-periodic run is a result, not a crash
        return dict(metrics_missing=str(e))


def decimate_csv(src, dst, rows=PACK_ROWS):
    if not os.path.exists(src):
        return
    with open(src) as f:
        lines = f.readlines()
    head, body = lines[:1], lines[1:]
    step = max(1, len(body) // rows)
    keep = body[::step]
    if body and keep[-1] is not body[-1]:
        keep.append(body[-1])
    os.makedirs(os.path.dirname(dst), exist_ok=True)
    with open(dst, "w") as f:
        f.writelines(head + keep)


def pack_run(run_dir, pack_dir):
    for rel in ("fluid/filament_series.csv", "shell/tip.csv", "fluid/diagnostics.csv",
                "coupling_steps.csv"):
        decimate_csv(os.path.join(run_dir, rel), os.path.join(pack_dir, rel))
    for log in ("fluid.log", "shell.log", "coupler.log", "run.log"):
        text = classify.tail_text(os.path.join(run_dir, log), 3000)
        if text:
            with open(os.path.join(pack_dir, log + ".tail"), "w") as f:
                f.write(text)
    for rel in ("case.resolved.case", "variant.case"):
        p = os.path.join(run_dir, rel)
        if os.path.exists(p):
            shutil.copy(p, os.path.join(pack_dir, rel))


def start(v, case_path, run_dir, a):
    shutil.rmtree(run_dir, ignore_errors=True)
    os.makedirs(run_dir)
    env = dict(os.environ, OMP_NUM_THREADS=str(a.threads), OMP_WAIT_POLICY="passive",
               FFSI_SOURCE_DIR=ROOT)
    cmd = [os.path.join(a.bin, "ffsi"), "run", case_path, "--out", run_dir, "--backend", a.backend]
    log = open(os.path.join(run_dir, "run.log"), "w")
    p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env,
                         start_new_session=True)  # own process group: the deadline kills it all
    return dict(proc=p, log=log, t0=time.time(), cmd=" ".join(cmd), timed_out=False)


def descendants(pid):
    """Process ids below pid (from /proc): `ffsi run` starts each solver in its own process group,
    so killing the launcher's group would leave them running on the GPU."""
    children = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open("/proc/%s/stat" % d) as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
        children.setdefault(ppid, []).append(int(d))
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        for c in children.get(p, []):
            out.append(c)
            todo.append(c)
    return out


def stop_all(jobs, grace=8.0):
    """Deadline: SIGINT to every launcher at once (its clean stop), then after `grace` seconds
    SIGKILL to whatever is left of each run, launcher and solvers alike."""
    kids = {id(j): descendants(j["proc"].pid) for j in jobs}
    for j in jobs:
        try:
            os.killpg(j["proc"].pid, signal.SIGINT)
        except ProcessLookupError:
            pass
    t_end = time.time() + grace
    while time.time() < t_end and any(j["proc"].poll() is None for j in jobs):
        time.sleep(0.2)
    for j in jobs:
        for p in [j["proc"].pid] + kids[id(j)]:
            try:
                os.kill(p, signal.SIGKILL)
            except ProcessLookupError:
                pass
        j["proc"].wait()
        j["timed_out"] = True


def check_case(path, a):
    """`ffsi check` (fast): a rejected case is reported, not run."""
    p = subprocess.run([os.path.join(a.bin, "ffsi"), "check", path], capture_output=True,
                       text=True, env=dict(os.environ, FFSI_SOURCE_DIR=ROOT))
    if p.returncode == 0:
        return None
    lines = [ln for ln in (p.stderr + p.stdout).splitlines() if ln.strip()]
    located = [ln for ln in lines if ".case:" in ln]
    return (located or lines or ["ffsi check failed (exit %d)" % p.returncode])[0].strip()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study", choices=sorted(STUDIES))
    ap.add_argument("--bin", required=True, help="directory holding ffsi, ffsi-fluid, ...")
    ap.add_argument("--out", default="study_out")
    ap.add_argument("--case", default=os.path.join(ROOT, "cases", "filament.case"))
    ap.add_argument("--backend", default="cpu", choices=("cpu", "cuda"))
    ap.add_argument("--resolution", type=float, default=None, help="study base L/dx")
    ap.add_argument("--end-time", type=float, default=None, help="tU0/L to reach")
    ap.add_argument("--jobs", type=int, default=1, help="concurrent runs (untimed studies only)")
    ap.add_argument("--threads", type=int, default=2, help="OMP_NUM_THREADS per run")
    ap.add_argument("--deadline", type=float, default=3600, help="wall seconds for the study")
    ap.add_argument("--only", default="", help="comma-separated variant names")
    ap.add_argument("--res-list", default="", help="speed_accuracy: L/dx values (default "
                    "27,53,80,107,160)")
    ap.add_argument("--q", type=float, default=0.5,
                    help="force scale rho U0^2 L / 2 of the case (filament.case: 0.5)")
    ap.add_argument("--dry-run", action="store_true", help="write the cases, run nothing")
    a = ap.parse_args()
    t_start = time.time()
    S = STUDIES[a.study]
    res = a.resolution if a.resolution is not None else S["resolution"]
    end = a.end_time if a.end_time is not None else S["end_time"]
    jobs = 1 if S["timed"] else max(1, a.jobs)
    out = os.path.join(os.path.abspath(a.out), a.study)
    shutil.rmtree(os.path.join(out, "pack"), ignore_errors=True)
    os.makedirs(out, exist_ok=True)
    variants = S["variants"]
    if a.res_list:
        if a.study != "speed_accuracy":
            ap.error("--res-list is for speed_accuracy")
        variants = [Variant("res%g" % float(r), "resolution", "%g" % float(r))
                    for r in a.res_list.split(",")]
    variants = [v for v in variants if not a.only or v.name in a.only.split(",")]
    base = study_base(open(a.case).read(), "%g" % res, "%g" % end)
    with open(os.path.join(out, "base.case"), "w") as f:
        f.write(base)

    runs = []
    for v in variants:
        d = os.path.join(out, "runs", v.name)
        case = os.path.join(out, "cases", v.name + ".case")
        os.makedirs(os.path.dirname(case), exist_ok=True)
        with open(case, "w") as f:
            f.write(variant_text(base, v))
        runs.append(dict(variant=v, case=case, dir=d))
    if a.dry_run:
        print("cases in %s/cases (diff each against %s/base.case)" % (out, out))
        return 0

    results = []
    pending = list(runs)
    active = []
    deadline = t_start + a.deadline

    def finish(job):
        r = job["run"]
        job["log"].close()
        rc = job["proc"].returncode
        c = classify.classify(r["dir"], end, rc, job["timed_out"], res)
        c.update(periodic(classify.read_csv(os.path.join(r["dir"], "fluid", "filament_series.csv"))
                          or {"t_star": [0]}, end) if c["steps"] > 4 else {})
        mb = classify.momentum_balance(r["dir"], q=a.q)
        if mb:
            c["momentum"] = mb
        c.update(name=r["variant"].name, variant=r["variant"].as_dict(), rc=rc,
                 wall_s=round(time.time() - job["t0"], 2), command=job["cmd"],
                 case=os.path.relpath(r["case"], out), dir=os.path.relpath(r["dir"], out))
        pack_run(r["dir"], os.path.join(out, "pack", r["variant"].name))
        shutil.copy(r["case"], os.path.join(out, "pack", r["variant"].name, "variant.case"))
        results.append(c)
        print("%-16s %-34s t=%-7.3g wall=%6.1fs %s" % (c["name"], c["status"], c["t_reached"],
                                                       c["wall_s"], c["message"][:90]), flush=True)

    while pending or active:
        now = time.time()
        while pending and len(active) < jobs:
            r = pending.pop(0)
            why = check_case(r["case"], a)
            if why:
                results.append(dict(name=r["variant"].name, variant=r["variant"].as_dict(),
                                    outcome="error", status="error", flags=[], t_reached=0.0,
                                    steps=0, message=why, case=os.path.relpath(r["case"], out)))
                print("%-16s error (case rejected): %s" % (r["variant"].name, why), flush=True)
                continue
            if deadline - now < 20 + STOP_GRACE:
                results.append(dict(name=r["variant"].name, variant=r["variant"].as_dict(),
                                    outcome="not_run", status="not_run", flags=[], t_reached=0.0,
                                    steps=0, message="deadline reached before the start",
                                    case=os.path.relpath(r["case"], out)))
                continue
            job = start(r["variant"], r["case"], r["dir"], a)
            job["run"] = r
            active.append(job)
        time.sleep(0.5)
        for job in list(active):
            if job["proc"].poll() is not None:
                active.remove(job)
                finish(job)
        if active and time.time() > deadline - STOP_GRACE:
            stop_all(active, STOP_GRACE)
            for job in active:
                finish(job)
            active = []

    classify.flag_penetration(results)
    print("summary (penetration judged against the base run):")
    for r in results:
        print("  %-16s %s" % (r["name"], r["status"]))
    order = {v.name: i for i, v in enumerate(variants)}
    results.sort(key=lambda r: order.get(r["name"], 0))
    # Reports are committed: this machine's directories are named as the command line names
    # them when that is relative, else OUT and BIN (portable.py).
    here = [(os.path.abspath(d), d if not os.path.isabs(d) else name)
            for d, name in ((a.out, "OUT"), (a.bin, "BIN"))]
    for r in results:
        for key in ("message", "command"):
            if r.get(key):
                r[key] = portable.text(r[key], here)
    meta = dict(study=a.study, resolution=res, end_time=end, backend=a.backend, jobs=jobs,
                threads=a.threads, timed=S["timed"], host=socket.gethostname(),
                cpus=os.cpu_count(), started=time.strftime("%Y-%m-%dT%H:%M:%SZ",
                                                           time.gmtime(t_start)),
                wall_s=round(time.time() - t_start, 1), deadline_s=a.deadline,
                thresholds=classify.thresholds(), command=portable.command(sys.argv),
                base_case=os.path.relpath(os.path.join(out, "base.case"), out))
    gpu = shutil.which("nvidia-smi")
    if gpu and a.backend == "cuda":
        q = subprocess.run([gpu, "--query-gpu=name", "--format=csv,noheader"],
                           capture_output=True, text=True)
        meta["gpu"] = q.stdout.strip()
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump(dict(meta=meta, runs=results), f, indent=1, default=float)
    cols = ["name", "field", "value", "status", "t_reached", "steps", "wall_s", "wall_per_tU",
            "step_wall_median_s", "guard_rate", "guard_rate_rel", "noise_ratio", "frequency", "amplitude",
            "cd_mean", "message"]
    import csv
    with open(os.path.join(out, "results.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in results:
            row = dict(r, field=r["variant"]["field"], value=r["variant"]["value"])
            w.writerow(["" if row.get(c) is None else row.get(c) for c in cols])
    os.makedirs(os.path.join(out, "pack"), exist_ok=True)
    for name in ("results.json", "results.csv", "base.case"):
        shutil.copy(os.path.join(out, name), os.path.join(out, "pack", name))
    print("wrote %s/results.json, results.csv (%.0f s)" % (out, time.time() - t_start))
    return 0


if __name__ == "__main__":
    sys.exit(main())
