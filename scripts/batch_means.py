#!/usr/bin/env python3
"""Slow components of a run's per-frame series, by batch means.

    shearperc-analyze RUN... --out DIR --per-frame --no-fit --no-critical [--discard-strain 2]
    scripts/batch_means.py DIR/per_frame.csv [BLOCKS...]   # markdown on stdout

For every run of per_frame.csv, two per-frame series:

- the first spanning force (the frame's own critical threshold; what P_s is built from
  and what the bootstrap's block length is chosen from), and
- chi averaged over the thresholds whose P_s (over the run) lies in [0.1, 0.9], the
  band the collapses score: chi_sum / N per threshold, then the mean over the band.

For each, Sokal's windowed tau_int (window W >= 6 tau_int, as
src/reduce/scaling/autocorrelation.rs) and, for every block length B (default 5, 10,
25, 50, 100, 200 frames), the batch-means estimate tau_B = B var(block means) / (2 var).
For a series with one correlation time both agree once B >> tau; a tau_B still growing
at blocks of 100-200 frames is a slow component that blocks of 4 tau_int do not hold
(docs/scaling.md, "gamma/nu against the realizations"). With ~900 frames a run has only
4-9 blocks of 100-200 frames, so single values scatter by ~50%: compare many runs.
"""
import csv
import statistics
import sys


def tau_int(x):
    """Sokal's windowed integrated autocorrelation time (frames; 1/2 for white noise)."""
    m = statistics.fmean(x)
    d = [v - m for v in x]
    c0 = sum(v * v for v in d)
    if c0 <= 0.0:
        return 0.5
    tau = 0.5
    for w in range(1, len(d) // 2):
        tau += sum(a * b for a, b in zip(d[:-w], d[w:])) / c0
        if w >= 6.0 * tau:
            break
    return max(tau, 0.5)


def batch_tau(x, block):
    """B var(block means) / (2 var(x)); NaN with fewer than two blocks."""
    nb = len(x) // block
    var = statistics.pvariance(x)
    if nb < 2 or var <= 0.0:
        return float("nan")
    means = [statistics.fmean(x[i * block:(i + 1) * block]) for i in range(nb)]
    return block * statistics.variance(means) / (2.0 * var)


def main(argv):
    if not argv:
        sys.exit(__doc__)
    blocks = [int(b) for b in argv[1:]] or [5, 10, 25, 50, 100, 200]
    runs = {}
    with open(argv[0]) as f:
        for r in csv.DictReader(f):
            run = runs.setdefault(r["run"], {"n": int(r["n_particles"]), "frames": {}})
            frame = run["frames"].setdefault(int(r["timestep"]), {"first": float(r["first_spanning_force"])})
            frame[float(r["f_t"])] = (float(r["chi_sum"]), int(r["wrap_x"]) or int(r["wrap_y"]))
    print("| run | N | frames | series | tau_int | " + " | ".join(f"tau_B, B = {b}" for b in blocks) + " |")
    print("|---|---|---|---|---|" + "---|" * len(blocks))
    for name, run in sorted(runs.items(), key=lambda kv: (kv[1]["n"], kv[0])):
        steps = sorted(run["frames"])
        thresholds = sorted(k for k in run["frames"][steps[0]] if k != "first")
        p_s = {t: statistics.fmean(run["frames"][s][t][1] for s in steps) for t in thresholds}
        band = [t for t in thresholds if 0.1 <= p_s[t] <= 0.9]
        series = {"first spanning force": [run["frames"][s]["first"] for s in steps]}
        if band:
            series["chi over the P_s band"] = [
                statistics.fmean(run["frames"][s][t][0] for t in band) / run["n"] for s in steps]
        for label, x in series.items():
            cells = " | ".join(f"{batch_tau(x, b):.2f}" for b in blocks)
            print(f"| {name} | {run['n']} | {len(steps)} | {label} | {tau_int(x):.2f} | {cells} |")


if __name__ == "__main__":
    main(sys.argv[1:])
