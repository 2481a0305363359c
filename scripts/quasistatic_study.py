#!/usr/bin/env python3
"""The report of scripts/quasistatic_study.sh (issue 26 A4): the quasistatic (QS)
branches against the MD at rate 1e-5, dt 0.2, from the same steady state.

Per run: CPU-seconds (the whole lmp process, user + sys, from time.txt; and the sum of
LAMMPS' loop times x CPU use), minimisations and force evaluations per minimisation
(from every "Minimization stats" block), f* per frame (the analyzer's per_frame.csv at
one threshold), tau_int of f* in frames (Sokal, c = 6, as slow_cost_study.py),
independent frames n / (2 tau_int) per CPU-hour, and the observables of
slow_cost_study.py (f*, <f>, f*/<f>, Z, rattlers, P(f/<f>) quantiles, the width
sd(f*)/mean(f*)) with errors and their difference from MD in combined errors.

QS_DISCARD (default 5): QS frames dropped at the start (the relaxation from the MD state
into the QS steady state; one in runs of fewer than 25 frames); their cost is reported
apart. Runs of fewer than 20 frames are cost only (no tau_int, no observables).

Standard library only. Usage: quasistatic_study.py OUT
"""
import json
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from slow_cost_study import (  # noqa: E402
    first_spanning, frames_of, mean_err, tau_int, tau_int_window, width_err)

MIN_FRAMES_TAU = 20  # fewer frames: cost only, no tau_int, no observables
KEYS = ["f_star", "mean_force", "f_star_over_mean", "Z", "rattlers", "q10", "q50", "q90", "q99"]


def process_cpu(path):
    try:
        u, s, _ = open(path).read().split()[:3]
        return float(u) + float(s)
    except (OSError, ValueError):
        return float("nan")


def log_blocks(path):
    """Every LAMMPS run or minimize of the log: its position, CPU-s (loop time x CPU use),
    steps, and for a minimisation its force evaluations and stopping criterion."""
    text = open(path).read()
    blocks = []
    # a setup-only run (`run 0 post no`) prints no CPU use line: taken as 100%
    for m in re.finditer(r"Loop time of ([0-9.e+-]+) on (\d+) procs for (\d+) steps with \d+ atoms\n"
                         r"(?:\n(?:Performance:[^\n]*\n)?([0-9.]+)% CPU use)?", text):
        use = float(m.group(4)) if m.group(4) else 100.0
        blocks.append({"pos": m.start(), "cpu": float(m.group(1)) * int(m.group(2)) * use / 100,
                       "steps": int(m.group(3)), "evals": None, "criterion": None})
    stats = [(m.start(), m.group(1), int(m.group(3)))
             for m in re.finditer(r"Stopping criterion = ([^\n]*)\n.*?Iterations, force evaluations = (\d+) (\d+)", text, re.S)]
    # a minimisation's stats follow its loop time line, before the next one
    j = 0
    for i, b in enumerate(blocks):
        end = blocks[i + 1]["pos"] if i + 1 < len(blocks) else len(text)
        while j < len(stats) and stats[j][0] < b["pos"]:
            j += 1
        if j < len(stats) and stats[j][0] < end:
            b["criterion"], b["evals"] = stats[j][1].strip(), stats[j][2]
            j += 1
    return blocks, [m.start() for m in re.finditer(r"^qs step \d+$", text, re.M)]


def qs_steps(blocks, marks):
    """One entry per affine step (the "qs step k" lines): its minimisations (the CG one and
    a FIRE polish, if any) summed."""
    steps = []
    for i, p in enumerate(marks):
        end = marks[i + 1] if i + 1 < len(marks) else float("inf")
        mins = [b for b in blocks if b["evals"] is not None and p < b["pos"] < end]
        if mins:
            steps.append({"cpu": sum(b["cpu"] for b in mins), "evals": sum(b["evals"] for b in mins),
                          "criterion": mins[0]["criterion"], "polished": len(mins) > 1,
                          "converged": mins[-1]["criterion"].startswith("force tolerance")})
    return steps


def tau_pooled(series):
    """tau_int of several runs of one setting (slow_cost_study.tau_int_window), its error
    tau sqrt(2 (2W + 1) / n), and n."""
    tau, w = tau_int_window(series)
    n = sum(len(x) for x in series)
    return tau, tau * math.sqrt(2 * (2 * w + 1) / n), n


def pct(xs, q):
    s = sorted(xs)
    return s[min(len(s) - 1, int(q * len(s)))]


def load(d, discard):
    run = json.load(open(os.path.join(d, "run.json")))
    n = run["n_particles"]
    frames = frames_of(os.path.join(d, run["files"]["pairs"]), run["columns"]["pairs"]["force"], n)
    fs = first_spanning(os.path.join(d, "analysis", "per_frame.csv"))
    if len(fs) != len(frames):
        sys.exit(f"{d}: {len(fs)} first spanning forces against {len(frames)} pair frames")
    for r, f in zip(frames, fs):
        r["f_star"] = f
        r["f_star_over_mean"] = f / r["mean_force"]
    blocks, marks = log_blocks(os.path.join(d, "log.lammps"))
    qs = run.get("quasistatic")
    res = {"dir": d, "n": n, "run": run, "qs": qs, "cpu_process": process_cpu(os.path.join(d, "time.txt")),
           "cpu_loops": sum(b["cpu"] for b in blocks), "blocks": blocks}
    if qs:
        # short runs (cost only) drop one frame
        discard = min(discard, max(1, len(frames) // 5))
        res["discard"] = discard
        mins = qs_steps(blocks, marks)
        sb = qs["steps_between"]
        # minimisation k (1-based) belongs to frame ceil(k / sb); frames 1..discard are the transient
        first = discard * sb
        res["mins_all"] = mins
        res["mins"] = mins[first:]
        res["frames"] = frames[discard:]
        res["transient_cpu"] = sum(b["cpu"] for b in mins[:first])
        res["first_min"] = mins[0] if mins else None
        # the frames' setup-only runs count with the steady part
        steady_loops = sum(b["cpu"] for b in mins[first:]) + sum(b["cpu"] for b in blocks if b["evals"] is None)
        # overhead outside the loops (change_box, setup, input parsing), shared pro rata
        overhead = res["cpu_process"] - res["cpu_loops"]
        res["cpu_steady"] = steady_loops + overhead * (len(mins) - first) / max(len(mins), 1)
        res["strain"] = len(res["frames"]) * sb * qs["dgamma"]
    else:
        # MD: the sampling loops (after the deck's `label sample`), loop time x CPU use
        text = open(os.path.join(d, "log.lammps")).read()
        start = text.find("\nlabel           sample")
        sampling = [b for b in blocks if b["pos"] > start]
        res["frames"] = frames
        res["cpu_steady"] = sum(b["cpu"] for b in sampling)
        steps = sum(b["steps"] for b in sampling)
        res["strain"] = steps * run["rate"] * run["dt"]
    return res


def main():
    out = sys.argv[1]
    discard = int(os.environ.get("QS_DISCARD", "5"))
    runs = []
    for name in ("sample", "sample2"):
        md_dir = os.path.join(out, "md", name)
        if os.path.exists(os.path.join(md_dir, "analysis", "per_frame.csv")):
            runs.append((f"MD 1e-5 dt 0.2 ({name})", load(md_dir, 0)))
    # faster MD (the md-fast stage): the rate trend, compared with the same MD reference
    for name in sorted(os.listdir(os.path.join(out, "md"))) if os.path.isdir(os.path.join(out, "md")) else []:
        d = os.path.join(out, "md", name)
        if name.startswith("rate") and os.path.exists(os.path.join(d, "analysis", "per_frame.csv")):
            r = load(d, 0)
            runs.append((f"MD {r['run']['rate']:g} dt {r['run']['dt']:g}", r))
    qs_root = os.path.join(out, "qs")
    for name in sorted(os.listdir(qs_root)) if os.path.isdir(qs_root) else []:
        d = os.path.join(qs_root, name)
        if os.path.exists(os.path.join(d, "analysis", "per_frame.csv")):
            runs.append((name, load(d, discard)))
    if not runs:
        sys.exit("quasistatic_study: nothing analyzed under " + out)

    print("# Quasistatic producer against MD at 1e-5 (issue 26 A4)\n")
    print(f"Generated by `scripts/quasistatic_study.sh {out}`; N = {runs[0][1]['n']}. QS runs start from the MD")
    print("steady state (strain 1 at rate 1e-5, dt 0.2), those named _end from the end of the first MD sample")
    print(f"(strain 2.9). QS: the first {discard} frames are dropped (one of short runs; the")
    print("relaxation from the MD state); their cost is in the transient column. CPU-s: QS the lmp process (user + sys),")
    print("steady part; MD the sampling loops (loop time x CPU use), as docs/slow-cost.md. Errors: sd sqrt(2 tau_int / n).\n")
    print("## Cost\n")
    print("| run | dgamma | ftol | style | frames | minimisations | force evals per min. (mean / median / p90 / max) | "
          "FIRE-polished / not converged | first min. evals | transient CPU-s | CPU-s | CPU-s per frame | tau_int f* | n_eff | "
          "n_eff per CPU-hour | CPU-s per independent frame |")
    print("|" + "---|" * 16)
    for name, r in runs:
        fs = [x["f_star"] for x in r["frames"]]
        t = tau_int(fs)
        n_eff = len(fs) / (2 * t)
        per_h = n_eff / (r["cpu_steady"] / 3600)
        if r["qs"]:
            ev = [b["evals"] for b in r["mins"]]
            pol = sum(1 for b in r["mins_all"] if b["polished"])
            bad = sum(1 for b in r["mins_all"] if not b["converged"])
            q = r["qs"]
            cols = [f"{q['dgamma']:g}", f"{q['ftol_max_component']:g}", q["min_style"], str(len(fs)), str(len(ev)),
                    f"{sum(ev) / len(ev):.0f} / {pct(ev, 0.5)} / {pct(ev, 0.9)} / {max(ev)}", f"{pol} / {bad}",
                    str(r["first_min"]["evals"]), f"{r['transient_cpu']:.0f}"]
        else:
            cols = ["-", "-", "MD", str(len(fs)), "-", "-", "-", "-", "-"]
        if len(fs) >= MIN_FRAMES_TAU:
            tail = f"{t:.2f} | {n_eff:.1f} | {per_h:.0f} | {3600 / per_h:.1f} |"
        else:
            tail = "- | - | - | - |"
        print(f"| {name} | " + " | ".join(cols) + f" | {r['cpu_steady']:.0f} | {r['cpu_steady'] / len(fs):.2f} | " + tail)

    # pooled by setting: MD (rate, dt), QS (dgamma, ftol, style); runs of >= MIN_FRAMES_TAU frames
    groups = {}
    for name, r in runs:
        if len(r["frames"]) < MIN_FRAMES_TAU:
            continue
        q = r["qs"]
        key = (f"QS dgamma {q['dgamma']:g} ftol {q['ftol_max_component']:g} {q['min_style']}" if q
               else f"MD rate {r['run']['rate']:g} dt {r['run']['dt']:g}")
        groups.setdefault(key, []).append((name, r))
    print("\n## Pooled by setting (tau_int from the runs' autocorrelations together)\n")
    print("| setting | runs | frames | CPU-s | CPU-s per frame | tau_int f* (error) | n_eff | n_eff per CPU-hour | "
          "CPU-s per independent frame |")
    print("|---|---|---|---|---|---|---|---|---|")
    for key, members in groups.items():
        t, te, nf = tau_pooled([[x["f_star"] for x in r["frames"]] for _, r in members])
        cpu = sum(r["cpu_steady"] for _, r in members)
        n_eff = nf / (2 * t)
        print(f"| {key} | {', '.join(nm for nm, _ in members)} | {nf} | {cpu:.0f} | {cpu / nf:.2f} | {t:.2f} ({te:.2f}) | "
              f"{n_eff:.1f} | {n_eff / (cpu / 3600):.0f} | {cpu / n_eff:.1f} |")

    # observables per setting: the runs' frames in sequence (each run about the same mean)
    print("\n## Observables per setting\n")
    print("Each cell: mean (error) [difference from MD at 1e-5, dt 0.2 in combined errors]; width sd(f*)/mean(f*),")
    print("10-block jackknife. The runs of one setting are concatenated.\n")
    print("| setting | frames | " + " | ".join(KEYS) + " | width |")
    print("|---|---|" + "---|" * (len(KEYS) + 1))
    cat = {key: [x for _, r in members for x in r["frames"]] for key, members in groups.items()}
    ref_key = next((k for k in cat if k.startswith("MD rate 1e-05")), None)
    ref = {k: mean_err([x[k] for x in cat[ref_key]]) for k in KEYS} if ref_key else None
    wr = width_err([x["f_star"] for x in cat[ref_key]]) if ref_key else None
    for key, frames in cat.items():
        cells = []
        for k in KEYS:
            m, e, _, _ = mean_err([x[k] for x in frames])
            if ref is None or key == ref_key:
                cells.append(f"{m:.5g} ({e:.2g})")
            else:
                z = (m - ref[k][0]) / math.hypot(e, ref[k][1])
                cells.append(f"{m:.5g} ({e:.2g}) [{z:+.1f}]")
        w, we = width_err([x["f_star"] for x in frames])
        wz = "" if (wr is None or key == ref_key) else f" [{(w - wr[0]) / math.hypot(we, wr[1]):+.1f}]"
        print(f"| {key} | {len(frames)} | " + " | ".join(cells) + f" | {w:.4f} ({we:.2g}){wz} |")

    print("\n## f* per frame (QS, all frames, the transient included)\n")
    for name, r in runs:
        if r["qs"]:
            pf = first_spanning(os.path.join(r["dir"], "analysis", "per_frame.csv"))
            print(f"- {name}: " + " ".join(f"{v:.5f}" for v in pf))


if __name__ == "__main__":
    main()
