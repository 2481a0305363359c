#!/usr/bin/env python3
"""The exponents of two analyses of the same runs, one in each threshold unit, side by side
(issue 11: thresholds in units of each frame's mean contact force change the ensemble, so
at small sizes they are a second estimate with its own drift; report both).

    scripts/units_side_by_side.py FORCE_DIR MEAN_FORCE_DIR   # markdown on stdout

Each DIR holds an exponents.csv written by shearperc-analyze.
"""
import csv
import os
import sys


def cell(r, k, digits=3):
    v, e = r.get(k, ""), r.get(k + "_err", "")
    try:
        return f"{float(v):.{digits}f} ± {float(e):.{digits}f}" if e else f"{float(v):.{digits}f}"
    except ValueError:
        return "–"


def main(force_dir, mean_dir):
    lines = ["", "## Both threshold units", "",
             "The same runs analysed with thresholds in force units (the paper's, above) and in "
             "units of each frame's mean contact force (`--threshold-unit mean-force`, "
             f"{os.path.join(mean_dir, 'REPORT.md')}).", "",
             "| unit | rate | f_c | nu | nu without smallest N | beta | gamma | gamma, chi/(1-P_max) "
             "| gamma, chi without isolated particles | S (P_s, P_inf, chi) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for unit, d in [("force", force_dir), ("mean-force", mean_dir)]:
        path = os.path.join(d, "exponents.csv")
        if not os.path.exists(path):
            lines.append(f"| {unit} | no fits ({path} missing) | | | | | | | | |")
            continue
        for r in csv.DictReader(open(path)):
            s = ", ".join(cell({"q": r.get(k, "")}, "q", 2) for k in ["quality", "quality_p_inf", "quality_chi"])
            lines.append(
                f"| {unit} | {r['rate']} | {cell(r, 'f_c', 5)} | {cell(r, 'nu')} | "
                f"{cell({'v': r.get('nu_without_smallest', '')}, 'v')} | {cell(r, 'beta')} | "
                f"{cell(r, 'gamma')} | {cell(r, 'gamma_stauffer')} | {cell(r, 'gamma_ns')} | {s} |")
    print("\n".join(lines))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
