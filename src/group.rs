//! Ensembles: the key that makes runs realizations of one system (N, rate, phi, Kn),
//! and the one rule for when two rates (or parameters) are the same.

use serde::{Deserialize, Serialize};

/// The key of an ensemble: runs with equal keys are realizations of one system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroupKey {
    /// Number of particles N.
    pub n_particles: usize,
    /// Shear rate in 1/tau0, when known (from run.json).
    pub rate: Option<f64>,
    /// Packing fraction, when known.
    pub phi: Option<f64>,
    /// Normal stiffness Kn, when known.
    pub kn: Option<f64>,
}

impl GroupKey {
    /// Keys compare equal when N matches exactly and the floats agree to 1e-9 relative.
    pub fn same_group(&self, other: &GroupKey) -> bool {
        self.n_particles == other.n_particles && self.same_rate_group(other)
    }

    /// Keys of one rate group: equal but for N (rate, phi and Kn agree to 1e-9
    /// relative); the sizes of a finite-size-scaling fit.
    pub fn same_rate_group(&self, other: &GroupKey) -> bool {
        agree(self.rate, other.rate) && agree(self.phi, other.phi) && agree(self.kn, other.kn)
    }
}

/// Partition `items` into rate groups by their keys ([`GroupKey::same_rate_group`]), in
/// order of first appearance: the sizes a finite-size-scaling fit takes together.
pub fn by_rate_group<T>(items: &[T], key: impl Fn(&T) -> &GroupKey) -> Vec<Vec<&T>> {
    let mut out: Vec<Vec<&T>> = Vec::new();
    for item in items {
        match out
            .iter_mut()
            .find(|rg| key(rg[0]).same_rate_group(key(item)))
        {
            Some(rg) => rg.push(item),
            None => out.push(vec![item]),
        }
    }
    out
}

/// Two shear rates are one rate when both are unknown or they agree to 1e-9 relative.
/// NaN, how the CSV rows and figures spell an unknown rate, counts as unknown.
pub fn same_rate(a: Option<f64>, b: Option<f64>) -> bool {
    agree(a, b)
}

/// Two parameters of a run (rate, phi, Kn) agree: both unknown (None or NaN), or
/// equal to 1e-9 relative.
fn agree(a: Option<f64>, b: Option<f64>) -> bool {
    match (a.filter(|x| !x.is_nan()), b.filter(|x| !x.is_nan())) {
        (None, None) => true,
        (Some(x), Some(y)) => (x - y).abs() <= 1e-9 * x.abs().max(y.abs()),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_agree_to_1e9_relative_and_unknown_equals_unknown() {
        assert!(same_rate(Some(1e-3), Some(1e-3 * (1.0 + 5e-10))));
        assert!(!same_rate(Some(1e-3), Some(1.0001e-3)));
        assert!(same_rate(None, None));
        assert!(same_rate(Some(f64::NAN), None));
        assert!(same_rate(Some(f64::NAN), Some(f64::NAN)));
        assert!(!same_rate(Some(f64::NAN), Some(1e-3)));
        assert!(!same_rate(None, Some(1e-3)));
    }
}
