#!/usr/bin/env bash
# `make reproduce-slow-end`: issue 26 C from committed partials only (no dumps, no
# LAMMPS). The slow end (results/slow-end, every run with rigid clusters) and the fast
# end (results/rate-law) merged rate by rate in both threshold units, then combined
# across every rate with `shearperc rate-law` (Fig. 3 from 1e-6 to 1e-3 with the
# rigidity-percolation band, the crossover with rc free), into out/slow-end/REPORT.md:
# in the rank unit too (q, the fraction of each frame's contacts kept) at the rates
# whose every run has its rank partial (runs made since issue 27; the fast end's
# dumps were pruned before, so it has none);
# what each group cost, the frames' force-chain and rigid transitions at every slow
# rate, the exponents of both, and the crossover. A rate committed in both roots is
# taken from the slow end (its runs carry the rigid clusters; one analysis holds one
# threshold grid, so the two are not merged).
#   scripts/reproduce_slow_end.sh [SLOW_RESULTS] [FAST_RESULTS] [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
slow=${1:-results/slow-end}
fast=${2:-results/rate-law}
out=${3:-out/slow-end}
analyze=${ANALYZE:-target/release/shearperc-analyze}
shearperc=${SHEARPERC:-target/release/shearperc}
# frames sheared less than this total strain are the start-up transient (as in
# reproduce_rate_law.sh; docs/steady-state.md)
discard=${DISCARD_STRAIN:-2}
rates_of() { (cd "$1" 2>/dev/null && ls -d rate* 2>/dev/null | sed 's/^rate//') || true; }
# space-separated, so that " $slow_rates " holds each rate between spaces (ls prints one a line)
slow_rates=$(rates_of "$slow" | tr '\n' ' ')
[ -n "$slow_rates" ] || { echo "reproduce-slow-end: no rate*/ in $slow" >&2; exit 2; }
mkdir -p "$out"
rm -rf "$out"/force "$out"/mean-force "$out"/rank
# every run of the rate has a partial in the rank unit
has_rank() { ! ls -d "$1"/N*/"rate$2"/r* | while read -r d; do [ -f "$d/analysis-rank.partial.h5" ] || echo missing; done | grep -q .; }
units="force mean-force"
# one analysis per rate and unit: quiet lines of what was skipped go to a log
log="$out/analyze.log"
: > "$log"
merge() { # root rate unit extra-flags...
  local root=$1 rate=$2 unit=$3
  shift 3
  # shellcheck disable=SC2046
  "$analyze" $(ls -d "$root"/N*/"rate$rate") --out "$out/$unit/rate$rate" --threshold-unit "$unit" \
    --discard-strain "$discard" --quiet "$@" >> "$log" 2>&1
  "$shearperc" report "$out/$unit/rate$rate" > /dev/null
}
for rate in $slow_rates; do
  for unit in force mean-force; do merge "$slow" "$rate" "$unit" --rigidity; done
  if has_rank "$slow" "$rate"; then
    merge "$slow" "$rate" rank --rigidity
    units="force mean-force rank"
  fi
done
for rate in $(rates_of "$fast"); do
  echo " $slow_rates " | grep -q " $rate " && continue
  for unit in force mean-force; do merge "$fast" "$rate" "$unit" --no-figures; done
done
# the systematic-error budget (issue 27.2): every rate's force-unit analysis against
# strain cuts of 1 and 3, the other units, its size windows and its width's nu
rm -rf "$out"/cuts "$out"/systematics
for rate in $slow_rates $(rates_of "$fast"); do
  root=$slow
  echo " $slow_rates " | grep -q " $rate " || root=$fast
  for cut in 1 3; do
    # shellcheck disable=SC2046
    "$analyze" $(ls -d "$root"/N*/"rate$rate") --out "$out/cuts/cut$cut/rate$rate" \
      --discard-strain "$cut" --no-figures --quiet >> "$log" 2>&1
  done
done
# the realization check (issue 27.5): each realization of a rate fitted alone over the
# sizes they share (shearperc realizations: r04, r05 of N = 16384 at 1e-4 and the one
# N = 32768 at 4e-4 left out), a rate taken from the slow end when both roots have it;
# the budget inflates a statistical error that their scatter contradicts
rm -rf "$out"/realizations
"$shearperc" realizations "$slow" "$fast" --out "$out/realizations" --units force --pooled-from "$out" \
  --discard-strain "$discard" --report "$out/realizations.md" >> "$log" 2>&1
# the budget compares fits: a rate with fewer than three sizes (1e-6, N = 2048 alone)
# has its transitions and figures but no exponents.csv, and stays out of it
fitted() { for d in "$@"; do if [ -f "$d/exponents.csv" ]; then echo "$d"; fi; done; }
others=()
for unit in $units; do
  # shellcheck disable=SC2207
  [ "$unit" = force ] || others+=($(fitted "$out/$unit"/rate*/))
done
# shellcheck disable=SC2207
baselines=($(fitted "$out"/force/rate*/))
# shellcheck disable=SC2207
cuts=($(fitted "$out"/cuts/cut*/rate*/))
# shellcheck disable=SC2207
checks=($(fitted "$out"/realizations/force/rate*/r*/))
[ "${#checks[@]}" -gt 0 ] && checks=(--realizations "${checks[@]}")
"$shearperc" systematics "${baselines[@]}" --cut "${cuts[@]}" --unit "${others[@]}" \
  "${checks[@]}" --out "$out/systematics" >> "$log" 2>&1
for unit in $units; do
  # shellcheck disable=SC2046
  "$shearperc" rate-law $(ls -d "$out/$unit"/rate*/) --out "$out/$unit/all-rates" \
    > /dev/null 2> "$out/$unit/all-rates.log"
done
# REPORT.md from all of the above and the slow-end runs' logs (what they cost): shearperc
# slow-end-report (src/output/campaign_report/slow_end.rs)
"$shearperc" slow-end-report "$out" --slow "$slow" --fast "$fast" --discard-strain "$discard" >> "$log" 2>&1
echo "reproduce-slow-end: see $out/REPORT.md"
