//! `exponents.csv` (and `exponents_rigid.csv`, the same schema for rigid clusters):
//! one [`ExponentsRow`] per fitted rate group (SPEC §7). The one writer and the one
//! reader of the file; the fits, the figures and REPORT.md all use them.
//!
//! Numbers in [`crate::number::fmt_plain`] (shortest round-trip, no exponent),
//! NaN (not estimated) as an empty cell.

use crate::error::{Error, Result};
use crate::number::{fmt_plain, parse_cell};
use crate::output::write_atomic;
use crate::reduce::scaling::exponents::ExponentsRow;
use std::path::{Path, PathBuf};

/// Column names of exponents.csv, in order (SPEC §7 columns first, then extras).
pub const EXPONENTS_COLUMNS: [&str; 60] = [
    "rate",
    "f_c",
    "f_c_err",
    "nu",
    "nu_err",
    "beta",
    "beta_err",
    "gamma",
    "gamma_err",
    "eta_gr",
    "eta_gr_err",
    "eta_beta",
    "eta_gamma",
    "d_f",
    "d_f_err",
    "quality",
    "beta_over_nu",
    "beta_over_nu_err",
    "gamma_over_nu",
    "gamma_over_nu_err",
    "eta_beta_err",
    "eta_gamma_err",
    "eta_df",
    "eta_df_err",
    "f_c_crossing",
    "f_c_crossing_err",
    "beta_over_nu_at_f_c",
    "beta_over_nu_at_f_c_err",
    "gamma_over_nu_at_f_c",
    "gamma_over_nu_at_f_c_err",
    "f_c_width",
    "nu_width",
    "beta_over_nu_width",
    "gamma_over_nu_width",
    "quality_p_inf",
    "quality_chi",
    "n_sizes",
    "n_min",
    "n_max",
    "resampling_units",
    "bootstrap_replicates",
    "f_c_without_smallest",
    "nu_without_smallest",
    "beta_over_nu_without_smallest",
    "gamma_over_nu_without_smallest",
    "d_f_without_smallest",
    "gamma_stauffer",
    "gamma_stauffer_err",
    "gamma_over_nu_stauffer",
    "gamma_over_nu_stauffer_err",
    "gamma_over_nu_stauffer_at_f_c",
    "gamma_over_nu_stauffer_at_f_c_err",
    "quality_chi_stauffer",
    "gamma_ns",
    "gamma_ns_err",
    "gamma_over_nu_ns",
    "gamma_over_nu_ns_err",
    "gamma_over_nu_ns_at_f_c",
    "gamma_over_nu_ns_at_f_c_err",
    "quality_chi_ns",
];

impl ExponentsRow {
    /// The row's values in [`EXPONENTS_COLUMNS`] order (counts as f64).
    pub(crate) fn values(&self) -> Vec<f64> {
        vec![
            self.rate,
            self.f_c,
            self.f_c_err,
            self.nu,
            self.nu_err,
            self.beta,
            self.beta_err,
            self.gamma,
            self.gamma_err,
            self.eta_gr,
            self.eta_gr_err,
            self.eta_beta,
            self.eta_gamma,
            self.d_f,
            self.d_f_err,
            self.quality,
            self.beta_over_nu,
            self.beta_over_nu_err,
            self.gamma_over_nu,
            self.gamma_over_nu_err,
            self.eta_beta_err,
            self.eta_gamma_err,
            self.eta_df,
            self.eta_df_err,
            self.f_c_crossing,
            self.f_c_crossing_err,
            self.beta_over_nu_at_f_c,
            self.beta_over_nu_at_f_c_err,
            self.gamma_over_nu_at_f_c,
            self.gamma_over_nu_at_f_c_err,
            self.f_c_width,
            self.nu_width,
            self.beta_over_nu_width,
            self.gamma_over_nu_width,
            self.quality_p_inf,
            self.quality_chi,
            self.n_sizes as f64,
            self.n_min as f64,
            self.n_max as f64,
            self.resampling_units as f64,
            self.bootstrap_replicates as f64,
            self.f_c_without_smallest,
            self.nu_without_smallest,
            self.beta_over_nu_without_smallest,
            self.gamma_over_nu_without_smallest,
            self.d_f_without_smallest,
            self.gamma_stauffer,
            self.gamma_stauffer_err,
            self.gamma_over_nu_stauffer,
            self.gamma_over_nu_stauffer_err,
            self.gamma_over_nu_stauffer_at_f_c,
            self.gamma_over_nu_stauffer_at_f_c_err,
            self.quality_chi_stauffer,
            self.gamma_ns,
            self.gamma_ns_err,
            self.gamma_over_nu_ns,
            self.gamma_over_nu_ns_err,
            self.gamma_over_nu_ns_at_f_c,
            self.gamma_over_nu_ns_at_f_c_err,
            self.quality_chi_ns,
        ]
    }

    /// The row from values in [`EXPONENTS_COLUMNS`] order.
    pub(crate) fn from_values(v: &[f64]) -> ExponentsRow {
        ExponentsRow {
            rate: v[0],
            f_c: v[1],
            f_c_err: v[2],
            nu: v[3],
            nu_err: v[4],
            beta: v[5],
            beta_err: v[6],
            gamma: v[7],
            gamma_err: v[8],
            eta_gr: v[9],
            eta_gr_err: v[10],
            eta_beta: v[11],
            eta_gamma: v[12],
            d_f: v[13],
            d_f_err: v[14],
            quality: v[15],
            beta_over_nu: v[16],
            beta_over_nu_err: v[17],
            gamma_over_nu: v[18],
            gamma_over_nu_err: v[19],
            eta_beta_err: v[20],
            eta_gamma_err: v[21],
            eta_df: v[22],
            eta_df_err: v[23],
            f_c_crossing: v[24],
            f_c_crossing_err: v[25],
            beta_over_nu_at_f_c: v[26],
            beta_over_nu_at_f_c_err: v[27],
            gamma_over_nu_at_f_c: v[28],
            gamma_over_nu_at_f_c_err: v[29],
            f_c_width: v[30],
            nu_width: v[31],
            beta_over_nu_width: v[32],
            gamma_over_nu_width: v[33],
            quality_p_inf: v[34],
            quality_chi: v[35],
            n_sizes: v[36] as usize,
            n_min: v[37] as usize,
            n_max: v[38] as usize,
            resampling_units: v[39] as usize,
            bootstrap_replicates: v[40] as usize,
            f_c_without_smallest: v[41],
            nu_without_smallest: v[42],
            beta_over_nu_without_smallest: v[43],
            gamma_over_nu_without_smallest: v[44],
            d_f_without_smallest: v[45],
            gamma_stauffer: v[46],
            gamma_stauffer_err: v[47],
            gamma_over_nu_stauffer: v[48],
            gamma_over_nu_stauffer_err: v[49],
            gamma_over_nu_stauffer_at_f_c: v[50],
            gamma_over_nu_stauffer_at_f_c_err: v[51],
            quality_chi_stauffer: v[52],
            gamma_ns: v[53],
            gamma_ns_err: v[54],
            gamma_over_nu_ns: v[55],
            gamma_over_nu_ns_err: v[56],
            gamma_over_nu_ns_at_f_c: v[57],
            gamma_over_nu_ns_at_f_c_err: v[58],
            quality_chi_ns: v[59],
        }
    }
}

/// A row with every value unknown (NaN) and every count 0.
impl Default for ExponentsRow {
    fn default() -> Self {
        ExponentsRow::from_values(&[f64::NAN; EXPONENTS_COLUMNS.len()])
    }
}

/// The text of the file: a header, then one line per row.
pub fn to_text(rows: &[ExponentsRow]) -> String {
    let mut out = EXPONENTS_COLUMNS.join(",");
    out.push('\n');
    for r in rows {
        let fields: Vec<String> = r.values().into_iter().map(fmt_plain).collect();
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

/// Write `rows` to `path` atomically.
pub fn write(path: &Path, rows: &[ExponentsRow]) -> Result<PathBuf> {
    write_atomic(path, to_text(rows).as_bytes())
}

/// Rows from the text of the file. Columns are found by header name, so extra
/// columns are ignored; a missing column, an empty cell or `nan` is NaN (0 for
/// the counts).
pub fn parse(text: &str) -> std::result::Result<Vec<ExponentsRow>, String> {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines
        .next()
        .ok_or("empty file, expected a header line")?
        .split(',')
        .map(str::trim)
        .collect();
    let index: Vec<Option<usize>> = EXPONENTS_COLUMNS
        .iter()
        .map(|c| header.iter().position(|h| h == c))
        .collect();
    lines
        .enumerate()
        .map(|(k, line)| {
            let cells: Vec<&str> = line.split(',').collect();
            let values = index
                .iter()
                .zip(EXPONENTS_COLUMNS)
                .map(|(i, name)| {
                    let cell = i.and_then(|i| cells.get(i)).copied().unwrap_or("");
                    parse_cell(cell).map_err(|_| {
                        format!("line {}: column {name}: not a number: {cell:?}", k + 2)
                    })
                })
                .collect::<std::result::Result<Vec<f64>, String>>()?;
            Ok(ExponentsRow::from_values(&values))
        })
        .collect()
}

/// Read `path`; a missing file has no rows.
pub fn read(path: &Path) -> Result<Vec<ExponentsRow>> {
    match std::fs::read_to_string(path) {
        Ok(text) => parse(&text).map_err(|m| Error::input(path, m)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
        Err(e) => Err(Error::io(path, e)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trips_every_f64_and_missing_values() {
        let mut v: Vec<f64> = (0..EXPONENTS_COLUMNS.len() as i32)
            .map(|k| (k as f64 + 0.1).sqrt() * std::f64::consts::PI.powi(k % 7 - 3))
            .collect();
        v[9] = f64::NAN;
        v[10] = f64::NAN;
        for (k, value) in v.iter_mut().enumerate().skip(36).take(5) {
            *value = (k * 3) as f64;
        }
        let row = ExponentsRow::from_values(&v);
        let text = to_text(&[row.clone(), row.clone()]);
        assert!(text.starts_with("rate,f_c,f_c_err,nu,nu_err,beta,beta_err,gamma,gamma_err,eta_gr,eta_gr_err,eta_beta,eta_gamma,d_f,d_f_err,quality,"));
        let back = parse(&text).unwrap();
        assert_eq!(back.len(), 2);
        let (a, b) = (row.values(), back[0].values());
        for (x, y) in a.iter().zip(&b) {
            assert!(
                x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
                "{x} vs {y}"
            );
        }
    }

    #[test]
    fn exponents_csv_reads_by_header_name() {
        let text =
            "rate,f_c,nu,nu_err,quality,eta_beta\n1e-4,0.0108,1.3,0.05,0.9,\n,0.02,nan,,1,0.3\n";
        let p = parse(text).unwrap();
        assert_eq!(p.len(), 2);
        assert_eq!(
            (p[0].rate, p[0].f_c, p[0].nu, p[0].nu_err),
            (1e-4, 0.0108, 1.3, 0.05)
        );
        assert!(p[0].eta_beta.is_nan() && p[0].beta.is_nan());
        assert!(p[1].rate.is_nan() && p[1].nu.is_nan());
        assert_eq!(p[1].eta_beta, 0.3);
        assert!(parse("rate\nx\n").unwrap_err().contains("line 2"));
    }

    #[test]
    fn missing_columns_are_nan() {
        let rows = parse("rate,nu\n1e-5,1.21\n").unwrap();
        assert_eq!(rows.len(), 1);
        assert_eq!((rows[0].rate, rows[0].nu), (1e-5, 1.21));
        assert!(rows[0].beta.is_nan());
        assert!(parse("rate\nx\n").unwrap_err().contains("line 2"));
    }
}
