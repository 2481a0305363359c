//! realizations.md: the error bars of the fits against the spread of independent
//! realizations (`shearperc realizations`), the section the campaign report includes.
//!
//! One row per threshold unit, rate and quantity: the single-realization values, their
//! sample standard deviation sd beside the median reported error, chi^2/dof about the
//! weighted mean beside its 5-95% range ([`crate::reduce::realizations`]), and the error
//! of the pooled fit (all realizations in one analysis over the same sizes) beside
//! sd / sqrt(R), what the error of the mean of R such fits is.

use crate::error::Result;
use crate::number::{fmt_decimals, fmt_general};
use crate::output::write_atomic;
use crate::reduce::realizations::{chi2_per_dof_range, Spread};
use crate::reduce::scaling::exponents::ExponentsRow;
use std::path::{Path, PathBuf};

/// The single-realization fits of one rate in one threshold unit, and the pooled fit.
#[derive(Clone, Debug)]
pub struct RealizationFits {
    /// The threshold unit (`force`, `mean-force`, `rank`).
    pub unit: String,
    /// The shear rate, 1/tau0.
    pub rate: f64,
    /// The sizes N every realization was fitted over, ascending.
    pub sizes: Vec<u64>,
    /// Each realization's fit (the first row of its exponents.csv), in name order.
    pub fits: Vec<ExponentsRow>,
    /// The fit of all realizations together over the same sizes, when it fitted.
    pub pooled: Option<ExponentsRow>,
}

/// A fitted quantity: its exponents.csv name, value and error, and the decimals shown.
type Quantity = (&'static str, fn(&ExponentsRow) -> (f64, f64), usize);

/// The quantities of the table, in its order.
const QUANTITIES: [Quantity; 6] = [
    ("f_c", |r| (r.f_c, r.f_c_err), 5),
    ("nu", |r| (r.nu, r.nu_err), 3),
    ("beta_over_nu", |r| (r.beta_over_nu, r.beta_over_nu_err), 3),
    (
        "gamma_over_nu",
        |r| (r.gamma_over_nu, r.gamma_over_nu_err),
        3,
    ),
    ("d_f", |r| (r.d_f, r.d_f_err), 3),
    ("eta_gr", |r| (r.eta_gr, r.eta_gr_err), 3),
];

/// The section's lines (no trailing newline), rates in the order given; `analyses` is
/// where the single-realization analyses are (OUT/UNIT/rateR/rXX/), as the text names it.
pub fn lines(rates: &[RealizationFits], analyses: &Path) -> Vec<String> {
    let mut lines: Vec<String> = [
        "",
        "## Error bars against the spread of the realizations",
        "",
    ]
    .map(String::from)
    .to_vec();
    if rates.is_empty() {
        lines.push("No rate has two realizations over three common sizes yet.".into());
        return lines;
    }
    lines.extend(
        [
            "Each realization (its own seeds) fitted alone over the sizes every listed",
            &format!(
                "realization has ({}/UNIT/rate*/r*/). If the reported",
                analyses.display()
            ),
            "(bootstrap) errors are honest, the values scatter by about that much: sd ~ the median",
            "error and chi^2/dof inside its 5-95% range for R - 1 degrees of freedom. `pooled`:",
            "the error of the fit of all realizations together, against sd/sqrt(R).",
            "",
            "| unit | rate | sizes | R | quantity | values | sd | median error | sd / error | chi^2/dof (5-95%) | pooled error | sd/sqrt(R) |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        .map(|l| l.to_string()),
    );
    for r in rates {
        for (name, get, digits) in QUANTITIES {
            if let Some(row) = row(r, name, get, digits) {
                lines.push(row);
            }
        }
    }
    lines
}

/// One quantity's row, None when fewer than two realizations have it.
fn row(
    r: &RealizationFits,
    name: &str,
    get: fn(&ExponentsRow) -> (f64, f64),
    digits: usize,
) -> Option<String> {
    let s = Spread::of(r.fits.iter().map(get))?;
    let shown: Vec<String> = s.values.iter().map(|v| fmt_decimals(*v, digits)).collect();
    let dof = s.len() - 1;
    let (lo, hi) = chi2_per_dof_range(dof).unwrap_or((f64::NAN, f64::NAN));
    let pooled_err = r.pooled.as_ref().map_or(f64::NAN, |p| get(p).1);
    let pooled = if pooled_err.is_finite() {
        fmt_decimals(pooled_err, digits)
    } else {
        "–".into()
    };
    let sizes = match (r.sizes.first(), r.sizes.last()) {
        (Some(a), Some(b)) => format!("{a}-{b} ({})", r.sizes.len()),
        _ => "–".into(),
    };
    Some(format!(
        "| {} | {} | {sizes} | {} | {name} | {} | {} | {} | {} | {} ({}-{}) | {pooled} | {} |",
        r.unit,
        fmt_general(r.rate, 6),
        s.len(),
        shown.join(", "),
        fmt_decimals(s.sd, digits),
        fmt_decimals(s.median_error, digits),
        fmt_decimals(s.ratio(), 2),
        fmt_decimals(s.chi2_per_dof, 2),
        fmt_decimals(lo, 2),
        fmt_decimals(hi, 2),
        fmt_decimals(s.error_of_mean(), digits),
    ))
}

/// Write the section to `path` atomically (one trailing newline).
pub fn write(path: &Path, rates: &[RealizationFits], analyses: &Path) -> Result<PathBuf> {
    let mut text = lines(rates, analyses).join("\n");
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fit(nu: f64, nu_err: f64) -> ExponentsRow {
        ExponentsRow {
            rate: 1e-3,
            nu,
            nu_err,
            ..ExponentsRow::default()
        }
    }

    /// nu = 1, 2, 4 with errors 1, 1, 2 (the spread's own hand example): sd 1.528,
    /// median error 1, chi^2/dof 0.94 inside (0.05-3.00) for 2 degrees of freedom;
    /// the quantities no realization has are left out, and no pooled fit prints `–`.
    #[test]
    fn a_row_by_hand() {
        let rates = [RealizationFits {
            unit: "force".into(),
            rate: 1e-3,
            sizes: vec![2048, 4096, 8192],
            fits: vec![fit(1.0, 1.0), fit(2.0, 1.0), fit(4.0, 2.0)],
            pooled: None,
        }];
        let lines = lines(&rates, Path::new("out/x"));
        assert!(lines
            .iter()
            .any(|l| l == "realization has (out/x/UNIT/rate*/r*/). If the reported"));
        let rows: Vec<&String> = lines.iter().filter(|l| l.starts_with("| force")).collect();
        assert_eq!(rows.len(), 1, "{lines:?}");
        assert_eq!(
            rows[0],
            "| force | 0.001 | 2048-8192 (3) | 3 | nu | 1.000, 2.000, 4.000 | 1.528 | 1.000 | 1.53 | 0.94 (0.05-3.00) | – | 0.882 |"
        );
        assert_eq!(lines.last().map(String::as_str), Some(rows[0].as_str()));
    }

    #[test]
    fn no_rate_says_so() {
        assert_eq!(
            lines(&[], Path::new("out/x")).last().map(String::as_str),
            Some("No rate has two realizations over three common sizes yet.")
        );
    }
}
