#!/usr/bin/env python3
"""The report of scripts/slow_cost_study.sh (issue 26 A, items 1-2): per branch (N, dt),
from the LAMMPS log, the pairs dump and the analyzer's per_frame.csv:

- cost: the sampling stage's loop time x CPU use (CPU-seconds) per unit strain and per
  frame, atom-steps per CPU-second;
- observables per frame: the first spanning force f*, the mean contact force <f> (f > 0),
  f*/<f>, Z = 2 (contacts with f > 0) / N, the rattler fraction (particles with no
  contact), quantiles of P(f/<f>) (0.1, 0.5, 0.9, 0.99), and the transition width
  sd(f*)/mean(f*);
- each mean with its error sd * sqrt(2 tau_int / n) (tau_int with Sokal's window, c = 6,
  as src/reduce/scaling/autocorrelation.rs), and the difference from the reference dt in
  units of the combined error;
- frame spacing: every k-th frame (k = 1, 2, 4, 8; spacing k/(4 Ly)) of the reference
  dt: tau_int of f* and <f> in frames, independent frames per unit strain, and per
  CPU-hour with the measured cost of LAMMPS and of the analysis per frame.

Standard library only. Usage: slow_cost_study.py OUT
"""
import csv
import gzip
import json
import math
import os
import re
import sys

SOKAL_C = 6.0


def tau_int_window(series):
    """tau_int pooled over `series` (several runs of one setting, each about its own
    mean): Sokal's self-consistent window (c = SOKAL_C), and the window W where it
    stopped. (0.5, 0) when a series has fewer than two values or none varies."""
    if not series or min(len(x) for x in series) < 2:
        return 0.5, 0
    ds = []
    for x in series:
        m = sum(x) / len(x)
        ds.append([v - m for v in x])
    c0 = sum(v * v for d in ds for v in d)
    if c0 <= 0:
        return 0.5, 0
    tau, w = 0.5, 0
    for w in range(1, min(len(d) for d in ds) // 2 + 1):
        tau += sum(d[i] * d[i + w] for d in ds for i in range(len(d) - w)) / c0
        if w >= SOKAL_C * tau:
            break
    return max(tau, 0.5), w


def tau_int(x):
    return tau_int_window([x])[0]


def mean_err(x):
    n = len(x)
    m = sum(x) / n
    sd = math.sqrt(sum((v - m) ** 2 for v in x) / (n - 1)) if n > 1 else float("nan")
    t = tau_int(x)
    return m, sd * math.sqrt(2 * t / n), t, sd


def quantile(sorted_x, q):
    if not sorted_x:
        return float("nan")
    pos = q * (len(sorted_x) - 1)
    lo = int(math.floor(pos))
    hi = min(lo + 1, len(sorted_x) - 1)
    return sorted_x[lo] + (pos - lo) * (sorted_x[hi] - sorted_x[lo])


def width_err(fs, blocks=10):
    """sd/mean of f* with a jackknife over `blocks` consecutive blocks."""
    def w(x):
        m = sum(x) / len(x)
        return math.sqrt(sum((v - m) ** 2 for v in x) / (len(x) - 1)) / m
    n = len(fs)
    b = n // blocks
    if b < 2:
        return w(fs), float("nan")
    full = w(fs)
    jk = []
    for k in range(blocks):
        rest = fs[: k * b] + fs[(k + 1) * b:]
        jk.append(w(rest))
    mj = sum(jk) / blocks
    return full, math.sqrt((blocks - 1) / blocks * sum((v - mj) ** 2 for v in jk))


def log_cost(path):
    """(sampling-stage CPU-seconds, steps, atoms): the loops after the restart were
    all sampling (a branch resumes at its first frame)."""
    text = open(path).read()
    loops = re.findall(
        r"Loop time of ([0-9.e+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms.*?([0-9.]+)% CPU use",
        text,
        re.S,
    )
    cpu, steps, atoms = 0.0, 0, 0
    for t, procs, s, a, use in loops:
        cpu += float(t) * int(procs) * float(use) / 100.0
        steps += int(s)
        atoms = int(a)
    output = re.findall(r"Output\s*\|[^|]*\|[^|]*\|[^|]*\|[^|]*\|\s*([0-9.]+)", text)
    out_pct = sum(float(o) for o in output) / len(output) if output else float("nan")
    return cpu, steps, atoms, out_pct


def frames_of(pairs_path, force_col_name, n):
    """Per frame: <f>, Z, rattler fraction, quantiles of f/<f>."""
    rows = []
    opener = gzip.open if pairs_path.endswith(".gz") else open
    with opener(pairs_path, "rt") as f:
        state, k, i1, i2, width, forces, touched = None, None, None, None, None, [], set()
        def finish():
            if forces:
                m = sum(forces) / len(forces)
                s = sorted(v / m for v in forces)
                rows.append({
                    "mean_force": m,
                    "Z": 2 * len(forces) / n,
                    "rattlers": 1 - len(touched) / n,
                    "q10": quantile(s, 0.1),
                    "q50": quantile(s, 0.5),
                    "q90": quantile(s, 0.9),
                    "q99": quantile(s, 0.99),
                })
        for line in f:
            if line.startswith("ITEM: TIMESTEP"):
                finish()
                forces, touched, k = [], set(), None
            elif line.startswith("ITEM: ENTRIES"):
                cols = line.split()[2:]
                k, width = cols.index(force_col_name), len(cols)
                i1, i2 = 0, 1
            elif k is not None:
                v = line.split()
                if len(v) == width:
                    fv = float(v[k])
                    if fv > 0:
                        forces.append(fv)
                        touched.add(v[i1])
                        touched.add(v[i2])
        finish()
    return rows


def first_spanning(per_frame_csv):
    with open(per_frame_csv) as f:
        return [float(r["first_spanning_force"]) for r in csv.DictReader(f)]


def analysis_seconds(summary_path):
    """Wall seconds of the analyzer (summary.json `seconds`), NaN if unknown."""
    try:
        return float(json.load(open(summary_path))["seconds"])
    except (OSError, KeyError, ValueError, TypeError):
        return float("nan")


def main():
    out = sys.argv[1]
    branches = []
    for n_dir in sorted(os.listdir(out)):
        if not n_dir.startswith("N"):
            continue
        for b in sorted(os.listdir(os.path.join(out, n_dir))):
            d = os.path.join(out, n_dir, b)
            if not b.startswith("dt") or not os.path.exists(os.path.join(d, "DONE")):
                continue
            pf = os.path.join(d, "analysis", "per_frame.csv")
            if not os.path.exists(pf):
                continue
            run = json.load(open(os.path.join(d, "run.json")))
            n = run["n_particles"]
            cpu, steps, atoms, out_pct = log_cost(os.path.join(d, "log.lammps"))
            frames = frames_of(os.path.join(d, run["files"]["pairs"]), run["columns"]["pairs"]["force"], n)
            fs = first_spanning(pf)
            if len(fs) != len(frames):
                sys.exit(f"{d}: {len(fs)} first spanning forces against {len(frames)} pair frames")
            for r, f in zip(frames, fs):
                r["f_star"] = f
                r["f_star_over_mean"] = f / r["mean_force"]
            strain = steps * run["rate"] * run["dt"]
            branches.append({
                "dir": d, "n": n, "dt": run["dt"], "rate": run["rate"], "frames": frames,
                "cpu": cpu, "steps": steps, "strain": strain, "out_pct": out_pct,
                "spacing": run["plan"]["strain_between"],
                "analysis_s": analysis_seconds(os.path.join(d, "analysis", "summary.json")),
            })
    if not branches:
        sys.exit("slow_cost_study: no finished, analyzed branch under " + out)

    keys = ["f_star", "mean_force", "f_star_over_mean", "Z", "rattlers", "q10", "q50", "q90", "q99"]
    print("# Slow-rate cost study (issue 26 A): timestep and frame spacing\n")
    print(f"Generated by `scripts/slow_cost_study.sh {out}` from real LAMMPS runs; every branch of one N starts")
    print("from the same steady state (strain 1 at dt = 0.05), frames 1/(4 Ly) apart. Errors: sd sqrt(2 tau_int / n).\n")
    print("## Cost of the sampling stage\n")
    print("| N | dt | frames | strain sampled | CPU-s | CPU-s per unit strain | atom-steps per CPU-s | output % |")
    print("|---|---|---|---|---|---|---|---|")
    for b in branches:
        print(f"| {b['n']} | {b['dt']:g} | {len(b['frames'])} | {b['strain']:.3f} | {b['cpu']:.0f} | "
              f"{b['cpu'] / b['strain']:.0f} | {b['n'] * b['steps'] / b['cpu']:.3g} | {b['out_pct']:.2f} |")

    print("\n## Observables against dt\n")
    print("Each cell: mean (error) [difference from the N's reference dt in combined errors]; the width is")
    print("sd(f*)/mean(f*) with a 10-block jackknife error.\n")
    print("| N | dt | " + " | ".join(keys) + " | width |")
    print("|---|---|" + "---|" * (len(keys) + 1))
    for n in sorted({b["n"] for b in branches}):
        group = sorted([b for b in branches if b["n"] == n], key=lambda b: b["dt"])
        ref = group[0]
        stats = {id(b): {k: mean_err([r[k] for r in b["frames"]]) for k in keys} for b in group}
        for b in group:
            cells = []
            for k in keys:
                m, e, _, _ = stats[id(b)][k]
                if b is ref:
                    cells.append(f"{m:.5g} ({e:.2g})")
                else:
                    mr, er, _, _ = stats[id(ref)][k]
                    z = (m - mr) / math.hypot(e, er) if e > 0 or er > 0 else float("nan")
                    cells.append(f"{m:.5g} ({e:.2g}) [{z:+.1f}]")
            w, we = width_err([r["f_star"] for r in b["frames"]])
            wr, wer = width_err([r["f_star"] for r in ref["frames"]])
            wz = "" if b is ref else f" [{(w - wr) / math.hypot(we, wer):+.1f}]"
            print(f"| {n} | {b['dt']:g} | " + " | ".join(cells) + f" | {w:.4f} ({we:.2g}){wz} |")
        rel = []
        for b in group[1:]:
            worst = max(abs(stats[id(b)][k][0] - stats[id(ref)][k][0]) / abs(stats[id(ref)][k][0]) for k in ("f_star", "mean_force", "Z"))
            rel.append(f"dt {b['dt']:g}: largest relative shift of f*, <f>, Z {100 * worst:.2f}%")
        print(f"\nN = {n}, reference dt {ref['dt']:g}: " + "; ".join(rel) + ".\n")

    print("## Frame spacing (every k-th frame of each branch)\n")
    print("Independent frames n_eff = n / (2 tau_int of f*); per CPU-hour with the branch's LAMMPS cost (which")
    print("depends on the strain, not on the spacing) plus the analysis per frame, measured on the branch.\n")
    print("| N | dt | k | spacing (strain) | frames | tau_int f* | tau_int <f> | n_eff per unit strain | n_eff per CPU-hour |")
    print("|---|---|---|---|---|---|---|---|---|")
    for b in branches:
        per_frame_analysis = b["analysis_s"] / len(b["frames"]) if b["analysis_s"] == b["analysis_s"] else 0.0
        for k in (1, 2, 4, 8):
            sub = b["frames"][::k]
            if len(sub) < 20:
                continue
            t_f = tau_int([r["f_star"] for r in sub])
            t_m = tau_int([r["mean_force"] for r in sub])
            n_eff = len(sub) / (2 * t_f)
            hours = (b["cpu"] + per_frame_analysis * len(sub)) / 3600
            print(f"| {b['n']} | {b['dt']:g} | {k} | {k * b['spacing']:.4g} | {len(sub)} | {t_f:.2f} | {t_m:.2f} | "
                  f"{n_eff / b['strain']:.1f} | {n_eff / hours:.0f} |")


if __name__ == "__main__":
    main()
