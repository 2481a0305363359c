//! How every file the tools write prints a number: one owner for float formatting.
//!
//! Two spellings, both exact (they parse back to the same f64):
//! - [`fmt_f64`], Rust's shortest round-trip `Debug` form (`1e-5`, `0.5`, `nan`,
//!   `inf`): curves.csv, per_frame.csv, the dumps the lattice tool writes, the
//!   threshold attribute of results.h5;
//! - [`fmt_plain`], the shortest round-trip `Display` form without exponents
//!   (`0.00001`), NaN as an empty cell: exponents.csv.
//!
//! And three rounded spellings of the Markdown reports, printf's (and Python's):
//! [`fmt_general`] (`%.3g`: `0.0271`, `2.5e-05`), [`fmt_scientific`] (`%.3e`:
//! `2.187e+11`) and [`fmt_short`] (the shortest digits, in exponent form below 1e-4
//! and from 1e16: `0.0004`, `1e-05`, `2.0`). Fixed decimals are Rust's `{:.N}`,
//! which rounds the exact binary value half to even as printf does.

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

/// `v` as a mantissa and a decimal exponent, from Rust's `{:e}` spelling of it.
fn mantissa_exponent(sci: &str) -> (&str, i32) {
    let (m, e) = sci.split_once('e').unwrap_or((sci, "0"));
    (m, e.parse().unwrap_or(0))
}

/// printf's exponent: a sign and at least two digits (`e-05`, `e+11`).
fn printf_exponent(e: i32) -> String {
    format!("e{}{:02}", if e < 0 { '-' } else { '+' }, e.abs())
}

/// NaN and the infinities as printf spells them.
fn non_finite(v: f64) -> Option<String> {
    if v.is_nan() {
        Some("nan".into())
    } else if v.is_infinite() {
        Some(if v > 0.0 { "inf" } else { "-inf" }.into())
    } else {
        None
    }
}

/// Trailing zeros of a decimal fraction removed, and its point if nothing is left after it.
fn trim_fraction(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// printf's `%.{significant}g`: `significant` significant digits, in fixed notation
/// when the rounded value's exponent lies in -4..significant and in exponent notation
/// otherwise, trailing zeros removed (`0.0271`, `2.5e-05`, `1.2e+03`).
pub fn fmt_general(v: f64, significant: usize) -> String {
    if let Some(s) = non_finite(v) {
        return s;
    }
    let p = significant.max(1);
    let sci = format!("{v:.*e}", p - 1);
    let (mantissa, e) = mantissa_exponent(&sci);
    if (-4..p as i32).contains(&e) {
        let decimals = (p as i32 - 1 - e) as usize;
        trim_fraction(&format!("{v:.decimals$}")).to_string()
    } else {
        format!("{}{}", trim_fraction(mantissa), printf_exponent(e))
    }
}

/// printf's `%.{decimals}e`: one digit, `decimals` decimals and a two-digit signed
/// exponent (`2.187e+11`).
pub fn fmt_scientific(v: f64, decimals: usize) -> String {
    if let Some(s) = non_finite(v) {
        return s;
    }
    let sci = format!("{v:.decimals$e}");
    let (mantissa, e) = mantissa_exponent(&sci);
    format!("{mantissa}{}", printf_exponent(e))
}

/// The shortest digits that read back as `v`, in fixed notation when its exponent
/// lies in -4..16 (with `.0` on a whole number) and in exponent notation otherwise:
/// how Python prints a float, and so how the JSON numbers of summary.json read in
/// the campaign report (`0.001`, `1e-05`).
pub fn fmt_short(v: f64) -> String {
    if let Some(s) = non_finite(v) {
        return s;
    }
    let sci = format!("{v:e}");
    let (mantissa, e) = mantissa_exponent(&sci);
    if (-4..16).contains(&e) {
        let fixed = format!("{v}");
        if fixed.contains('.') {
            fixed
        } else {
            fixed + ".0"
        }
    } else {
        format!("{mantissa}{}", printf_exponent(e))
    }
}

/// `v ± e` at a fixed number of decimals, `v` alone when the error is unknown (NaN) and
/// `–` when the value is: the cells of the campaign report's tables.
pub fn fmt_value_error(v: f64, e: f64, decimals: usize) -> String {
    if v.is_nan() {
        "–".into()
    } else if e.is_nan() {
        fmt_decimals(v, decimals)
    } else {
        format!(
            "{} ± {}",
            fmt_decimals(v, decimals),
            fmt_decimals(e, decimals)
        )
    }
}

/// `v` at `decimals` decimals, `–` when it is not known (NaN): a table cell without
/// an error.
pub fn fmt_known(v: f64, decimals: usize) -> String {
    fmt_value_error(v, f64::NAN, decimals)
}

/// `v` at `decimals` decimals (`{:.N}`, NaN and the infinities as printf spells them).
pub fn fmt_decimals(v: f64, decimals: usize) -> String {
    non_finite(v).unwrap_or_else(|| format!("{v:.decimals$}"))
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

    /// Each against what C's printf (and Python's format) prints for it.
    #[test]
    fn printf_spellings() {
        let general = [
            (0.027123, 3, "0.0271"),
            (2.5e-5, 3, "2.5e-05"),
            (1234.5, 2, "1.2e+03"),
            (0.0001, 3, "0.0001"),
            (99.96, 3, "100"),
            (999.6, 3, "1e+03"),
            (-0.5, 2, "-0.5"),
            (0.0, 3, "0"),
            (1.0, 6, "1"),
            (f64::NAN, 3, "nan"),
        ];
        for (v, p, want) in general {
            assert_eq!(fmt_general(v, p), want, "%.{p}g of {v}");
        }
        assert_eq!(fmt_scientific(2.1873e11, 3), "2.187e+11");
        assert_eq!(fmt_scientific(-1e-5, 2), "-1.00e-05");
        assert_eq!(fmt_scientific(0.0, 3), "0.000e+00");
        let short = [
            (0.001, "0.001"),
            (0.0004, "0.0004"),
            (1e-5, "1e-05"),
            (1.5e-5, "1.5e-05"),
            (2.0, "2.0"),
            (1e16, "1e+16"),
            (1e15, "1000000000000000.0"),
            (-0.0, "-0.0"),
            (0.86, "0.86"),
        ];
        assert_eq!(fmt_value_error(1.2345, 0.0321, 3), "1.234 ± 0.032");
        assert_eq!(fmt_value_error(1.2345, f64::NAN, 2), "1.23");
        assert_eq!(fmt_value_error(f64::NAN, 0.1, 2), "–");
        assert_eq!(
            (fmt_known(1.2345, 1), fmt_known(f64::NAN, 1)),
            ("1.2".into(), "–".into())
        );
        assert_eq!(fmt_decimals(f64::NAN, 2), "nan");
        for (v, want) in short {
            assert_eq!(fmt_short(v), want, "repr of {v}");
        }
    }
}
