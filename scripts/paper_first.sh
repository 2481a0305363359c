#!/usr/bin/env bash
# `make reproduce-small`'s last step (issue 31.4): put the paper-level results of the
# committed campaign on top of the small sweep's REPORT.md, so that its first screen is
# Figs. 1-5 and the exponents and rate law beside the paper's, then what the user's
# own small sweep gave.
#   scripts/paper_first.sh REPORT.md RATE_LAW_OUT [SLOW_END_OUT]
# RATE_LAW_OUT: what scripts/reproduce_rate_law.sh wrote (out/rate-law); SLOW_END_OUT
# (optional): what scripts/reproduce_slow_end.sh wrote (out/slow-end).
set -euo pipefail
report=$1
rate_law=$2
slow_end=${3:-}
[ -f "$report" ] || { echo "paper_first: no $report" >&2; exit 2; }
[ -f "$rate_law/force/all-rates/REPORT.md" ] ||
  { echo "paper_first: no $rate_law/force/all-rates/REPORT.md (run scripts/reproduce_rate_law.sh)" >&2; exit 2; }
dir=$(dirname "$report")
rel() { python3 -c 'import os, sys; print(os.path.relpath(sys.argv[1], sys.argv[2]))' "$1" "$dir"; }
# the lines of a REPORT.md section: from its heading to the next heading of its level
section() { # file heading
  awk -v h="$2" 'index($0, h) == 1 {on = 1; print; next} on && /^## / {exit} on {print}' "$1"
}
# Figs. 1-2 at the slowest fitted rate of the campaign (with its collapse insets), Figs. 3-5
# across rates
slowest=$(ls -d "$rate_law"/force/rate*/ 2>/dev/null | sed 's|.*/rate||; s|/$||' | sort -g |
  while read -r r; do [ -f "$rate_law/force/rate$r/exponents.csv" ] && [ -f "$rate_law/force/rate$r/figures/fig2_fss.png" ] && echo "$r" && break; done || true)
tmp=$(mktemp)
{
  echo "# shearperc: the paper from the committed campaign, then your small sweep"
  echo
  echo "The first part comes from the committed campaign's partial results (\`results/rate-law\`,"
  echo "reproduced by \`make reproduce-rate-law\`; every number from its files), the second from the"
  echo "small sweep this command just simulated. Details: \`$(rel "$rate_law")/REPORT.md\`."
  echo
  for f in ${slowest:+"$rate_law/force/rate$slowest/figures/fig1_snapshots.png" "$rate_law/force/rate$slowest/figures/fig2_fss.png"} \
           "$rate_law"/force/all-rates/figures/fig{3_exponents,4_eta,5_rate_law}.png; do
    [ -f "$f" ] && echo "![$(basename "$f" .png)]($(rel "$f"))"
  done
  for unit in mean-force force; do
    all="$rate_law/$unit/all-rates/REPORT.md"
    [ -f "$all" ] || continue
    echo
    echo "## The campaign, $unit unit"
    echo
    section "$all" "## Force chains: exponents at every fitted rate" | sed 's/^## /### /'
    section "$all" "## The rate law at the paper's rc" | sed 's/^## /### /'
  done
  if [ -n "$slow_end" ] && [ -f "$slow_end/force/all-rates/REPORT.md" ]; then
    echo
    echo "## The slow end: force chains and rigid clusters (\`$(rel "$slow_end")/REPORT.md\`)"
    echo
    section "$slow_end/force/all-rates/REPORT.md" "## Force chains and rigid clusters, frame by frame" |
      sed 's/^## /### /'
  fi
  echo
  echo "---"
  echo
  echo "# Your small fresh sweep"
  tail -n +2 "$report"
} > "$tmp"
mv "$tmp" "$report"
