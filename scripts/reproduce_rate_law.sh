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
# alone over the sizes all of them have (shearperc realizations), the pooled fits read
# from the analyses above.
rm -rf "$out/realizations"
"$shearperc" realizations "$results" --out "$out/realizations" --pooled-from "$out" \
  --discard-strain "$discard" --report "$out/realizations.md" 2>&1 | { grep -v '^wrote ' >&2 || true; }
# An independent recomputation of every rate's P_inf and chi collapses from its curves.csv
# (scripts/collapse_check.py, standard-library Python): a mismatch fails the reproduction.
python3 scripts/collapse_check.py "$out"/force/rate*/ "$out"/mean-force/rate*/ > "$out/collapse_check.md"
# REPORT.md from all of the above and the runs' logs (what they cost): shearperc
# campaign-report (src/output/campaign_report/).
# shellcheck disable=SC2086
"$shearperc" campaign-report "$out" --results "$results" --common $common --discard-strain "$discard" 2>&1 |
  { grep -v '^wrote ' >&2 || true; }
echo "reproduce-rate-law: see $out/REPORT.md"
