"""Periodic-signal metrics used by the filament case and its plots.

Conventions (stated once, used everywhere):
- frequency: 1 / mean crest-to-crest period of the signal inside the window, in the signal's
  time unit (the filament writes t U0 / L, so this is the Strouhal-like f L / U0);
- amplitude: peak-to-peak, mean over the complete cycles in the window (crest minus the
  following trough, averaged);
- mean: average over an integer number of periods ending at the window's end (so a partial
  cycle does not bias it);
- amplitude_sem, period_sem: the standard error of those means over the window's cycles
  (sample standard deviation / sqrt(count); 0 with one cycle): how well the window pins the
  mean down when the cycles differ from one another (an irregular flapping).
Crests and troughs are located by parabolic interpolation of the three samples around each
discrete extremum, so coarse sampling does not clip them.
"""
import numpy as np


def _extrema(t, y, kind):
    s = y if kind == "max" else -y
    idx = [i for i in range(1, len(s) - 1) if s[i] >= s[i - 1] and s[i] > s[i + 1]]
    out = []
    for i in idx:
        t0, t1, t2 = t[i - 1], t[i], t[i + 1]
        y0, y1, y2 = s[i - 1], s[i], s[i + 1]
        denom = (t0 - t1) * (t0 - t2) * (t1 - t2)
        if denom == 0:
            out.append((t1, y[i]))
            continue
        a = (t2 * (y1 - y0) + t1 * (y0 - y2) + t0 * (y2 - y1)) / denom
        b = (t2 * t2 * (y0 - y1) + t1 * t1 * (y2 - y0) + t0 * t0 * (y1 - y2)) / denom
        if a >= 0:
            out.append((t1, y[i]))
            continue
        tv = -b / (2 * a)
        c = y0 - a * t0 * t0 - b * t0
        yv = a * tv * tv + b * tv + c
        out.append((tv, yv if kind == "max" else -yv))
    return out


def periodic_metrics(t, y, t_start, t_end=None):
    """Returns dict(frequency, period, amplitude, mean, crests, troughs, window) for the part
    of the signal with t_start <= t <= t_end. Raises ValueError when fewer than two crests
    are found (no periodic state in the window)."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    if t_end is None:
        t_end = t[-1]
    m = (t >= t_start) & (t <= t_end)
    t, y = t[m], y[m]
    if len(t) < 5:
        raise ValueError("window [%g, %g] holds %d samples" % (t_start, t_end, len(t)))
    mid = 0.5 * (y.max() + y.min())
    half = 0.5 * (y.max() - y.min())
    # Crests above the mid-line and troughs below it, by at least a quarter of the half range.
    crests = [(tc, yc) for tc, yc in _extrema(t, y, "max") if yc > mid + 0.25 * half]
    troughs = [(tc, yc) for tc, yc in _extrema(t, y, "min") if yc < mid - 0.25 * half]
    # Merge crests closer than a quarter of the median spacing (ripple on one crest).
    def merge(ext, better):
        if len(ext) < 3:
            return ext
        gaps = np.diff([e[0] for e in ext])
        tol = 0.25 * np.median(gaps)
        out = [ext[0]]
        for e in ext[1:]:
            if e[0] - out[-1][0] < tol:
                out[-1] = better(out[-1], e)
            else:
                out.append(e)
        return out
    crests = merge(crests, lambda a, b: a if a[1] >= b[1] else b)
    troughs = merge(troughs, lambda a, b: a if a[1] <= b[1] else b)
    if len(crests) < 2:
        raise ValueError("fewer than two crests in [%g, %g]: no periodic state" % (t_start, t_end))
    periods = np.diff([c[0] for c in crests])
    period = float(np.mean(periods))
    p2p = []
    for tc, yc in crests:
        nxt = [tr for tr in troughs if tr[0] > tc]
        if nxt and nxt[0][0] - tc < period:
            p2p.append(yc - nxt[0][1])
    if not p2p:
        raise ValueError("no crest followed by a trough in the window")
    n_periods = int((t[-1] - t[0]) / period)
    if n_periods >= 1:
        mm = t >= t[-1] - n_periods * period
        mean = float(np.trapz(y[mm], t[mm]) / (t[mm][-1] - t[mm][0]))
    else:
        mean = float(np.mean(y))
    def sem(v):
        return float(np.std(v, ddof=1) / np.sqrt(len(v))) if len(v) > 1 else 0.0
    return dict(frequency=1.0 / period, period=period, amplitude=float(np.mean(p2p)),
                amplitude_sem=sem(p2p), period_sem=sem(periods), cycles=len(p2p),
                mean=mean, crests=crests, troughs=troughs, window=(float(t[0]), float(t[-1])))


def mean_over_periods(t, y, period, t_end=None):
    """Mean of y over the largest integer number of `period`s ending at t_end."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    if t_end is None:
        t_end = t[-1]
    n = int((t_end - t[0]) / period)
    if n < 1:
        raise ValueError("signal shorter than one period")
    m = (t >= t_end - n * period) & (t <= t_end)
    return float(np.trapz(y[m], t[m]) / (t[m][-1] - t[m][0])), (t_end - n * period, t_end)


def load_columns(path):
    """Reads a whitespace or comma separated file with '#' comments (or a CSV header)."""
    rows = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            parts = line.replace(",", " ").split()
            try:
                rows.append([float(p) for p in parts])
            except ValueError:
                continue  # header line
    return np.array(rows)
