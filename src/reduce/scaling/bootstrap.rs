//! Bootstrap over resampling units (SPEC §4): whole runs when a size has several
//! realizations, else blocks of consecutive frames of its one run
//! ([`GroupCurves::resampling_units`], block length from
//! [`super::autocorrelation::block_length`]). Each size is resampled independently
//! (sizes are independent simulations); every fit is redone on every replicate and
//! the spread of the replicates is the error.

use crate::reduce::curves::{GroupCurves, ThresholdSums};
use rand::Rng;

/// The resampling units of each size of a rate group.
#[derive(Clone, Debug)]
pub struct Resampler {
    units: Vec<Vec<ThresholdSums>>,
}

impl Resampler {
    /// Units of each group (one group per size).
    pub fn new(groups: &[GroupCurves]) -> Resampler {
        Resampler {
            units: groups.iter().map(|g| g.resampling_units()).collect(),
        }
    }

    /// The original units of size `i`.
    pub fn units(&self, i: usize) -> &[ThresholdSums] {
        &self.units[i]
    }

    /// Fewest units any size has (a bootstrap over fewer than ~10 is unreliable).
    pub fn min_units(&self) -> usize {
        self.units.iter().map(Vec::len).min().unwrap_or(0)
    }

    /// One replicate: for each size, as many units as it has, drawn with replacement,
    /// collapsed into one [`ThresholdSums`] (so the replicate's curves are ratio
    /// estimators like the originals').
    pub fn replicate(&self, rng: &mut impl Rng) -> Vec<ThresholdSums> {
        self.units.iter().map(|u| draw(u, rng)).collect()
    }
}

/// `n` indices into `0..n` drawn with replacement (one bootstrap resample).
pub fn draw_indices(n: usize, rng: &mut impl Rng) -> Vec<usize> {
    (0..n).map(|_| rng.random_range(0..n)).collect()
}

/// Sum of `units.len()` units drawn with replacement.
pub fn draw(units: &[ThresholdSums], rng: &mut impl Rng) -> ThresholdSums {
    let n = units.first().map_or(0, |u| u.len());
    let mut counts = vec![0u32; units.len()];
    for i in draw_indices(units.len(), rng) {
        counts[i] += 1;
    }
    let mut total = ThresholdSums::zeros(n);
    for (u, &c) in units.iter().zip(&counts) {
        if c > 0 {
            total.add_scaled(u, c as f64);
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    #[test]
    fn replicate_keeps_unit_count_and_spread_matches_standard_error() {
        // 50 units of 10 frames; unit u has wrap_any = u % 2 * 10 (half the units span always).
        let units: Vec<ThresholdSums> = (0..50)
            .map(|u| {
                let mut s = ThresholdSums::zeros(1);
                s.frames = 10;
                s.wrap_any[0] = (u % 2) as f64 * 10.0;
                s
            })
            .collect();
        let mut rng = Pcg64::seed_from_u64(5);
        let means: Vec<f64> = (0..4000)
            .map(|_| {
                let r = draw(&units, &mut rng);
                r.wrap_any[0] / r.frames as f64
            })
            .collect();
        let (m, sd) = crate::reduce::scaling::mean_and_std(&means);
        assert!((m - 0.5).abs() < 0.01);
        let se = (0.25f64 / 50.0).sqrt();
        assert!((sd - se).abs() < 0.05 * se, "{sd} vs {se}");
    }
}
