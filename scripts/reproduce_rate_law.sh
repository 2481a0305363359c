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
analyze=target/release/shearperc-analyze
shearperc=target/release/shearperc
# One analysis holds one threshold grid and each rate has its own (results/.../rate*/
# thresholds-*.txt), so every rate is merged on its own, in both units.
rates=$(cd "$results" && ls -d rate* 2>/dev/null | sed 's/^rate//')
for rate in $rates; do
  inputs=$(ls -d "$results"/N*/"rate$rate" 2>/dev/null)
  for unit in force mean-force; do
    "$analyze" $inputs --out "$out/$unit/rate$rate" --threshold-unit "$unit" --quiet 2>&1 | grep -v '^wrote ' || true
    [ -f "$out/$unit/rate$rate/summary.json" ] && "$shearperc" report "$out/$unit/rate$rate" > /dev/null
  done
done
python3 - "$out" <<'PY'
import csv, json, os, sys
out = sys.argv[1]
import glob
def rows(unit):
    out_rows = []
    for p in sorted(glob.glob(os.path.join(out, unit, "rate*", "exponents.csv"))):
        out_rows += list(csv.DictReader(open(p)))
    return out_rows
def pm(r, k, digits=3):
    v, e = r.get(k, ""), r.get(k + "_err", "")
    try:
        return f"{float(v):.{digits}f} ± {float(e):.{digits}f}" if e else f"{float(v):.{digits}f}"
    except ValueError:
        return "–"
def law(rate, a, base, b=0.73, rc=1e-5):
    return base + a * ((rate - rc) / rc) ** b if rate > rc else base
lines = ["# The rate law from our own simulations (committed partial results)", ""]
summaries = [json.load(open(p)) for p in sorted(glob.glob(os.path.join(out, "force", "rate*", "summary.json")))]
lines += [f"Runs: {sum(len(s['runs']) for s in summaries)}; frames: {sum(s['frames'] for s in summaries)}. Groups:", "",
          "| N | rate | runs | frames | resampling block, frames (from tau_int of the first spanning force) |", "|---|---|---|---|---|"]
for summary in summaries:
  for g in summary["groups"]:
    blocks = sorted({r["block_frames"] for r in summary["runs"]
                     if r["n_particles"] == g["n_particles"] and r["rate"] == g["rate"]})
    lines.append(f"| {g['n_particles']} | {g['rate']} | {g['runs']} | {g['frames']} | {', '.join(map(str, blocks))} |")
lines += ["", "## Exponents in both threshold units", "",
          "| unit | rate | f_c | nu | nu without smallest N | beta | gamma | eta g(r) | d_f | quality S (P_s) | paper's law nu / gamma |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
for unit in ["force", "mean-force"]:
    for r in rows(unit):
        rate = float(r["rate"])
        flag = " (S > 2)" if float(r["quality"]) > 2 else ""
        lines.append(
            f"| {unit} | {r['rate']} | {pm(r, 'f_c', 5)} | {pm(r, 'nu')} | {float(r['nu_without_smallest']):.3f} | "
            f"{pm(r, 'beta')} | {pm(r, 'gamma')} | {pm(r, 'eta_gr')} | {pm(r, 'd_f')} | {float(r['quality']):.2f}{flag} | "
            f"{law(rate, 0.027, 1.21):.2f} / {law(rate, 0.046, 2.06):.2f} |")
lines += ["", "The error bars are the bootstrap's over resampling units (runs or blocks); with",
          "few realizations they are known to be too small (issue 11), so read them as lower",
          "bounds. Per rate and unit, reports with figures: force/rate*/REPORT.md,",
          "mean-force/rate*/REPORT.md. One analysis holds one threshold grid, so rates are",
          "merged one at a time and the rate law across rates is not fitted here yet."]
open(os.path.join(out, "REPORT.md"), "w").write("\n".join(lines) + "\n")
print(f"reproduce-rate-law: see {out}/REPORT.md")
PY
