//! Integrated autocorrelation time of a per-frame series and the block length used to
//! bootstrap a group with a single run (SPEC §4: frames of one run are correlated).
//!
//! tau_int = 1/2 + sum_{t=1}^{W} rho(t), with rho the normalised autocorrelation and
//! Sokal's self-consistent window: the smallest W with W >= c tau_int(W), c = 6.
//! For independent frames tau_int = 1/2; block means of B >> tau_int frames are
//! nearly independent, with variance 2 tau_int sigma^2 / B.

/// Sokal's window constant.
const SOKAL_C: f64 = 6.0;

/// Blocks hold this many integrated autocorrelation times (a block of `4 tau_int`
/// frames is two "independent samples" long; its correlation with the next block is
/// at most ~ 1/8 for an exponential autocorrelation).
pub const BLOCK_TAUS: f64 = 4.0;

/// A bootstrap wants at least this many blocks; the block length is capped at
/// `len / MIN_BLOCKS` (then the bootstrap error is an underestimate, which the report
/// must say: see [`block_length`]).
pub const MIN_BLOCKS: usize = 10;

/// Normalised autocorrelation rho(t) for t = 0..=max_lag (rho(0) = 1); all zeros when
/// the series is constant.
pub fn autocorrelation(series: &[f64], max_lag: usize) -> Vec<f64> {
    let n = series.len();
    let max_lag = max_lag.min(n.saturating_sub(1));
    if n == 0 {
        return Vec::new();
    }
    let mean = series.iter().sum::<f64>() / n as f64;
    let dev: Vec<f64> = series.iter().map(|x| x - mean).collect();
    let c0 = dev.iter().map(|d| d * d).sum::<f64>() / n as f64;
    if c0 <= 0.0 {
        return vec![0.0; max_lag + 1];
    }
    (0..=max_lag)
        .map(|t| {
            let c: f64 = dev[..n - t]
                .iter()
                .zip(&dev[t..])
                .map(|(a, b)| a * b)
                .sum::<f64>()
                / n as f64;
            c / c0
        })
        .collect()
}

/// Integrated autocorrelation time in frames (1/2 for independent frames), with
/// Sokal's automatic window. A constant series returns 1/2.
pub fn integrated_autocorrelation_time(series: &[f64]) -> f64 {
    let n = series.len();
    if n < 2 {
        return 0.5;
    }
    let mean = series.iter().sum::<f64>() / n as f64;
    let dev: Vec<f64> = series.iter().map(|x| x - mean).collect();
    let c0 = dev.iter().map(|d| d * d).sum::<f64>();
    if c0 <= 0.0 {
        return 0.5;
    }
    // Lags are computed only up to the window (O(n W), not O(n^2)).
    let mut tau = 0.5;
    for w in 1..=n / 2 {
        tau += dev[..n - w]
            .iter()
            .zip(&dev[w..])
            .map(|(a, b)| a * b)
            .sum::<f64>()
            / c0;
        if w as f64 >= SOKAL_C * tau {
            break;
        }
    }
    tau.max(0.5)
}

/// Frames per bootstrap block for a single-run group: `ceil(BLOCK_TAUS * tau_int)` of
/// the given per-frame series (the lead passes P_s at the threshold nearest f_c, or
/// the largest cluster there), at least 1 and at most `len / MIN_BLOCKS`.
pub fn block_length(series: &[f64]) -> usize {
    let tau = integrated_autocorrelation_time(series);
    let cap = (series.len() / MIN_BLOCKS).max(1);
    ((BLOCK_TAUS * tau).ceil() as usize).clamp(1, cap)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_pcg::Pcg64;

    fn ar1(phi: f64, n: usize, seed: u64) -> Vec<f64> {
        let mut rng = Pcg64::seed_from_u64(seed);
        let mut x = 0.0;
        (0..n)
            .map(|_| {
                // Uniform noise is enough: tau_int depends only on phi.
                x = phi * x + (rng.random::<f64>() - 0.5);
                x
            })
            .collect()
    }

    #[test]
    fn recovers_tau_of_ar1() {
        for &phi in &[0.0, 0.5, 0.9] {
            let tau_exact = 0.5 * (1.0 + phi) / (1.0 - phi);
            let tau = integrated_autocorrelation_time(&ar1(phi, 200_000, 7));
            assert!(
                (tau - tau_exact).abs() < 0.08 * tau_exact + 0.03,
                "phi {phi}: {tau} vs {tau_exact}"
            );
        }
    }

    #[test]
    fn block_length_grows_with_correlation_and_is_capped() {
        let b0 = block_length(&ar1(0.0, 10_000, 1));
        let b9 = block_length(&ar1(0.9, 10_000, 1));
        assert!(b0 <= 3, "{b0}");
        assert!((30..=50).contains(&b9), "{b9}");
        assert_eq!(block_length(&ar1(0.99, 100, 1)), 10);
        assert_eq!(block_length(&[1.0; 50]), 2);
    }
}
