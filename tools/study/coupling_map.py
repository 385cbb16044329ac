#!/usr/bin/env python3
"""The coupling schemes' stability map against the mass ratio (docs/implicit-coupling.md).

cases/filament.case at one resolution and end time, for each mass ratio lambda and each scheme:
explicit (no coupling.iterations block), Aitken and IQN-ILS (coupling.iterations with that
acceleration, the block's defaults otherwise). Each run: whether it reached the end time, where
and why it stopped, correctors per step (mean, max), coupled wall seconds per step, and the
flapping metrics (frequency, peak-to-peak amplitude, mean Cd over the last 40 %). Writes
OUT/results.json, OUT/results.csv, OUT/map.md (the table) and OUT/map.png.

  tools/study/coupling_map.py --bin build/bin --out runs/map --resolution 10 --end-time 10 \
      --lambdas 10,3,1.5,0.3,0.1,0.03,0.01,0.003,0.001 --jobs 2
"""
import argparse
import csv
import json
import os
import socket
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import casetext  # noqa: E402
import portable  # noqa: E402
from sweep import periodic  # noqa: E402

# name -> the coupling.iterations block (None: explicit). The *_accept variants commit a step
# whose iterations did not converge (on_non_convergence: ACCEPT) instead of stopping.
SCHEMES = {"explicit": None,
           "aitken": "{ acceleration: AITKEN }",
           "iqn_ils": "{ acceleration: IQN_ILS }",
           "aitken_accept": "{ acceleration: AITKEN on_non_convergence: ACCEPT }",
           "iqn_ils_accept": "{ acceleration: IQN_ILS on_non_convergence: ACCEPT }"}
DEFAULT_SCHEMES = "explicit,aitken,iqn_ils"


def variant_case(base, lam, scheme, cfl):
    text = casetext.set_field(base, "shell.nondimensional.mass_ratio", "%g" % lam)
    if cfl:
        text = casetext.set_field(text, "fluid.cfl", "%g" % cfl)
    if SCHEMES[scheme]:
        text = casetext.set_field(text, "coupling.iterations", SCHEMES[scheme])
    return "# coupling map: mass_ratio %g, scheme %s\n%s" % (lam, scheme, text)


def read_rows(path):
    try:
        with open(path) as f:
            return list(csv.DictReader(f))
    except OSError:
        return []


def result(run_dir, log_path, rc, end_time):
    steps = read_rows(os.path.join(run_dir, "coupling_steps.csv"))
    its = [int(r["iterations"]) for r in steps]
    wall = [float(r["wall_us"]) * 1e-6 for r in steps]
    t = float(steps[-1]["time"]) if steps else 0.0
    reason = ""
    with open(log_path) as f:
        for line in f:
            if "run aborted:" in line:
                reason = line.split("run aborted:", 1)[1].strip()
    r = dict(rc=rc, t_reached=t, steps=len(steps), completed=rc == 0 and t >= end_time * (1 - 1e-9),
             reason=reason[:300], iterations_mean=sum(its) / len(its) if its else None,
             iterations_max=max(its) if its else None,
             wall_per_step_s=sum(wall) / len(wall) if wall else None)
    series = read_rows(os.path.join(run_dir, "fluid", "filament_series.csv"))
    if len(series) > 4:
        import numpy as np
        # Columns are named with their unit ("tip_y [L]").
        cols = {k.split(" [")[0]: np.array([float(s[k]) for s in series]) for k in series[0]}
        r.update(periodic(cols, end_time))
    return r


def chart(results, lambdas, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
    present = [s for s in SCHEMES if any(r["scheme"] == s for r in results)]
    for k, scheme in enumerate(present):
        rows = [r for r in results if r["scheme"] == scheme]
        lam = [r["lambda"] for r in rows]
        ok = [r["lambda"] for r in rows if r["completed"]]
        bad = [r["lambda"] for r in rows if not r["completed"]]
        ax[0].scatter(ok, [k] * len(ok), marker="o", c="tab:green", s=60)
        ax[0].scatter(bad, [k] * len(bad), marker="x", c="tab:red", s=60)
        for r in rows:
            if not r["completed"]:
                ax[0].annotate("t=%.2g" % r["t_reached"], (r["lambda"], k), fontsize=7,
                               xytext=(0, 6), textcoords="offset points", ha="center")
        its = [(r["lambda"], r["iterations_mean"]) for r in rows if r["iterations_mean"]]
        if its:
            ax[1].plot(*zip(*sorted(its)), "o-", label=scheme)
        base = {r["lambda"]: r["wall_per_step_s"] for r in results
                if r["scheme"] == "explicit" and r["wall_per_step_s"]}
        rel = [(r["lambda"], r["wall_per_step_s"] / base[r["lambda"]]) for r in rows
               if r["wall_per_step_s"] and r["lambda"] in base]
        if rel:
            ax[2].plot(*zip(*sorted(rel)), "o-", label=scheme)
        del lam
    ax[0].set_yticks(range(len(present)), present)
    ax[0].set_title("reached the end (o) or stopped (x)")
    ax[1].set_title("correctors per step (mean)")
    ax[2].set_title("wall per step / explicit's")
    for a in ax:
        a.set_xscale("log")
        a.set_xlabel("mass ratio $\\lambda$")
        a.set_xlim(min(lambdas) / 2, max(lambdas) * 2)
    ax[1].legend(), ax[2].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--case", default=os.path.join(ROOT, "cases", "filament.case"))
    ap.add_argument("--resolution", type=float, default=10)
    ap.add_argument("--end-time", type=float, default=10)
    ap.add_argument("--cfl", type=float, default=None, help="fluid.cfl (default: the case's)")
    ap.add_argument("--lambdas", default="10,3,1.5,0.3,0.1,0.03,0.01")
    ap.add_argument("--schemes", default=DEFAULT_SCHEMES, help="of: " + ",".join(SCHEMES))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--report", action="store_true",
                    help="run nothing: rebuild the table and chart from OUT's finished runs")
    a = ap.parse_args()
    lambdas = [float(x) for x in a.lambdas.split(",")]
    out = os.path.abspath(a.out)
    os.makedirs(os.path.join(out, "cases"), exist_ok=True)
    base = casetext.set_field(open(a.case).read(), "resolution", "%g" % a.resolution)
    base = casetext.set_field(base, "end_time", "%g" % a.end_time)
    base = casetext.set_field(base, "output.field_interval", "0")
    base = casetext.drop_field(base, "validation")
    runs = []
    for scheme in a.schemes.split(","):
        for lam in lambdas:
            name = "%s_lambda%g" % (scheme, lam)
            path = os.path.join(out, "cases", name + ".case")
            with open(path, "w") as f:
                f.write(variant_case(base, lam, scheme, a.cfl))
            runs.append(dict(name=name, scheme=scheme, **{"lambda": lam}, case=path,
                             dir=os.path.join(out, "runs", name)))
    env = dict(os.environ, OMP_NUM_THREADS=str(a.threads), OMP_WAIT_POLICY="passive")
    env.pop("FFSI_RUN_ID", None)
    t0, pending, active, results = time.time(), list(runs), [], []
    if a.report:
        pending = []
        for r in runs:
            log = r["dir"] + ".log"
            if not os.path.exists(log):
                continue
            done = "ffsi run: done" in open(log).read()
            res = dict(name=r["name"], scheme=r["scheme"], case=os.path.relpath(r["case"], out),
                       **{"lambda": r["lambda"]})
            res.update(result(r["dir"], log, 0 if done else 1, a.end_time))
            results.append(res)
    while pending or active:
        while pending and len(active) < a.jobs:
            r = pending.pop(0)
            log = r["dir"] + ".log"
            os.makedirs(os.path.dirname(log), exist_ok=True)
            cmd = [os.path.join(a.bin, "ffsi"), "run", r["case"], "--out", r["dir"]]
            f = open(log, "w")
            active.append((r, subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT, env=env),
                           f, time.time(), log))
        time.sleep(1)
        for job in list(active):
            r, p, f, started, log = job
            if p.poll() is None:
                continue
            active.remove(job)
            f.close()
            res = dict(name=r["name"], scheme=r["scheme"], case=os.path.relpath(r["case"], out),
                       wall_s=round(time.time() - started, 1), **{"lambda": r["lambda"]})
            res.update(result(r["dir"], log, p.returncode, a.end_time))
            results.append(res)
            print("%-22s %-9s t=%-8.4g its=%s %s" % (
                r["name"], "completed" if res["completed"] else "STOPPED", res["t_reached"],
                "%.2f/%s" % (res["iterations_mean"], res["iterations_max"])
                if res["iterations_mean"] else "-", res["reason"][:80]), flush=True)
    results.sort(key=lambda r: (list(SCHEMES).index(r["scheme"]), -r["lambda"]))
    # map.md and results.csv are committed: this machine's directories are named as the command
    # line names them when that is relative, else OUT and BIN (portable.py).
    here = [(os.path.abspath(d), d if not os.path.isabs(d) else name)
            for d, name in ((a.out, "OUT"), (a.bin, "BIN"))]
    for r in results:
        r["reason"] = portable.text(r["reason"], here)
    meta = dict(resolution=a.resolution, end_time=a.end_time, cfl=a.cfl, jobs=a.jobs,
                threads=a.threads, host=socket.gethostname(), cpus=os.cpu_count(),
                wall_s=round(time.time() - t0, 1), command=portable.command(sys.argv))
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump(dict(meta=meta, runs=results), f, indent=1, default=float)
    cols = ["scheme", "lambda", "completed", "t_reached", "steps", "iterations_mean",
            "iterations_max", "wall_per_step_s", "frequency", "amplitude", "cd_mean", "reason"]
    with open(os.path.join(out, "results.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in results:
            w.writerow(["" if r.get(c) is None else r.get(c) for c in cols])
    base_wall = {r["lambda"]: r["wall_per_step_s"] for r in results
                 if r["scheme"] == "explicit" and r["wall_per_step_s"]}

    def fmt(v, f="%.3g"):
        return "–" if v is None else f % v
    with open(os.path.join(out, "map.md"), "w") as f:
        f.write("| λ | scheme | reached t U0/L = %g | stopped at | correctors/step mean (max) "
                "| wall/step vs explicit | f L/U0 | p2p/L | Cd | why it stopped |\n" % a.end_time)
        f.write("|---|---|---|---|---|---|---|---|---|---|\n")
        for r in sorted(results, key=lambda r: (-r["lambda"], list(SCHEMES).index(r["scheme"]))):
            rel = (r["wall_per_step_s"] / base_wall[r["lambda"]]
                   if r["wall_per_step_s"] and r["lambda"] in base_wall else None)
            f.write("| %g | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n" % (
                r["lambda"], r["scheme"], "yes" if r["completed"] else "**no**",
                "–" if r["completed"] else "t = %.3g (step %d)" % (r["t_reached"], r["steps"]),
                "%s (%s)" % (fmt(r["iterations_mean"], "%.2f"), fmt(r["iterations_max"], "%d")),
                fmt(rel, "%.2f"), fmt(r.get("frequency"), "%.4f"), fmt(r.get("amplitude"), "%.3f"),
                fmt(r.get("cd_mean"), "%.3f"), r["reason"][:120].replace("|", "/")))
    chart(results, lambdas, os.path.join(out, "map.png"))
    print("wrote %s/results.json, results.csv, map.md, map.png (%.0f s)" % (out, time.time() - t0))
    return 0


if __name__ == "__main__":
    sys.exit(main())
