#!/usr/bin/env python3
"""An independent check of the data collapses behind every fitted exponent.

    scripts/collapse_check.py ANALYSIS... [--tolerance T]   # markdown on stdout

ANALYSIS is a `shearperc-analyze` output directory (its curves.csv and exponents.csv).
For each rate group of each one, this script recomputes, with nothing but the Python
standard library and from the published curves alone, the collapse quality of
Houdayer & Hartmann, Phys. Rev. B 70, 014418 (2004) (docs/scaling.md, SPEC §5):

- every point j of size N, scaled to x = N^{1/(2 nu)} (f_t - f_c),
  y = Y N^{-kappa/2}, dy = dY N^{-kappa/2}, is compared with a master curve built
  from the other sizes only (from each, the two points bracketing x; a 1/dy^2-weighted
  straight line through them gives the master value and its variance), and
  S = mean over the scored points of (y - master)^2 / (dy^2 + dmaster^2);
- the scored points are those whose own P_s lies in [0.1, 0.9] (the default window).

Then, at the reported f_c and nu, it finds the kappa that minimises S for P_inf
(kappa = -beta/nu) and chi (kappa = gamma/nu), and prints them beside the reported
beta/nu and gamma/nu, with the reported and recomputed S. A disagreement larger than
the tolerance (default 0.002 in kappa) is marked and makes the exit status 1.

It also prints how gamma/nu moves when f_c is moved by its reported error and when nu
is moved by its reported error, holding the rest: the chi collapse's answer is set by
f_c far more than by nu (docs/scaling.md, "gamma/nu against the realizations").

What it does not check: the P_s fit itself (its points come from the exact
first-spanning counts, not from curves.csv) and the bootstrap errors.
"""
import bisect
import csv
import math
import os
import sys

BAND = (0.1, 0.9)
DIMENSION = 2.0


def read_curves(path):
    """{(rate, n): [(f_t, P_s, P_inf, P_inf_err, chi, chi_err)] sorted by f_t}."""
    out = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            key = (float(r["rate"]), int(r["n_particles"]))
            out.setdefault(key, []).append(tuple(float(r[k]) for k in (
                "f_t", "P_s", "P_inf", "P_inf_err", "chi", "chi_err")))
    return {k: sorted(v) for k, v in out.items()}


def scaled(points, n, f_c, nu, kappa, value, error):
    """(x, y, dy, P_s) of one size's points, sorted by x."""
    s = n ** (-kappa / DIMENSION)
    return sorted(((p[0] - f_c) * n ** (1.0 / (DIMENSION * nu)), p[value] * s, p[error] * s, p[1])
                  for p in points)


def quality(sizes, f_c, nu, kappa, value, error):
    """Houdayer-Hartmann S of the collapse of column `value` (error column `error`)."""
    curves = {n: scaled(pts, n, f_c, nu, kappa, value, error) for n, pts in sizes.items()}
    xs = {n: [c[0] for c in curve] for n, curve in curves.items()}
    total, scored = 0.0, 0
    for n, curve in curves.items():
        for x, y, dy, p_s in curve:
            if not BAND[0] <= p_s <= BAND[1]:
                continue
            sw = sx = sy = sxx = sxy = 0.0
            used = 0
            for m, other in curves.items():
                if m == n:
                    continue
                k = bisect.bisect_left(xs[m], x)
                if 0 < k < len(other):
                    for x2, y2, dy2, _ in (other[k - 1], other[k]):
                        w = 1.0 / max(dy2, 1e-300) ** 2
                        sw, sx, sy = sw + w, sx + w * x2, sy + w * y2
                        sxx, sxy = sxx + w * x2 * x2, sxy + w * x2 * y2
                        used += 1
            det = sw * sxx - sx * sx
            if used < 2 or det <= 0.0:
                continue
            slope = (sw * sxy - sx * sy) / det
            intercept = (sxx * sy - sx * sxy) / det
            master = intercept + slope * x
            var = (sxx - 2.0 * x * sx + x * x * sw) / det
            total += (y - master) ** 2 / (dy * dy + var)
            scored += 1
    return total / scored if scored else math.nan


def best_kappa(sizes, f_c, nu, value, error, lo, hi):
    """kappa minimising S: a 61-point scan of [lo, hi], then golden-section refinement."""
    grid = [lo + (hi - lo) * i / 60 for i in range(61)]
    scores = [quality(sizes, f_c, nu, k, value, error) for k in grid]
    finite = [(s, i) for i, s in enumerate(scores) if not math.isnan(s)]
    if not finite:
        return math.nan, math.nan
    i = min(finite)[1]
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, 60)]
    g = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = b - g * (b - a), a + g * (b - a)
    fc_, fd = (quality(sizes, f_c, nu, t, value, error) for t in (c, d))
    while b - a > 1e-5:
        if fc_ < fd:
            b, d, fd = d, c, fc_
            c = b - g * (b - a)
            fc_ = quality(sizes, f_c, nu, c, value, error)
        else:
            a, c, fc_ = c, d, fd
            d = a + g * (b - a)
            fd = quality(sizes, f_c, nu, d, value, error)
    k = 0.5 * (a + b)
    return k, quality(sizes, f_c, nu, k, value, error)


def number(row, key):
    try:
        return float(row.get(key, ""))
    except ValueError:
        return math.nan


def main(argv):
    tolerance = 0.002
    dirs = []
    args = iter(argv)
    for a in args:
        if a == "--tolerance":
            tolerance = float(next(args))
        else:
            dirs.append(a)
    if not dirs:
        sys.exit(__doc__)
    print("| analysis | rate | sizes | exponent | reported | recomputed | S reported | S recomputed "
          "| moved by f_c -+ err | moved by nu -+ err |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    failures = 0
    for d in dirs:
        # an analysis of fewer than three sizes fits nothing: no exponents.csv
        if not os.path.exists(os.path.join(d, "exponents.csv")):
            continue
        label = "/".join(os.path.normpath(d).split(os.sep)[-2:])
        curves = read_curves(os.path.join(d, "curves.csv"))
        with open(os.path.join(d, "exponents.csv")) as f:
            rows = list(csv.DictReader(f))
        for row in rows:
            rate = number(row, "rate")
            sizes = {n: pts for (r, n), pts in curves.items()
                     if math.isclose(r, rate, rel_tol=1e-9)}
            f_c, nu = number(row, "f_c"), number(row, "nu")
            f_err, nu_err = number(row, "f_c_err"), number(row, "nu_err")
            for name, value, error, sign, rng, reported_q in (
                    ("beta/nu", 2, 3, -1.0, (-1.5, 0.5), "quality_p_inf"),
                    ("gamma/nu", 4, 5, 1.0, (0.0, 3.0), "quality_chi")):
                reported = number(row, name.replace("/", "_over_"))
                kappa, s = best_kappa(sizes, f_c, nu, value, error, *rng)
                moves = []
                for fc2, nu2 in ((f_c - f_err, nu), (f_c + f_err, nu), (f_c, nu - nu_err), (f_c, nu + nu_err)):
                    moves.append(sign * best_kappa(sizes, fc2, nu2, value, error, *rng)[0])
                ok = abs(sign * kappa - reported) <= tolerance
                failures += not ok
                mark = "" if ok else " **differs**"
                print(f"| {label} | {rate:g} | {min(sizes)}-{max(sizes)} | {name} | {reported:.4f} "
                      f"| {sign * kappa:.4f}{mark} | {number(row, reported_q):.3f} | {s:.3f} "
                      f"| {moves[0]:.3f}, {moves[1]:.3f} | {moves[2]:.3f}, {moves[3]:.3f} |")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main(sys.argv[1:])
