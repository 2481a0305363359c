#!/usr/bin/env bash
# The outputs of the crate's commands on fixed inputs, as one sha256 per file, so that a
# change meant to move code and nothing else (issue 29) can be shown to leave every
# output byte unchanged:
#
#   scripts/outputs_fingerprint.sh OUT_DIR > before.txt    # on the old commit
#   scripts/outputs_fingerprint.sh OUT_DIR > after.txt     # on the new one
#   diff before.txt after.txt
#
# What it runs (seconds to a few minutes; no LAMMPS run): the analyzer on the committed
# data_small dumps in all threshold units with every option that writes a file
# (--rigidity, --per-frame, g(r), fits, figures), partials and their merge, the drift,
# report, fit, figures and rate-law commands on those, `make reproduce-rate-law` (the
# committed campaign partials), synthetic lattices and the square-lattice accuracy study,
# a deck, a sweep's plan and SLURM scripts (--dry-run), check, and network export.
# Lines that carry a wall time or the machine (summary.json's timings, the analyzer
# version's build hash) are masked before hashing; the mask is printed with the hashes.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: scripts/outputs_fingerprint.sh OUT_DIR}
rm -rf "$out"
mkdir -p "$out"
A=target/release/shearperc-analyze
S=target/release/shearperc
small="data_small/N256_rate1e-3 data_small/N256_rate1e-4 data_small/N512_rate1e-3"
for unit in force mean-force; do
  $A $small --out "$out/analyze-$unit" --threshold-unit "$unit" --rigidity --per-frame \
    --no-cache --quiet >/dev/null 2>&1 || echo "analyze $unit failed" >&2
  for d in $small; do
    $A "$d" --partial "$out/partials-$unit/$(basename "$d").partial.h5" --threshold-unit "$unit" \
      --thresholds "lin:0:0.03:31" --rigidity --no-cache --quiet >/dev/null 2>&1
  done
  $A "$out/partials-$unit" --out "$out/merged-$unit" --threshold-unit "$unit" --rigidity --no-cache --quiet >/dev/null 2>&1 || true
  $S report "$out/analyze-$unit" >/dev/null 2>&1 || true
  $S drift "$out/analyze-$unit" --out "$out/analyze-$unit/drift" >/dev/null 2>&1 || true
  $S fit "$out/analyze-$unit/results.h5" --out "$out/refit-$unit" >/dev/null 2>&1 || true
  $S figures "$out/analyze-$unit/results.h5" --out "$out/redraw-$unit" >/dev/null 2>&1 || true
done
bash scripts/reproduce_rate_law.sh results/rate-law "$out/rate-law" >"$out/rate-law.stdout" 2>&1 || true
# three sizes of one "rate": the fits, exponents.csv, report and every figure of one analysis
for l in 8 12 16; do
  $S lattice --kind square --l $l --frames 60 --seed $l --rate 0.001 --out "$out/lattice/L$l" >/dev/null 2>&1 || true
done
$A "$out/lattice" --out "$out/lattice-analysis" --thresholds lin:0.3:0.7:41 --rigidity --no-cache --quiet >/dev/null 2>&1 || true
$S report "$out/lattice-analysis" >/dev/null 2>&1 || true
# the study needs 3 sizes; its CPU and wall seconds (CSV columns 4-5, table columns 2-3) vary
target/release/shearperc-accuracy --sizes 16,24,32 --samples 50,100 --repeats 2 --out "$out/accuracy" 2>&1 \
  | sed -E 's/^\| ([0-9]+) \| [0-9.]+ \| [0-9.]+ \|/| \1 | T | T |/' >"$out/accuracy.stdout" || true
if [ -f "$out/accuracy/accuracy_square.csv" ]; then
  cut -d, -f1-3,6- "$out/accuracy/accuracy_square.csv" >"$out/accuracy/accuracy_square.no-times.csv"
  rm "$out/accuracy/accuracy_square.csv"
fi
$S deck --n 256 --rate 1e-3 --seed 5 --configs 10 --out "$out/deck" >/dev/null 2>&1 || true
$S sweep --grid sweeps/small.json --scheduler slurm --dry-run --root "$out/sweep-slurm" >"$out/sweep-slurm.stdout" 2>&1 || true
$S check data_small >"$out/check.stdout" 2>&1 || true
for fmt in graphml dot json; do
  $S network data_small/N256_rate1e-3 --threshold 0.01 --format "$fmt" --out "$out/network.$fmt" >/dev/null 2>&1 || true
done
# mask what carries time or machine, then hash every file
mask='"(seconds|wall_seconds|elapsed|cpu_seconds|started|finished|date|host|hostname|version_hash)": *[^,}]*'
cd "$out"
find . -type f | LC_ALL=C sort | while read -r f; do
  case "$f" in
    *.json|*.stdout|*.md|*.csv|*.log|*.txt|*.svg|*.graphml|*.dot|*.lmp)
      printf '%s  %s\n' "$(sed -E "s/$mask/\"\1\": MASKED/g; s/[0-9.]+ s wall/N s wall/g; s/[0-9.]+ s of analysis/N s of analysis/g" "$f" | sha256sum | cut -c1-16)" "$f" ;;
    *) printf '%s  %s\n' "$(sha256sum < "$f" | cut -c1-16)" "$f" ;;
  esac
done
