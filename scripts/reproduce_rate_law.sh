#!/usr/bin/env bash
# `make reproduce-rate-law`: from the committed campaign partials only (results/rate-law),
# merge, fit and draw in both threshold units, and write out/rate-law/REPORT.md: the
# exponents per rate in both units beside the paper's law, with the finite-size drift
# (refit without the smallest N), collapse quality and the resampling block lengths.
# No dumps and no LAMMPS are needed; it takes seconds per unit.
set -euo pipefail
cd "$(dirname "$0")/.."
results=${1:-results/rate-law}
out=${2:-out/rate-law}
analyze=${ANALYZE:-target/release/shearperc-analyze}
shearperc=${SHEARPERC:-target/release/shearperc}
# Frames sheared less than this total strain are the start-up transient and are left
# out of every analysis (docs/steady-state.md: at N = 65536 it lasts to a strain ~1.8).
discard=${DISCARD_STRAIN:-2}
# One analysis holds one threshold grid and each rate has its own (results/.../rate*/
# thresholds-*.txt), so every rate is merged on its own, in both units.
rates=$(cd "$results" && ls -d rate* 2>/dev/null | sed 's/^rate//')
for rate in $rates; do
  inputs=$(ls -d "$results"/N*/"rate$rate" 2>/dev/null)
  # every frame kept, for the start-up check and the effect of the cut (force units)
  "$analyze" $inputs --out "$out/uncut/rate$rate" --threshold-unit force --no-critical --no-figures --quiet 2>&1 |
    grep -v '^wrote \|^warning: .*set aside\|^note: rate law' || true
  for unit in force mean-force; do
    "$analyze" $inputs --out "$out/$unit/rate$rate" --threshold-unit "$unit" --discard-strain "$discard" --quiet 2>&1 | grep -v '^wrote ' || true
    [ -f "$out/$unit/rate$rate/summary.json" ] && "$shearperc" report "$out/$unit/rate$rate" > /dev/null
    # the finite-size drift: the fits on every tail and window of this rate's sizes
    [ -f "$out/$unit/rate$rate/results.h5" ] &&
      "$shearperc" drift "$out/$unit/rate$rate" --out "$out/$unit/rate$rate/drift" 2> "$out/$unit/rate$rate/drift.log" || true
  done
done
# The rate law and Figs. 3-5 across the rates, per unit (shearperc rate-law).
for unit in force mean-force; do
  dirs=""
  for d in "$out/$unit"/rate*/; do
    if [ -f "$d/exponents.csv" ]; then dirs="$dirs $d"; fi
  done
  [ -n "$dirs" ] && "$shearperc" rate-law $dirs --out "$out/$unit/all-rates" 2> "$out/$unit/all-rates.log" || true
done
# The rate law on a common size set: the fitted nu drifts with the sizes (see the drift
# section), and the rates have different size ranges (1e-3 reaches 65536), so the law is
# fitted again with every rate restricted to the sizes that all rates with >= 3 sizes
# share (out/rate-law/UNIT/common/).
common=$(cd "$results" && python3 - <<'PY'
import glob
sizes = {}
for d in glob.glob("N*/rate*"):
    n, rate = d.split("/")
    sizes.setdefault(rate, set()).add(int(n[1:]))
full = [s for s in sizes.values() if len(s) >= 3]
common = set.intersection(*full) if full else set()
print(" ".join(f"N{n}" for n in sorted(common)) if len(common) >= 3 and len(full) >= 2 else "")
PY
)
if [ -n "$common" ]; then
  for rate in $rates; do
    inputs=""
    for n in $common; do [ -d "$results/$n/rate$rate" ] && inputs="$inputs $results/$n/rate$rate"; done
    [ "$(echo $inputs | wc -w)" -ge 3 ] || continue
    for unit in force mean-force; do
      "$analyze" $inputs --out "$out/$unit/common/rate$rate" --threshold-unit "$unit" --discard-strain "$discard" --quiet --no-figures 2>&1 | grep -v '^wrote ' || true
    done
  done
  for unit in force mean-force; do
    dirs=""
    for d in "$out/$unit"/common/rate*/; do
      if [ -f "$d/exponents.csv" ]; then dirs="$dirs $d"; fi
    done
    [ -n "$dirs" ] && "$shearperc" rate-law $dirs --out "$out/$unit/common/all-rates" 2> "$out/$unit/common/all-rates.log" || true
  done
fi
# The error bars against the spread of independent realizations: each realization fitted
# alone over the sizes all of them have (scripts/realization_spread.py).
rm -rf "$out/realizations"
ANALYZE="$analyze" DISCARD_STRAIN="$discard" python3 scripts/realization_spread.py "$results" "$out/realizations" "$out" > "$out/realizations.md"
# An independent recomputation of every rate's P_inf and chi collapses from its curves.csv
# (scripts/collapse_check.py, standard-library Python): a mismatch fails the reproduction.
python3 scripts/collapse_check.py "$out"/force/rate*/ "$out"/mean-force/rate*/ > "$out/collapse_check.md"
python3 - "$out" "$results" "$common" "$discard" <<'PY'
import csv, json, os, re, sys
out = sys.argv[1]
import glob
def by_rate(paths):
    """Paths holding a rate* directory, fastest rate first (1e-3, 4e-4, ...)."""
    def rate(path):
        parts = [c for c in path.split(os.sep) if re.fullmatch(r"rate[0-9.e+-]+", c)]
        return -float(parts[-1][4:])
    return sorted(paths, key=rate)
def rows(unit):
    out_rows = []
    for p in by_rate(glob.glob(os.path.join(out, unit, "rate*", "exponents.csv"))):
        out_rows += list(csv.DictReader(open(p)))
    return out_rows
sys.path.insert(0, "scripts")
from units_side_by_side import cell as pm  # value ± error of a CSV row's column
def num(r, k, digits=3):
    try:
        return f"{float(r.get(k, '')):.{digits}f}"
    except ValueError:
        return "–"
def law(rate, a, base, b=0.73, rc=1e-5):
    return base + a * ((rate - rc) / rc) ** b if rate > rc else base
lines = ["# The rate law from our own simulations (committed partial results)", ""]
summaries = [json.load(open(p)) for p in by_rate(glob.glob(os.path.join(out, "force", "rate*", "summary.json")))]
lines += [f"Runs: {sum(len(s['runs']) for s in summaries)}; frames kept (after the start-up cut below): {sum(s['frames'] for s in summaries)}. Groups:", "",
          "| N | rate | runs | frames kept | tau_int of the first spanning force (frames) | effectively independent frames | resampling block (frames) | resampling units |", "|---|---|---|---|---|---|---|---|"]
for summary in summaries:
  for g in summary["groups"]:
    runs = [r for r in summary["runs"] if r["n_particles"] == g["n_particles"] and r["rate"] == g["rate"]]
    blocks = sorted({r["block_frames"] for r in runs})
    taus = [r["tau_int"] for r in runs if r.get("tau_int") is not None]
    tau = f"{min(taus):.2f}–{max(taus):.2f}" if taus else "–"
    # sum over the runs of frames / (2 tau_int): issue 14 asks for >= 500 per (N, rate)
    independent = (f"{sum(r['frames'] / (2 * r['tau_int']) for r in runs):.0f}"
                   if len(taus) == len(runs) else "–")
    lines.append(f"| {g['n_particles']} | {g['rate']} | {g['runs']} | {g['frames']} | {tau} | {independent} | {', '.join(map(str, blocks))} | {g.get('resampling_units', '–')} |")
cut = sys.argv[4] if len(sys.argv) > 4 else "2"
lines += ["", f"## The start-up transient: frames sheared less than a strain of {cut} are left out", "",
          "The decks discard a strain of 1 before the first frame. Per group, the first 10% of",
          "every run's frames against the rest (`start_up` in summary.json): the rms deviation of",
          "the first spanning force from the later frames' mean over their sd, and the mean shift",
          "in those sds; a steady state stays below the limit (three standard errors). Without",
          "the cut (out/rate-law/uncut/) and with it (every analysis below); docs/steady-state.md.", "",
          "| N | rate | frames left out by the cut | early/late deviation, all frames (limit) | mean shift | with the cut (limit) | mean shift |",
          "|---|---|---|---|---|---|---|"]
def start_ups(summary):
    return {(g["n_particles"], g["rate"]): g.get("start_up") for g in summary["groups"]}
def check(c):
    if not c:
        return "–", "–"
    flag = " **transient**" if c["deviation_ratio"] > c["limit"] else ""
    return f"{c['deviation_ratio']:.2f} ({c['limit']:.2f}){flag}", f"{c['mean_shift']:+.2f}"
uncut = {}
for p in glob.glob(os.path.join(out, "uncut", "rate*", "summary.json")):
    uncut.update(start_ups(json.load(open(p))))
for summary in summaries:
    cutmap = start_ups(summary)
    dropped = {}
    for r in summary["runs"]:
        key = (r["n_particles"], r["rate"])
        dropped[key] = dropped.get(key, 0) + r.get("discarded_frames", 0)
    for key in sorted(cutmap, key=lambda k: (-k[1], k[0])):
        a, sa = check(uncut.get(key))
        b, sb = check(cutmap[key])
        lines.append(f"| {key[0]} | {key[1]} | {dropped.get(key, 0)} | {a} | {sa} | {b} | {sb} |")
lines += ["", "What the cut does to nu (force units, every rate's sizes; the uncut fits in out/rate-law/uncut/):", "",
          "| rate | nu, all frames | nu without smallest N, all frames | nu, with the cut | nu without smallest N, with the cut |",
          "|---|---|---|---|---|"]
for p in by_rate(glob.glob(os.path.join(out, "uncut", "rate*", "exponents.csv"))):
    for u in csv.DictReader(open(p)):
        c = next((r for r in rows("force") if r["rate"] == u["rate"]), None)
        if c:
            lines.append(f"| {u['rate']} | {pm(u, 'nu')} | {num(u, 'nu_without_smallest')} | {pm(c, 'nu')} | {num(c, 'nu_without_smallest')} |")
lines += ["", "## Exponents in both threshold units", "",
          "| unit | rate | f_c | nu | nu without smallest N | beta | gamma | gamma, chi/(1-P_max) | gamma, chi without isolated particles | eta g(r) | eta = 2 beta/nu | eta = 2 - gamma/nu | d_f | quality S (P_s) | paper's law nu / gamma |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
for unit in ["force", "mean-force"]:
    for r in rows(unit):
        rate = float(r["rate"])
        flag = " (S > 2)" if num(r, "quality", 9) != "–" and float(r["quality"]) > 2 else ""
        lines.append(
            f"| {unit} | {r['rate']} | {pm(r, 'f_c', 5)} | {pm(r, 'nu')} | {num(r, 'nu_without_smallest')} | "
            f"{pm(r, 'beta')} | {pm(r, 'gamma')} | {pm(r, 'gamma_stauffer')} | {pm(r, 'gamma_ns')} | {pm(r, 'eta_gr')} | {pm(r, 'eta_beta')} | {pm(r, 'eta_gamma')} | {pm(r, 'd_f')} | {num(r, 'quality', 2)}{flag} | "
            f"{law(rate, 0.027, 1.21):.2f} / {law(rate, 0.046, 2.06):.2f} |")
lines += ["", "Error bars: a bootstrap over blocks of 4 tau_int frames pooled across each size's runs",
          "(SPEC §4; on lattice replicas these error bars match the replicas' spread: tests/error_bars.rs).",
          "They are statistical only: the drift when the smallest N is dropped is the finite-size",
          "systematic, and it is larger. Per rate and unit, reports with figures and verdicts:",
          "force/rate*/REPORT.md, mean-force/rate*/REPORT.md. One analysis holds one threshold",
          "grid, so rates are analysed one at a time and combined by `shearperc rate-law`."]
spread = os.path.join(out, "realizations.md")
if os.path.exists(spread):
    lines += open(spread).read().rstrip("\n").splitlines()
lines += ["", "## The collapses recomputed independently (scripts/collapse_check.py)", "",
          "From each rate's curves.csv alone, with the Python standard library: at the reported f_c",
          "and nu, the kappa minimising the Houdayer-Hartmann quality S of P_inf (-beta/nu) and chi",
          "(gamma/nu), beside the analysis' own; then the same minimum with f_c or nu moved by its",
          "reported error. The reproduction stops if any exponent differs by more than 0.002.", ""]
lines += open(os.path.join(out, "collapse_check.md")).read().rstrip("\n").splitlines()
lines += ["", "## The width of the transition: nu without a collapse, and the two units", "",
          "Per size, the spread of the frames' first spanning forces f* over their mean, in absolute",
          "force and in units of each frame's mean contact force <f>, with the spread of <f> itself",
          "(summary.json `groups[].transition_width`); per rate, nu = -1/(2 slope) of ln(width)",
          "against ln N (`width_scaling`), beside the P_s collapse's nu from the same frames. The",
          "stress <f> spreads as N^{-1/2}; f* follows it, so the absolute-force width holds a part",
          "that shrinks like nu = 1 would, which the mean-force unit removes (docs/scaling.md,",
          "\"Threshold units and the width of the transition\").", "",
          "| rate | sizes | nu, width, force | nu, collapse, force | nu, width, mean-force | nu, collapse, mean-force | slope of sd(<f>) | corr(f*, <f>), smallest / largest N | width force / mean-force, largest N |",
          "|---|---|---|---|---|---|---|---|---|"]
def law_cell(w):
    return f"{w['nu']:.2f} ± {w['nu_err']:.2f}" if w["nu"] is not None else "–"
for p in by_rate(glob.glob(os.path.join(out, "force", "rate*", "summary.json"))):
    s = json.load(open(p))
    for ws in s.get("width_scaling", []):
        rate = ws["rate"]
        coll = {u: next((r for r in rows(u) if float(r["rate"]) == rate), None) for u in ["force", "mean-force"]}
        groups = sorted((g for g in s["groups"] if g["rate"] == rate and g.get("transition_width")),
                        key=lambda g: g["n_particles"])
        lo, hi = groups[0]["transition_width"], groups[-1]["transition_width"]
        lines.append(f"| {rate} | {ws['n_particles'][0]}-{ws['n_particles'][-1]} | {law_cell(ws['force'])} | "
                     f"{pm(coll['force'], 'nu') if coll['force'] else '–'} | {law_cell(ws['mean_force'])} | "
                     f"{pm(coll['mean-force'], 'nu') if coll['mean-force'] else '–'} | {ws['of_mean_force']['slope']:.2f} | "
                     f"{lo['correlation']:.2f} / {hi['correlation']:.2f} | {hi['width_force']:.4f} / {hi['width_mean_force']:.4f} |")
widths_law = os.path.join(out, "force", "all-rates", "rate_law_widths.json")
if os.path.exists(widths_law):
    wl = json.load(open(widths_law))
    def ab(l):
        return f"a = {l['a']:.3g} ± {l['a_err']:.2g}, b = {l['b']:.2f} ± {l['b_err']:.2f}" if l else "not fitted"
    coll_law = os.path.join(out, "mean-force", "all-rates", "rate_law.json")
    coll = json.load(open(coll_law)) if os.path.exists(coll_law) else None
    lines += ["", "The law nu - 1.21 = a x^b through these width nu (`shearperc rate-law`, "
              "force/all-rates/rate_law_widths.json; no collapse, no gamma): "
              f"absolute force {ab(wl['force'])}; mean-force {ab(wl['mean_force'])}. "
              f"The P_s collapses' law in mean-force units: {ab(coll)}; the paper's a = 0.027 ± 0.004, b = 0.73 ± 0.04."]
lines += ["", "## Finite-size drift: the fits on subsets of each rate's sizes (`shearperc drift`)", "",
          "Tails (all sizes from N_min up) and windows of three consecutive sizes; the paper's",
          "law gives nu = 1.98 at 1e-3 and 1.60 at 4e-4, RP 1.21, random percolation 4/3.", "",
          "| unit | rate | sizes | N | f_c | nu | beta/nu | gamma/nu | S (P_s, P_inf, chi) |",
          "|---|---|---|---|---|---|---|---|---|"]
for unit in ["force", "mean-force"]:
    for p in by_rate(glob.glob(os.path.join(out, unit, "rate*", "drift", "drift.csv"))):
        for r in csv.DictReader(open(p)):
            kind = "from" if r["size_set"] == "from" else "window"
            lines.append(
                f"| {unit} | {r['rate']} | {kind} | {r['n_min']}-{r['n_max']} ({r['n_sizes']}) | {pm(r, 'f_c', 5)} | {pm(r, 'nu')} | "
                f"{pm(r, 'beta_over_nu')} | {pm(r, 'gamma_over_nu')} | {num(r, 'quality', 1)}, {num(r, 'quality_p_inf', 1)}, {num(r, 'quality_chi', 1)} |")
lines += ["", "Figures: UNIT/rate*/drift/fig_drift_rate*.png.", ""]
lines += ["", "## Verdicts (from each rate's REPORT.md)", ""]
for unit in ["force", "mean-force"]:
    for rep in by_rate(glob.glob(os.path.join(out, unit, "rate*", "REPORT.md"))):
        text = open(rep).read().splitlines()
        if "Verdicts:" in "\n".join(text):
            start = next(i for i, l in enumerate(text) if l.endswith("Verdicts:"))
            for l in text[start + 1:]:
                if l.startswith("- rate"):
                    lines.append(f"- {unit}, {l[2:]}")
                elif l.strip() and not l.startswith("- "):
                    break
lines += ["", "## The rate law across rates", ""]
for unit in ["force", "mean-force"]:
    law_path = os.path.join(out, unit, "all-rates", "rate_law.json")
    if os.path.exists(law_path):
        l = json.load(open(law_path))
        lines.append(f"- {unit}: nu - 1.21 = a x^b with a = {l['a']:.3g} ± {l['a_err']:.3g}, b = {l['b']:.3f} ± {l['b_err']:.3f}; "
                     f"a' = {l.get('a_prime', float('nan')):.3g} (paper: a = 0.027(4), b = 0.73(4), a' = 0.046(5)).")
        if l.get("corr_ab") is not None:
            g = lambda v: "–" if v is None else f"{v:.2g}"
            lines.append(f"  corr(a, b) = {l['corr_ab']:.2f}; chi² = {l['chi2']:.2f} on {l['dof']} dof. The paper's law against our "
                         f"{len(l['points'])} points: chi² = {l['paper_chi2']:.1f}, p = {g(l['paper_p_value'])}; jointly, "
                         f"Δchi² = {l['paper_delta_chi2']:.1f} on 2 dof (95% joint region: below 5.99), p = {g(l['paper_delta_p_value'])}"
                         + (f"; its gamma law: chi² = {l['paper_chi2_gamma']:.1f}, p = {g(l['paper_p_value_gamma'])}" if l.get('paper_chi2_gamma') is not None else "") + ".")
            if l.get("nu0_free") is not None:
                lines.append(f"  With the baseline free (nu = nu0 + a x^b): nu0 = {l['nu0_free']:.2f} ± {l['nu0_free_err']:.2f}, "
                             f"a = {l['a_free']:.3g} ± {l['a_free_err']:.2g}, b = {l['b_free']:.2f} ± {l['b_free_err']:.2f}, "
                             f"chi²/dof = {l['chi2_per_dof_free']:.2f}.")
    else:
        n = len(rows(unit))
        lines.append(f"- {unit}: not fitted: {n} fitted rate(s), the law needs three above rc.")
    lines.append(f"  Figures: {unit}/all-rates/figures/fig3_exponents.png, fig4_eta.png, fig5_rate_law.png (our points beside the paper's law).")
common = sys.argv[3].split() if len(sys.argv) > 3 else []
if common:
    lines += ["", f"## The rate law on the sizes every rate has ({', '.join(common)})", "",
              "The same fits with each rate restricted to these sizes, so that every rate's nu",
              "carries the same finite-size bias (out/rate-law/UNIT/common/).", "",
              "| unit | rate | nu | beta | gamma | paper's law nu / gamma |", "|---|---|---|---|---|---|"]
    for unit in ["force", "mean-force"]:
        for p in by_rate(glob.glob(os.path.join(out, unit, "common", "rate*", "exponents.csv"))):
            for r in csv.DictReader(open(p)):
                rate = float(r["rate"])
                lines.append(f"| {unit} | {r['rate']} | {pm(r, 'nu')} | {pm(r, 'beta')} | {pm(r, 'gamma')} | "
                             f"{law(rate, 0.027, 1.21):.2f} / {law(rate, 0.046, 2.06):.2f} |")
    lines.append("")
    for unit in ["force", "mean-force"]:
        law_path = os.path.join(out, unit, "common", "all-rates", "rate_law.json")
        if os.path.exists(law_path):
            l = json.load(open(law_path))
            lines.append(f"- {unit}: nu - 1.21 = a x^b with a = {l['a']:.3g} ± {l['a_err']:.3g}, b = {l['b']:.3f} ± {l['b_err']:.3f} "
                         f"(chi^2/dof {l.get('chi2_per_dof', float('nan')):.2f}); Fig. 5: {unit}/common/all-rates/figures/fig5_rate_law.png.")
        else:
            lines.append(f"- {unit}: not fitted (fewer than three rates above rc on these sizes).")

# The force scale against the rate (issue 14): at N = 2048, the only size every rate has,
# the threshold where P_s crosses 1/2 (linear between grid points), the mean contact
# force <f> of the frames, and their ratio; with the extrapolated f_c where a fit exists.
fs_rows = []
for summary_path in sorted(glob.glob(os.path.join(out, "force", "rate*", "summary.json")), key=lambda p: -float(os.path.basename(os.path.dirname(p))[4:])):
    d = os.path.dirname(summary_path)
    summary = json.load(open(summary_path))
    runs = [r for r in summary["runs"] if r["n_particles"] == 2048]
    if not runs:
        continue
    rate = runs[0]["rate"]
    mean_f = sum(r["mean_force"] * r["frames"] for r in runs) / sum(r["frames"] for r in runs)
    ps = [(float(r["f_t"]), float(r["P_s"])) for r in csv.DictReader(open(os.path.join(d, "curves.csv"))) if r["n_particles"] == "2048"]
    ps.sort()
    half = next((t0 + (0.5 - p0) * (t1 - t0) / (p1 - p0) for (t0, p0), (t1, p1) in zip(ps, ps[1:]) if p0 >= 0.5 > p1), float("nan"))
    fc = "–"
    ex = os.path.join(d, "exponents.csv")
    if os.path.exists(ex):
        for r in csv.DictReader(open(ex)):
            fc = pm(r, "f_c", 5)
    fs_rows.append(f"| {rate:g} | {sum(r['frames'] for r in runs)} | {half:.5f} | {mean_f:.5f} | {half / mean_f:.3f} | {fc} |")
if fs_rows:
    lines += ["", "## The force scale against the rate (N = 2048)", "",
              "f*(2048): the threshold where P_s = 1/2 at N = 2048 (linear between grid points);",
              "<f>: the mean contact force over the frames; f_c: the finite-size-scaling fit where",
              "the rate has >= 3 sizes. The paper gives f_c = 0.01084 at rate 1e-6 (Fig. 1 caption).", "",
              "| rate | frames | f*(2048) (Kn d0) | <f> (Kn d0) | f*(2048) / <f> | f_c (fit, all sizes) |",
              "|---|---|---|---|---|---|"] + fs_rows

# What the LAMMPS runs cost, from the committed logs (log.lammps.gz): per segment LAMMPS
# prints "Loop time of T on P procs" (wall) and "C% CPU use"; CPU = T * P * C / 100.
# Runs committed before the logs were (earlier sessions) have atom-steps only.
import gzip, re
results = sys.argv[2] if len(sys.argv) > 2 else "results/rate-law"
cost_rows, measured_cpu, measured_atom_steps, unmeasured_atom_steps = [], 0.0, 0.0, 0.0
for run_json in sorted(glob.glob(os.path.join(results, "N*", "rate*", "r*", "run.json"))):
    d = os.path.dirname(run_json)
    params = json.load(open(run_json))
    plan = params.get("plan", {})
    steps = plan.get("last_frame_step", 0) + plan.get("relax_limited_steps", 0) + plan.get("relax_damped_steps", 0)
    atom_steps = params["n_particles"] * steps
    log = os.path.join(d, "log.lammps.gz")
    name = os.path.relpath(d, results)
    if os.path.exists(log):
        text = gzip.open(log, "rt", errors="replace").read()
        # each "Loop time" line, with the "CPU use" line after it (none after a 0-step run)
        loops, cpus = [], []
        text_lines = text.splitlines()
        for i, line in enumerate(text_lines):
            m = re.match(r"Loop time of ([0-9.eE+-]+) on (\d+) procs", line)
            if m:
                loops.append((float(m.group(1)), int(m.group(2))))
                use = [re.match(r"([0-9.]+)% CPU use", l) for l in text_lines[i + 1:i + 5]]
                cpus.append(next((float(u.group(1)) for u in use if u), 0.0))
        if loops:
            cpu = sum(t * p * c / 100 for (t, p), c in zip(loops, cpus)) / 3600
            wall_ranks = sum(t * p for t, p in loops) / 3600
            ranks = sorted({p for _, p in loops})
            measured_cpu += cpu
            measured_atom_steps += atom_steps
            cost_rows.append(f"| {name} | {atom_steps:.3e} | {cpu:.3f} | {wall_ranks:.3f} | {', '.join(map(str, ranks))} |")
            continue
    unmeasured_atom_steps += atom_steps
    cost_rows.append(f"| {name} | {atom_steps:.3e} | not measured (no log committed) | – | – |")
lines += ["", "## What the campaign cost (LAMMPS, measured from the committed logs)", "",
          "CPU-hours = sum over segments of LAMMPS' loop time x ranks x its CPU use; wall x ranks",
          "is larger on a shared machine. Runs committed before their logs were have only their",
          "atom-steps (N x all MD steps, exact from run.json).", "",
          "| run | atom-steps | CPU-hours | wall-hours x ranks | ranks |", "|---|---|---|---|---|"] + cost_rows
if measured_atom_steps > 0:
    per = measured_cpu / measured_atom_steps
    lines += ["", f"Measured: {measured_cpu:.2f} CPU-hours for {measured_atom_steps:.3e} atom-steps "
              f"({1 / (per * 3600):.3e} atom-steps per CPU-second). The runs without a log hold "
              f"{unmeasured_atom_steps:.3e} atom-steps: about {unmeasured_atom_steps * per:.1f} CPU-hours "
              "at that speed (an estimate, not a measurement)."]
open(os.path.join(out, "REPORT.md"), "w").write("\n".join(lines) + "\n")
print(f"reproduce-rate-law: see {out}/REPORT.md")
PY
