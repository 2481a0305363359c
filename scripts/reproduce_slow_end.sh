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
slow_rates=$(rates_of "$slow")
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
# the realization check (issue 27.5): each realization of a rate fitted alone, over the
# sizes that have every realization of the smallest size (r04, r05 of N = 16384 at 1e-4
# and the one N = 32768 at 4e-4 left out); the budget inflates a statistical error that
# their scatter contradicts
rm -rf "$out"/realizations
for rate in $slow_rates $(rates_of "$fast"); do
  root=$slow
  echo " $slow_rates " | grep -q " $rate " || root=$fast
  smallest=$(ls -d "$root"/N*/"rate$rate" | sed 's|.*/N\([0-9]*\)/.*|\1|' | sort -n | head -1)
  reals=$(cd "$root/N$smallest/rate$rate" && ls -d r*/ | tr -d /)
  sizes=()
  for d in "$root"/N*/"rate$rate"; do
    all=yes
    for r in $reals; do [ -d "$d/$r" ] || all=no; done
    [ "$all" = yes ] && sizes+=("$d")
  done
  [ "${#sizes[@]}" -ge 3 ] || continue
  for r in $reals; do
    # shellcheck disable=SC2046
    "$analyze" $(for d in "${sizes[@]}"; do echo "$d/$r"; done) --out "$out/realizations/rate$rate/$r" \
      --discard-strain "$discard" --no-figures --quiet >> "$log" 2>&1
  done
done
others=()
for unit in $units; do [ "$unit" = force ] || others+=("$out/$unit"/rate*/); done
checks=()
for d in "$out"/realizations/rate*/r*/; do [ -f "$d/exponents.csv" ] && checks+=("$d"); done
[ "${#checks[@]}" -gt 0 ] && checks=(--realizations "${checks[@]}")
"$shearperc" systematics "$out"/force/rate*/ --cut "$out"/cuts/cut*/rate*/ --unit "${others[@]}" \
  "${checks[@]}" --out "$out/systematics" >> "$log" 2>&1
for unit in $units; do
  # shellcheck disable=SC2046
  "$shearperc" rate-law $(ls -d "$out/$unit"/rate*/) --out "$out/$unit/all-rates" \
    > /dev/null 2> "$out/$unit/all-rates.log"
done
# the slowest slow rate's Figs. 1-2 (the paper's are at 1e-6)
slowest=$(for r in $slow_rates; do echo "$r"; done | sort -g | head -1)
{
  echo "# The slow end: force chains and rigid clusters in the same frames"
  echo
  echo "From the committed partials in \`$slow\` (every run with rigid clusters) and \`$fast\`;"
  echo "frames sheared less than a strain of $discard left out. Written by"
  echo "\`scripts/reproduce_slow_end.sh\`; numbers from the files below, none typed in."
  echo
  echo "## What the slow-end runs cost"
  echo
  echo "LAMMPS' \"Loop time of T on P procs\" summed over each run's log (log.lammps.gz), times P:"
  echo "CPU time of the simulation itself (wall time of runs that shared the machine with other work)."
  echo
  echo "| N | rate | runs | CPU-hours |"
  echo "|---|---|---|---|"
  # each log read once: the groups' rows and the total from the same seconds
  for d in "$slow"/N*/rate*; do
    [ -d "$d" ] || continue
    n=${d#"$slow"/N}; n=${n%%/*}; rate=${d##*/rate}
    runs=0; secs=0
    for log_gz in "$d"/r*/log.lammps.gz; do
      [ -f "$log_gz" ] || continue
      runs=$((runs + 1))
      secs=$(zcat "$log_gz" | awk -v s="$secs" '/^Loop time of/ {s += $4 * $6} END {printf "%.3f", s}')
    done
    echo "$n $rate $runs $secs"
  done | sort -k2,2g -k1,1n |
    awk '{printf "| %s | %s | %s | %.2f |\n", $1, $2, $3, $4 / 3600; t += $4}
         END {printf "\nIn all: %.2f CPU-hours.\n", t / 3600}'
  for unit in $units; do
    echo
    echo "## In the $unit unit"
    echo
    [ "$unit" = rank ] && echo "Only the slow-end rates whose every run has its rank partial: $(cd "$out/rank" && ls -d rate* | sed 's/^rate//' | tr '\n' ' ')(q_c is a kept fraction; P_s rises with it)." && echo
    sed -n '2,$p' "$out/$unit/all-rates/REPORT.md" | sed 's/^## /### /'
  done
  echo
  echo "## The systematic-error budget (force unit)"
  echo
  echo "Every exponent as value ± stat ± syst: the statistical (bootstrap) error, then the"
  echo "largest change along each of four choices (strain cut 1 or 3 against 2; the size"
  echo "window without the smallest size and the largest three; the mean-force and rank"
  echo "units; the transition width's nu against the collapse's), summed in quadrature."
  echo "Where the rate's realizations, each fitted alone over the same sizes, scatter more"
  echo "than 1.6 times the errors they report, stat is the bootstrap's error times that"
  echo "factor (the note gives it; below 0.6 the error stands and the note says so)."
  echo
  sed -n '/^| rate | exponent/,$p' "$out/systematics/SYSTEMATICS.md"
  echo
  echo "## Figures"
  echo
  echo "- Figs. 1-2 at the slowest rate, $slowest: \`force/rate$slowest/figures/\` and \`mean-force/rate$slowest/figures/\`"
  echo "- Fig. 3 across every rate with the rigidity-percolation band, and Figs. 4-5: \`force/all-rates/figures/\`, \`mean-force/all-rates/figures/\`"
  echo "- Fig. 2 of the rigid clusters of the same frames at every slow rate: \`force/rate*/figures/fig2_fss_rigid.png\`"
  for f in "$out/force/rate$slowest/figures/fig1_snapshots.png" "$out/force/rate$slowest/figures/fig2_fss.png" \
           "$out/force/rate$slowest/figures/fig2_fss_rigid.png" \
           "$out/force/all-rates/figures/fig3_exponents.png"; do
    [ -f "$f" ] && echo && echo "![${f##*/}](${f#"$out"/})"
  done
} > "$out/REPORT.md"
echo "reproduce-slow-end: see $out/REPORT.md"
