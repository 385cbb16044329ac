#!/usr/bin/python3
"""Tables and figures of the filament studies from sweep.py's results.

  report.py RESULTS_DIR [--out docs/studies] [--label TEXT] [--window T0]

RESULTS_DIR holds STUDY/results.json (a local sweep's --out) or STUDY/pack/results.json (the GPU
batch's STUDY.tgz unpacked there: `for f in OUT/*.tgz; do tar xzf $f -C RESULTS_DIR; done`). Writes into --out, per study present:
  stability.md + stability.png        outcome of each variant, how it failed, when
  speed_accuracy.csv + .png + .md     wall s per simulated L/U0 against the frequency and
                                      amplitude errors (vs the finest run and the literature)
  force_model.md                      f, amplitude, Cd, interface momentum balance, cost
  cost.md                             per-phase share of the coupled step; component prices
--label is printed on every figure and table (e.g. "CPU smoke test, L/dx = 12"): results of a
smoke test must say so. Needs /usr/bin/python3 with matplotlib.
"""
import argparse
import csv
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "plots"))
sys.path.insert(0, os.path.join(HERE, "..", "analysis"))
sys.path.insert(0, HERE)
import portable  # noqa: E402

COLORS = dict(survived="tab:green", blew_up="tab:red", timeout="tab:gray", error="black",
              not_run="white")


def load(results_dir, study):
    # A sweep's own --out (STUDY/results.json) or an unpacked GPU tarball (STUDY/pack/...).
    p = os.path.join(results_dir, study, "results.json")
    if not os.path.exists(p):
        p = os.path.join(results_dir, study, "pack", "results.json")
    if not os.path.exists(p):
        return None
    with open(p) as f:
        data = json.load(f)
    fill_from_pack(data, os.path.join(results_dir, study))
    without_machine_paths(data)
    return data


def without_machine_paths(data):
    """The reports are committed: the paths of the machine the study ran on (in the command line
    and in run messages, also of results written before sweep.py removed them) become OUT, BIN
    or repository-relative paths (portable.py)."""
    command = data["meta"].get("command", "")
    dirs = portable.dirs_of(command)
    data["meta"]["command"] = portable.command(command)
    for r in data["runs"]:
        for key in ("message", "metrics_missing", "command"):
            if isinstance(r.get(key), str):
                r[key] = portable.text(r[key], dirs)


def fill_from_pack(data, study_dir):
    """What the GPU machine could not compute (no numpy there): periodic metrics and the noise
    ratio from the packed (decimated, <= 4000 rows) series; marked with `from_pack`."""
    sys.path.insert(0, HERE)
    import classify
    import sweep
    for r in data["runs"]:
        series = os.path.join(study_dir, "pack", r["name"], "fluid", "filament_series.csv")
        if not os.path.exists(series) or r.get("steps", 0) <= 4:
            continue
        s = classify.read_csv(series)
        if s is None:
            continue
        filled = []
        if r.get("frequency") is None and "metrics_missing" in r:
            m = sweep.periodic(s, data["meta"]["end_time"])
            r.update(m)
            filled.append("metrics")
        if r.get("noise_ratio") is None:
            r["noise_ratio"] = classify.noise_ratio(
                s["t_star"], s["cl"], t_skip=min(classify.T_SKIP, 0.25 * r["t_reached"]))
            th = data["meta"]["thresholds"]["noise_ratio"]
            if r["noise_ratio"] is not None and r["noise_ratio"] > th and \
                    "pressure_noise" not in r["flags"]:
                r["flags"].append("pressure_noise")
                classify.set_status(r)
            filled.append("noise")
        if r.get("noise_rms_cl") is None:
            r["noise_rms_cl"] = classify.noise_rms(
                s["t_star"], s["cl"], t_skip=min(classify.T_SKIP, 0.25 * r["t_reached"]))
        if filled:
            r["from_pack"] = filled


def fmt(v, spec="%.3g"):
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "–"
    return spec % v if isinstance(v, (int, float)) else str(v)


def header(meta, label):
    res = ("per variant" if meta["study"] == "speed_accuracy" else "%g" % meta["resolution"])
    return ("%s. Study `%s`: L/Δ = %s, end tU0/L = %g, backend %s, %d run(s) at once, %d OpenMP "
            "threads each, host %s%s, started %s; command `%s`." % (
                label, meta["study"], res, meta["end_time"], meta["backend"],
                meta["jobs"], meta["threads"], meta["host"],
                (" (" + meta["gpu"] + ")") if meta.get("gpu") else "", meta["started"],
                meta["command"]))


def change(r):
    v = r["variant"]
    if not v["field"]:
        return "(base)"
    s = "%s = %s" % (v["field"].split(".")[-1], v["value"])
    return s if len(s) < 40 else s[:37] + "..."


def stability(data, out, label):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    meta, runs = data["meta"], data["runs"]
    th = meta["thresholds"]
    lines = ["# Stability study", "", header(meta, label), "",
             "Flags: wall_penetration when the guard hits per step per L/Δ exceed %g × the base run's; pressure_noise when "
             "the Cl RMS above %g U0/L exceeds %g × the RMS below it (t ≥ %g). "
             "docs/studies.md gives the reasons." % (th["penetration_factor"], th["noise_f_cut"],
                                                     th["noise_ratio"], th["noise_t_skip"]), "",
             "| variant | change | status | tU0/L reached | failure (step, t) | solver message | "
             "guard hits/step/(L/Δ) (× base) | Cl noise ratio (RMS above cut) | flapping: f, p2p/L | "
             "wall s per L/U0 |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        b = r.get("blowup")
        # Flapping or stretched straight (the K_B and lambda rows): the free end's periodic
        # state over the last 40 % of the run, or why there is none.
        flap = ("%.3g, %.3g" % (r["frequency"], r["amplitude"]) if r.get("frequency") is not None
                else ("none (%s)" % r["metrics_missing"].split(" in [")[0][:40]
                      if r.get("metrics_missing") else "–"))
        lines.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["name"], change(r), r["status"], fmt(r.get("t_reached")),
            "%d, %.4g" % (b["step"], b["time"]) if b else "–",
            (r.get("message") or "").replace("|", "/")[:120] or "–",
            fmt(r.get("guard_rate")) + (" (×%.2g)" % r["guard_rate_rel"]
                                         if r.get("guard_rate_rel") is not None else ""),
            fmt(r.get("noise_ratio")) + (" (%.2g)" % r["noise_rms_cl"]
                                          if r.get("noise_rms_cl") is not None else ""),
            flap, fmt(r.get("wall_per_tU"))))
    with open(os.path.join(out, "stability.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    fig, ax = plt.subplots(figsize=(8, 0.35 * len(runs) + 1.5))
    names = [r["name"] for r in runs][::-1]
    for i, r in enumerate(runs[::-1]):
        frac = min(1.0, (r.get("t_reached") or 0) / meta["end_time"])
        ax.barh(i, frac * meta["end_time"], color=COLORS.get(r["outcome"], "tab:blue"),
                edgecolor="black", hatch="//" if r.get("flags") else None)
        txt = r["status"].replace("wall_penetration", "penetration").replace("pressure_noise",
                                                                             "noise")
        ax.text(meta["end_time"] * 1.01, i, txt, va="center", fontsize=7)
    ax.set_yticks(range(len(names)))
    ax.set_yticklabels(names, fontsize=8)
    ax.set_xlim(0, meta["end_time"] * 1.6)
    ax.axvline(meta["end_time"], color="k", lw=0.8, ls="--")
    ax.set_xlabel("tU0/L reached (end %g); hatched = flagged" % meta["end_time"])
    ax.set_title("%s\nstability, L/Δ = %g, %s" % (label, meta["resolution"], meta["backend"]),
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "stability.png"), dpi=110)
    plt.close(fig)


def literature():
    """Our convention applied to the digitized published curves (filament_plots.py)."""
    from filament_plots import reference_metrics
    ref = reference_metrics(20.0)[0]
    return ref


def speed_accuracy(data, out, label):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    meta, runs = data["meta"], data["runs"]
    ref = literature()
    rows = []
    for r in runs:
        res = float(r["variant"]["value"])
        rows.append(dict(resolution=res, status=r["status"], wall_per_tU=r.get("wall_per_tU"),
                         frequency=r.get("frequency"), amplitude=r.get("amplitude"),
                         cd_mean=r.get("cd_mean"), t_reached=r.get("t_reached"),
                         note=r.get("metrics_missing") or r.get("message") or ""))
    good = [x for x in rows if x["frequency"] is not None and x["wall_per_tU"] is not None]
    finest = max(good, key=lambda x: x["resolution"]) if good else None
    for x in rows:
        for k in ("frequency", "amplitude"):
            v = x[k]
            x[k + "_err_lit"] = abs(v / ref[k] - 1) if v is not None else None
            x[k + "_err_finest"] = (abs(v / finest[k] - 1) if v is not None and finest
                                    and x is not finest else None)
    cols = ["resolution", "status", "t_reached", "wall_per_tU", "frequency", "amplitude",
            "cd_mean", "frequency_err_finest", "amplitude_err_finest", "frequency_err_lit",
            "amplitude_err_lit", "note"]
    with open(os.path.join(out, "speed_accuracy.csv"), "w", newline="") as f:
        f.write("# %s\n# literature (our convention on the digitized curves): f = %.4f, "
                "peak-to-peak = %.4f L; finest run L/dx = %s\n" % (
                    header(meta, label), ref["frequency"], ref["amplitude"],
                    fmt(finest["resolution"]) if finest else "none"))
        w = csv.writer(f)
        w.writerow(cols)
        for x in rows:
            w.writerow(["" if x[c] is None else x[c] for c in cols])
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    marks = dict(frequency="o", amplitude="s")
    for k in ("frequency", "amplitude"):
        for against, style in (("lit", "-"), ("finest", "--")):
            pts = [(x["wall_per_tU"], x[k + "_err_" + against], x["resolution"]) for x in rows
                   if x["wall_per_tU"] and x[k + "_err_" + against]]
            if not pts:
                continue
            pts.sort()
            ax.plot([p[0] for p in pts], [p[1] for p in pts], style, marker=marks[k],
                    label="%s vs %s" % (k, "literature" if against == "lit" else "finest run"))
            for p in pts:
                ax.annotate("%g" % p[2], (p[0], p[1]), fontsize=7, xytext=(3, 3),
                            textcoords="offset points")
    if not ax.lines:
        ax.text(0.5, 0.5, "no run reached a periodic state:\nno errors to plot (see the CSV)",
                ha="center", va="center", transform=ax.transAxes)
    else:
        ax.set_xscale("log")
        ax.set_yscale("log")
    ax.set_xlabel("wall seconds per simulated L/U0 (coupled step, %s)" % meta["backend"])
    ax.set_ylabel("relative error")
    ax.set_title("%s\nspeed vs accuracy (labels: L/Δ)" % label, fontsize=9)
    if ax.lines:
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "speed_accuracy.png"), dpi=110)
    plt.close(fig)


def force_model(data, out, label):
    meta, runs = data["meta"], data["runs"]
    ref = literature()
    lines = ["# Force model and turbulence closure", "", header(meta, label), "",
             "Literature (our convention on the digitized curves): f = %.3f, peak-to-peak = %.3f L, "
             "mean Cd = %.3f. Cd (pair) is the pairwise reaction of the fluid's wall terms, "
             "Cd (shell) what the shell received; mismatch = |impulse received − impulse of the "
             "reaction| / ∫|reaction| dt per axis over the whole run." % (
                 ref["frequency"], ref["amplitude"], ref["cd_mean"]), "",
             "| variant | change | status | f L/U0 | p2p / L | mean Cd | Cd (pair) | Cd (shell) | "
             "mismatch x | mismatch y | wall s per L/U0 |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        m = r.get("momentum") or {}
        lines.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["name"], change(r), r["status"] + ("" if r["outcome"] == "survived" else
                                                  ": " + (r.get("message") or "")[:80]),
            fmt(r.get("frequency")), fmt(r.get("amplitude")), fmt(r.get("cd_mean")),
            fmt(m.get("cd_pair_mean")), fmt(m.get("cd_shell_mean")), fmt(m.get("mismatch_x")),
            fmt(m.get("mismatch_y")), fmt(r.get("wall_per_tU"))))
    with open(os.path.join(out, "force_model.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


def cost(data, out, label):
    meta, runs = data["meta"], data["runs"]
    phases = ("sort", "prepass", "rates", "update", "loads")
    lines = ["# Cost share per coupled step", "", header(meta, label), "",
             "Shares of the total coupled-step wall time (coupling_steps.csv, all steps); the "
             "fluid phases are the solver's own timers (fluid/diagnostics.csv, device-synchronised); "
             "'rest' = shell step + exchange through the coupler + the fluid's host work (loads "
             "packing, series).", "",
             "| variant | status | steps | step median (ms) | " + " | ".join(phases) + " | rest |",
             "|---|---|---|---|" + "---|" * (len(phases) + 1)]
    base = None
    for r in runs:
        ph = r.get("fluid_phase_s") or {}
        tot = r.get("wall_total_s")
        if r["name"] == "base":
            base = r
        if not tot or not ph:
            lines.append("| %s | %s | – | – |" % (r["name"], r["status"]))
            continue
        sh = [ph.get(p, 0) / tot for p in phases]
        lines.append("| %s | %s | %s | %s | %s | %.1f %% |" % (
            r["name"], r["status"], r.get("steps"), fmt(1e3 * r["step_wall_median_s"]),
            " | ".join("%.1f %%" % (100 * v) for v in sh), 100 * (1 - sum(sh))))
    if base and base.get("step_wall_median_s"):
        lines += ["", "Price of a component = base step time − step time without it "
                      "(median over steps; negative = the variant is slower):", ""]
        for r in runs:
            if r is base or not r.get("step_wall_median_s"):
                continue
            d = base["step_wall_median_s"] - r["step_wall_median_s"]
            lines.append("- %s (%s): %+.3g ms per step (%+.1f %% of the base step)" % (
                r["name"], change(r), 1e3 * d, 100 * d / base["step_wall_median_s"]))
    with open(os.path.join(out, "cost.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("results")
    ap.add_argument("--out", default=os.path.join(HERE, "..", "..", "docs", "studies"))
    ap.add_argument("--label", required=True, help="e.g. 'GPU (H100), 2026-12-12'")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    done = []
    for name, fn in (("stability", stability), ("speed_accuracy", speed_accuracy),
                     ("force_model", force_model), ("cost", cost)):
        d = load(a.results, name)
        if d is None:
            continue
        fn(d, a.out, a.label)
        done.append(name)
    print("report: %s -> %s" % (", ".join(done) or "no results found", a.out))
    return 0 if done else 1


if __name__ == "__main__":
    sys.exit(main())
