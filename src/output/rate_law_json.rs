//! `rate_law.json`: the fitted nu(rate) law, one [`RateLaw`] (SPEC §5, §7). The one
//! writer and the one reader; summary.json and results.h5 embed the same type.

use crate::error::{Error, Result};
use crate::output::write_atomic;
use crate::reduce::scaling::power_law::RateLaw;
use std::path::{Path, PathBuf};

/// Write `law` to `path` atomically (pretty JSON; NaN as null).
pub fn write(path: &Path, law: &RateLaw) -> Result<PathBuf> {
    let json = serde_json::to_vec_pretty(law)
        .map_err(|e| Error::Invalid(format!("rate_law.json: {e}")))?;
    write_atomic(path, &json)
}

/// The law in `text`. Missing keys take [`RateLaw::default`] (NaN; the RP
/// baselines for `nu_rp`, `gamma_rp`); `a'` and `a'_err` are accepted for
/// `a_prime`, `a_prime_err`.
pub fn parse(text: &str) -> std::result::Result<RateLaw, String> {
    serde_json::from_str(text).map_err(|e| e.to_string())
}

/// Read `path`; None when the file is absent, not JSON, or lacks one of `rc`, `a`,
/// `b` (a law without them cannot be drawn or compared).
pub fn read(path: &Path) -> Option<RateLaw> {
    let text = std::fs::read_to_string(path).ok()?;
    parse(&text).ok().filter(is_complete)
}

/// Whether a law has the `rc`, `a` and `b` it needs to be drawn or compared.
pub fn is_complete(law: &RateLaw) -> bool {
    !law.rc.is_nan() && !law.a.is_nan() && !law.b.is_nan()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_style_keys_and_defaults() {
        let law = parse(
            r#"{"rc": 1e-5, "a": 0.027, "a_err": 0.004, "b": 0.73, "b_err": 0.04, "a'": 0.046, "a'_err": 0.005}"#,
        )
        .unwrap();
        assert_eq!(
            (law.a_prime, law.a_prime_err, law.nu_rp),
            (0.046, 0.005, 1.21)
        );
        assert!(law.eta_implied.is_nan());
    }

    #[test]
    fn round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let law = parse(r#"{"rc": 1e-5, "a": 0.03, "b": 0.7}"#).unwrap();
        let path = dir.path().join("rate_law.json");
        write(&path, &law).unwrap();
        let back = read(&path).unwrap();
        assert_eq!(
            serde_json::to_string(&back).unwrap(),
            serde_json::to_string(&law).unwrap()
        );
        assert!(read(&dir.path().join("absent.json")).is_none());
    }
}
