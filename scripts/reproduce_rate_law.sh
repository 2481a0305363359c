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
for unit in force mean-force; do
  "$analyze" "$results" --out "$out/$unit" --threshold-unit "$unit" --quiet 2>&1 | grep -v '^wrote ' || true
  "$shearperc" report "$out/$unit" > /dev/null
done
python3 - "$out" <<'PY'
import csv, json, os, sys
out = sys.argv[1]
def rows(unit):
    p = os.path.join(out, unit, "exponents.csv")
    return list(csv.DictReader(open(p))) if os.path.exists(p) else []
def pm(r, k, digits=3):
    v, e = r.get(k, ""), r.get(k + "_err", "")
    try:
        return f"{float(v):.{digits}f} ± {float(e):.{digits}f}" if e else f"{float(v):.{digits}f}"
    except ValueError:
        return "–"
def law(rate, a, base, b=0.73, rc=1e-5):
    return base + a * ((rate - rc) / rc) ** b if rate > rc else base
lines = ["# The rate law from our own simulations (committed partial results)", ""]
summary = json.load(open(os.path.join(out, "force", "summary.json")))
lines += [f"Runs: {len(summary['runs'])}; frames: {summary['frames']}. Groups:", "",
          "| N | rate | runs | frames | resampling block, frames (from tau_int of the first spanning force) |", "|---|---|---|---|---|"]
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
          "bounds. Per-unit reports with figures: [force](force/REPORT.md),",
          "[mean-force](mean-force/REPORT.md)."]
open(os.path.join(out, "REPORT.md"), "w").write("\n".join(lines) + "\n")
print(f"reproduce-rate-law: see {out}/REPORT.md")
PY
