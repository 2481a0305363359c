//! How the figures spell numbers: ticks, fixed and significant digits, value with
//! error, powers of ten.

/// Format a tick value compactly: at most `digits` significant digits, no
/// trailing zeros, scientific notation for very small or large magnitudes.
pub(crate) fn fmt_tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        // NaN or infinite: printed as such (fmt_power would hand it back here)
        return format!("{v}").replace('-', "\u{2212}");
    }
    let a = v.abs();
    if !(1e-3..1e4).contains(&a) {
        return fmt_power(v);
    }
    let s = format!("{:.4}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    if s == "-0" {
        "0".into()
    } else {
        s.replace('-', "\u{2212}")
    }
}

/// Decimals that print every tick of a linear axis over `[lo, hi]` with about
/// `n` ticks alike (plotters steps by 1, 2 or 5 times a power of ten).
pub(crate) fn tick_decimals(lo: f64, hi: f64, n: usize) -> usize {
    let raw = ((hi - lo).abs() / n.max(1) as f64).max(1e-12);
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * 10f64.powf(raw.log10().floor()))
        .find(|s| *s >= raw * 0.999)
        .unwrap_or(raw);
    (-step.log10().floor()).max(0.0) as usize
}

/// A tick label with `decimals` fixed decimals (a true minus sign).
pub(crate) fn fmt_fixed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    let zero = s
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.');
    if zero {
        s.trim_start_matches('-').to_string()
    } else {
        s.replace('-', "\u{2212}")
    }
}

/// Longest tick label of a linear axis over `[lo, hi]` printed with `decimals`.
pub(crate) fn label_chars(lo: f64, hi: f64, decimals: usize) -> usize {
    [lo, hi, (lo + hi) / 2.0]
        .iter()
        .map(|v| fmt_fixed(*v, decimals).chars().count())
        .max()
        .unwrap_or(1)
}

/// `v` with `digits` significant digits (scientific outside 1e-4..1e5).
pub(crate) fn fmt_sig(v: f64, digits: usize) -> String {
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    let s = if (1e-4..1e5).contains(&a) {
        let d = (digits as i32 - 1 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.d$}")
    } else {
        format!("{v:.*e}", digits.saturating_sub(1))
    };
    s.replace('-', "\u{2212}")
}

/// True for a finite, strictly positive value (NaN is not).
pub(crate) fn positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

/// Decimals that show an error's first significant digit (two when it is 1).
pub(crate) fn error_decimals(err: f64) -> i32 {
    let mut d = -err.log10().floor() as i32;
    if err * 10f64.powi(d) < 2.0 {
        d += 1;
    }
    d.max(0)
}

/// `1.21 ± 0.01`: value and error rounded to the error's significant digit
/// (the value alone when the error is unknown).
pub(crate) fn fmt_plus_minus(v: f64, err: f64) -> String {
    if !positive(err) {
        return fmt_tick(v);
    }
    let d = error_decimals(err) as usize;
    format!("{v:.d$} \u{00B1} {err:.d$}")
}

/// `0.027(4)`: value with its standard error in units of the last digit.
pub(crate) fn fmt_paren(v: f64, err: f64) -> String {
    if !positive(err) {
        return fmt_tick(v);
    }
    let d = error_decimals(err);
    let digits = (err * 10f64.powi(d)).round() as i64;
    format!("{v:.*}({digits})", d as usize)
}

/// Exponent of `v` when it is a power of ten (to 1e-6 relative), else None.
pub(crate) fn decade(v: f64) -> Option<i32> {
    if v <= 0.0 {
        return None;
    }
    let e = v.log10().round();
    ((v / 10f64.powf(e)) - 1.0)
        .abs()
        .lt(&1e-6)
        .then_some(e as i32)
}

pub(crate) fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '\u{207B}',
            '0' => '\u{2070}',
            '1' => '\u{00B9}',
            '2' => '\u{00B2}',
            '3' => '\u{00B3}',
            d => char::from_u32(0x2070 + d.to_digit(10).unwrap_or(0)).unwrap_or(d),
        })
        .collect()
}

/// `10⁻⁵` for powers of ten, `3×10⁻⁵` otherwise.
pub(crate) fn fmt_power(v: f64) -> String {
    if !v.is_finite() {
        return fmt_tick(v);
    }
    if let Some(e) = decade(v) {
        return format!("10{}", superscript(e));
    }
    let e = v.abs().log10().floor() as i32;
    let m = v / 10f64.powi(e);
    format!("{}\u{00D7}10{}", fmt_tick(m), superscript(e))
}

/// Tick label on a log axis: decades only (the others stay as unlabelled ticks).
pub(crate) fn fmt_log_tick(v: f64) -> String {
    decade(v).map(|_| fmt_power(v)).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A value that is not a number is printed, not recursed on (a NaN tick from an
    /// axis over NaN data overflowed the stack).
    #[test]
    fn non_finite_ticks_are_printed() {
        assert_eq!(fmt_tick(f64::NAN), "NaN");
        assert_eq!(fmt_tick(f64::NEG_INFINITY), "\u{2212}inf");
        assert_eq!(fmt_power(f64::INFINITY), "inf");
    }
    use crate::figures::style::decades_around;

    #[test]
    fn ticks_are_compact() {
        assert_eq!(fmt_tick(0.25), "0.25");
        assert_eq!(fmt_tick(2.0), "2");
        assert_eq!(fmt_tick(-0.5), "\u{2212}0.5");
        assert_eq!(fmt_power(1e-5), "10\u{207B}\u{2075}");
        assert_eq!(fmt_log_tick(3e-5), "");
        assert_eq!(decades_around(2e-6, 3e-4), (1e-6, 1e-3));
        assert_eq!(fmt_paren(0.027, 0.004), "0.027(4)");
        assert_eq!(fmt_sig(0.0108412, 4), "0.01084");
        assert_eq!(fmt_sig(0.5, 4), "0.5000");
        assert_eq!(fmt_paren(0.73, 0.04), "0.73(4)");
        assert_eq!(fmt_paren(1.21, 0.012), "1.210(12)");
        assert_eq!(fmt_plus_minus(1.2149, 0.03), "1.21 \u{00B1} 0.03");
        assert_eq!(fmt_plus_minus(0.2, f64::NAN), "0.2");
        assert_eq!(tick_decimals(0.0, 1.06, 6), 1);
        assert_eq!(fmt_fixed(-0.0001, 2), "0.00");
    }
}
