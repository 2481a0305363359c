//! How every file the tools write prints a number: one owner for float formatting.
//!
//! Two spellings, both exact (they parse back to the same f64):
//! - [`fmt_f64`], Rust's shortest round-trip `Debug` form (`1e-5`, `0.5`, `nan`,
//!   `inf`): curves.csv, per_frame.csv, the dumps the lattice tool writes, the
//!   threshold attribute of results.h5;
//! - [`fmt_plain`], the shortest round-trip `Display` form without exponents
//!   (`0.00001`), NaN as an empty cell: exponents.csv.

/// Format an f64 so that it parses back to the same value (Rust's shortest
/// round-trip representation); NaN and infinities as `nan`, `inf`, `-inf`.
pub fn fmt_f64(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        }
    } else {
        format!("{v:?}")
    }
}

/// [`fmt_f64`] of a value that may be unknown: an empty cell for None.
pub fn fmt_opt(v: Option<f64>) -> String {
    v.map(fmt_f64).unwrap_or_default()
}

/// The positional spelling of exponents.csv: shortest round-trip `Display` form
/// (no exponent notation), NaN (a value not estimated) as an empty cell.
pub fn fmt_plain(v: f64) -> String {
    if v.is_nan() {
        String::new()
    } else {
        format!("{v}")
    }
}

/// Parse a cell written by [`fmt_f64`] or [`fmt_plain`]: empty is NaN.
pub fn parse_cell(cell: &str) -> Result<f64, std::num::ParseFloatError> {
    let cell = cell.trim();
    if cell.is_empty() {
        Ok(f64::NAN)
    } else {
        cell.parse::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f64_round_trips() {
        for v in [0.1, 1.0 / 3.0, 1e-300, 123456789.12345679, -0.0, 5e-324] {
            assert_eq!(fmt_f64(v).parse::<f64>().unwrap().to_bits(), v.to_bits());
            assert_eq!(parse_cell(&fmt_plain(v)).unwrap().to_bits(), v.to_bits());
        }
        assert!(parse_cell(&fmt_plain(f64::NAN)).unwrap().is_nan());
        assert_eq!(fmt_plain(1e-5), "0.00001");
        assert_eq!(fmt_f64(1e-5), "1e-5");
    }
}
