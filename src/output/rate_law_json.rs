//! `rate_law.json`: the fitted nu(rate) law, one [`RateLaw`] (SPEC §5, §7). The one
//! writer and the one reader; summary.json and results.h5 embed the same type. Beside
//! it, `shearperc rate-law` writes the same law through the transition widths' nu
//! (`rate_law_widths.json`, [`WidthLaws`]) and the crossover with rc free
//! (`rate_law_crossover.json`, [`CrossoverLaw`]); their writers and reader are here too.

use crate::error::{Error, Result};
use crate::output::write_atomic;
use crate::reduce::scaling::crossover::CrossoverLaw;
use crate::reduce::scaling::power_law::RateLaw;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// nu(rate) from the widths of the transitions, without a collapse: the law
/// `nu - nu_RP = a x^b` fitted through each rate's width nu
/// ([`crate::reduce::scaling::width`]), once with the widths in absolute force and
/// once in units of each frame's mean contact force. gamma plays no part (a' is NaN).
#[derive(Debug, Default, Serialize)]
pub struct WidthLaws {
    /// (rate, nu, nu_err) of the absolute-force widths, by rate.
    pub force_points: Vec<(f64, f64, f64)>,
    /// The law through them, when three rates above rc have a finite nu.
    pub force: Option<RateLaw>,
    /// (rate, nu, nu_err) of the mean-force widths, by rate.
    pub mean_force_points: Vec<(f64, f64, f64)>,
    /// The law through them.
    pub mean_force: Option<RateLaw>,
}

/// Write `laws` to `path` (rate_law_widths.json) atomically (pretty JSON; NaN as null).
pub fn write_widths(path: &Path, laws: &WidthLaws) -> Result<PathBuf> {
    let json = serde_json::to_vec_pretty(laws)
        .map_err(|e| Error::Invalid(format!("rate_law_widths.json: {e}")))?;
    write_atomic(path, &json)
}

/// The two laws of a rate_law_widths.json: through the absolute-force widths and
/// through the mean-force ones, None for a law it holds as null (not fitted).
pub fn read_width_laws(path: &Path) -> Result<(Option<RateLaw>, Option<RateLaw>)> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let json: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Error::input(path, format!("not JSON: {e}")))?;
    let law = |key: &str| -> Result<Option<RateLaw>> {
        match &json[key] {
            serde_json::Value::Null => Ok(None),
            serde_json::Value::Object(o) if o.is_empty() => Ok(None),
            v => serde_json::from_value(v.clone())
                .map(Some)
                .map_err(|e| Error::input(path, format!("{key}: {e}"))),
        }
    };
    Ok((law("force")?, law("mean_force")?))
}

/// Write `law` to `path` (rate_law_crossover.json) atomically (pretty JSON).
pub fn write_crossover(path: &Path, law: &CrossoverLaw) -> Result<PathBuf> {
    let json = serde_json::to_vec_pretty(law)
        .map_err(|e| Error::Invalid(format!("rate_law_crossover.json: {e}")))?;
    write_atomic(path, &json)
}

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
