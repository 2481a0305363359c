#!/usr/bin/env python3
"""Error bars against the spread of independent realizations, on the campaign's own data.

    scripts/realization_spread.py RESULTS OUT [RATE_ANALYSES]   # markdown on stdout

For every rate of RESULTS (results/rate-law: N*/rate*/r*/ partials) that has at least two
realizations over at least three common sizes, each realization r (r00, r01, ...: its own
seeds, so its own packings and trajectories) is analyzed alone over those sizes with
$ANALYZE, in both threshold units, into OUT/UNIT/rate*/r*/. Each of those fits reports a
bootstrap error (SPEC §4: blocks of 4 tau_int frames); if that error is honest, the
realizations' values scatter by about that much. Per exponent the section gives

- the values, their sample standard deviation sd and the median reported error,
- chi^2/dof = sum_r (x_r - x_w)^2 / err_r^2 / (R - 1) about the weighted mean x_w, beside
  the 5-95% range of chi^2/dof for R - 1 degrees of freedom (a true error gives a value in
  it 90% of the time; with 2-4 realizations the range is wide, so one exponent outside it
  is a hint and several are a finding),
- the pooled fit's error (all realizations over the same sizes in one analysis) beside
  sd / sqrt(R), what the error of a mean of R such fits is. When those sizes are all the
  rate's sizes, that analysis is RATE_ANALYSES/UNIT/rate*/ (make reproduce-rate-law's own,
  read, not redone); otherwise it is made in OUT/UNIT/rate*/pooled/.

The lattice check of the same error bars (replicas of a known model) is tests/error_bars.rs.
"""
import csv
import glob
import math
import os
import statistics
import subprocess
import sys

# chi^2 quantiles (5%, 95%) for 1-7 degrees of freedom (standard tables)
CHI2_5_95 = {1: (0.00393, 3.841), 2: (0.1026, 5.991), 3: (0.3518, 7.815), 4: (0.7107, 9.488),
             5: (1.145, 11.07), 6: (1.635, 12.59), 7: (2.167, 14.07)}
QUANTITIES = ["f_c", "nu", "beta_over_nu", "gamma_over_nu", "d_f", "eta_gr"]
UNITS = ["force", "mean-force"]


def sizes_of_rate(results, rate):
    """Every N with results at this rate."""
    return sorted(int(os.path.basename(os.path.dirname(d))[1:])
                  for d in glob.glob(os.path.join(results, "N*", f"rate{rate}")))


def plan(results):
    """{rate: (sizes, realizations)} for the rates with >= 2 realizations on >= 3 sizes."""
    present = {}
    for d in glob.glob(os.path.join(results, "N*", "rate*", "r*", "analysis.partial.h5")):
        r_dir = os.path.dirname(d)
        n_dir, rate_dir = os.path.dirname(os.path.dirname(r_dir)), os.path.dirname(r_dir)
        n = int(os.path.basename(n_dir)[1:])
        rate = os.path.basename(rate_dir)[4:]
        present.setdefault(rate, {}).setdefault(os.path.basename(r_dir), set()).add(n)
    out = {}
    for rate, sizes_of in present.items():
        reals = sorted(r for r, s in sizes_of.items() if len(s) >= 3)
        # drop the realization with the fewest sizes until >= 3 sizes are common to all
        while len(reals) >= 2:
            common = set.intersection(*(sizes_of[r] for r in reals))
            if len(common) >= 3:
                out[rate] = (sorted(common), reals)
                break
            reals.remove(min(reals, key=lambda r: (len(sizes_of[r]), r)))
    return out


def fit_row(path):
    with open(path) as f:
        return next(csv.DictReader(f), None)


def analyzed(analyze, inputs, dest, unit):
    """The fit row of `shearperc-analyze INPUTS --out DEST` (None when it fits nothing)."""
    discard = os.environ.get("DISCARD_STRAIN")
    extra = ["--discard-strain", discard] if discard else []
    run = subprocess.run([analyze, *inputs, "--out", dest, "--threshold-unit", unit,
                          "--quiet", "--no-figures", *extra], capture_output=True, text=True)
    if run.returncode != 0:
        sys.stderr.write(f"realization_spread: {' '.join(inputs)} ({unit}): {run.stderr}\n")
        return None
    exponents = os.path.join(dest, "exponents.csv")
    return fit_row(exponents) if os.path.exists(exponents) else None


def number(row, key):
    try:
        return float(row.get(key, ""))
    except ValueError:
        return math.nan


def main(results, out, rate_analyses=None):
    analyze = os.environ.get("ANALYZE", "target/release/shearperc-analyze")
    heading = ["", "## Error bars against the spread of the realizations", ""]
    todo = plan(results)
    if not todo:
        return heading + ["No rate has two realizations over three common sizes yet."]
    lines = heading + [
             "Each realization (its own seeds) fitted alone over the sizes every listed",
             "realization has (out/rate-law/realizations/UNIT/rate*/r*/). If the reported",
             "(bootstrap) errors are honest, the values scatter by about that much: sd ~ the median",
             "error and chi^2/dof inside its 5-95% range for R - 1 degrees of freedom. `pooled`:",
             "the error of the fit of all realizations together, against sd/sqrt(R).", "",
             "| unit | rate | sizes | R | quantity | values | sd | median error | sd / error | chi^2/dof (5-95%) | pooled error | sd/sqrt(R) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for rate in sorted(todo, key=lambda r: -float(r)):
        sizes, reals = todo[rate]
        for unit in UNITS:
            fits = {}
            for r in reals:
                row = analyzed(analyze, [os.path.join(results, f"N{n}", f"rate{rate}", r) for n in sizes],
                               os.path.join(out, unit, f"rate{rate}", r), unit)
                if row is not None:
                    fits[r] = row
            if len(fits) < 2:
                continue
            own = rate_analyses and os.path.join(rate_analyses, unit, f"rate{rate}", "exponents.csv")
            if own and sizes == sizes_of_rate(results, rate) and os.path.exists(own):
                pooled = fit_row(own)
            else:
                pooled = analyzed(analyze, [os.path.join(results, f"N{n}", f"rate{rate}") for n in sizes],
                                  os.path.join(out, unit, f"rate{rate}", "pooled"), unit)
            for q in QUANTITIES:
                pairs = [(number(f, q), number(f, q + "_err")) for f in fits.values()]
                pairs = [(v, e) for v, e in pairs if math.isfinite(v) and math.isfinite(e) and e > 0]
                if len(pairs) < 2:
                    continue
                values = [v for v, _ in pairs]
                errors = [e for _, e in pairs]
                sd = statistics.stdev(values)
                med = statistics.median(errors)
                w = [1 / e ** 2 for e in errors]
                xw = sum(wi * v for wi, v in zip(w, values)) / sum(w)
                dof = len(pairs) - 1
                chi2 = sum((v - xw) ** 2 / e ** 2 for v, e in pairs) / dof
                lo, hi = CHI2_5_95.get(dof, (math.nan, math.nan))
                digits = 5 if q == "f_c" else 3
                shown = ", ".join(f"{v:.{digits}f}" for v in values)
                pooled_err = number(pooled, q + "_err") if pooled else math.nan
                pooled_cell = f"{pooled_err:.{digits}f}" if math.isfinite(pooled_err) else "–"
                n_range = f"{sizes[0]}-{sizes[-1]} ({len(sizes)})"
                lines.append(f"| {unit} | {float(rate):g} | {n_range} | {len(pairs)} | {q} | {shown} | {sd:.{digits}f} | "
                             f"{med:.{digits}f} | {sd / med:.2f} | {chi2:.2f} ({lo / dof:.2f}-{hi / dof:.2f}) | "
                             f"{pooled_cell} | {sd / math.sqrt(len(pairs)):.{digits}f} |")
    return lines


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    print("\n".join(main(*sys.argv[1:])))
