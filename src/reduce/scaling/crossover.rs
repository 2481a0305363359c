//! The crossover of nu with the shear rate, with the crossover rate free: the paper's
//! law `nu = nu0 + a ((rate - rc) / rc)^b` above rc and `nu = nu0` below it, fitted to
//! every rate (those below rc fix nu0) with nu0, a, b and rc all free. Where the rate
//! law of [`super::power_law`] holds nu0 at rigidity percolation's 1.21 and rc at the
//! paper's 1e-5, this fit asks the data where the crossover is and what nu goes to.
//! Weighted least squares in nu's errors: (nu0, a) linear at each (rc, b), b by profile
//! at each rc, rc on a log grid refined by golden section; errors and correlations from
//! the inverse of J^T W J at the minimum (joint, all four).

use super::power_law::{golden, grid_then_golden, invert, reduced, weighted_line};
use serde::{Deserialize, Serialize};

/// The fitted crossover law.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CrossoverLaw {
    /// nu at vanishing rate (below rc).
    pub nu0: f64,
    /// Its error.
    pub nu0_err: f64,
    /// Amplitude above rc.
    pub a: f64,
    /// Its error.
    pub a_err: f64,
    /// Exponent above rc.
    pub b: f64,
    /// Its error.
    pub b_err: f64,
    /// Crossover rate.
    pub rc: f64,
    /// Its error.
    pub rc_err: f64,
    /// Correlation matrix of (nu0, a, b, rc).
    pub correlation: [[f64; 4]; 4],
    /// chi^2 at the minimum.
    pub chi2: f64,
    /// Degrees of freedom: rates minus 4.
    pub dof: usize,
    /// The rates used, with nu and its error.
    pub points: Vec<(f64, f64, f64)>,
    /// How many of them lie below the fitted rc.
    pub below_rc: usize,
}

/// Fewest rates the fit takes: four parameters and one degree of freedom.
pub const MIN_RATES: usize = 5;

/// nu0 and a of the model at fixed (rc, b), by weighted linear least squares, and chi^2.
fn linear(pts: &[(f64, f64, f64)], rc: f64, b: f64) -> Option<(f64, f64, f64)> {
    let u = |rate: f64| {
        let x = reduced(rate, rc);
        if x > 0.0 {
            x.powf(b)
        } else {
            0.0
        }
    };
    // every rate at or below rc: u = 0 throughout, a is not determined
    let scale: f64 = pts.iter().map(|&(r, _, e)| (u(r) / e).powi(2)).sum::<f64>()
        * pts.iter().map(|&(_, _, e)| 1.0 / (e * e)).sum::<f64>();
    weighted_line(pts, u, 1e-12 * scale.max(1e-300))
}

/// J^T W J of the law's parameters (nu0, a, b, rc) at the fit, over `(rate, nu,
/// nu_err)` points with weights 1/err^2; rates at or below rc depend on nu0 only.
fn information_matrix(pts: &[(f64, f64, f64)], a: f64, b: f64, rc: f64) -> Vec<Vec<f64>> {
    let mut jtj = vec![vec![0.0; 4]; 4];
    for &(rate, _, e) in pts {
        let x = reduced(rate, rc);
        let g = if x > 0.0 {
            let xb = x.powf(b);
            [
                1.0,
                xb,
                a * xb * x.ln(),
                a * b * x.powf(b - 1.0) * (-rate / (rc * rc)),
            ]
        } else {
            [1.0, 0.0, 0.0, 0.0]
        };
        let w = 1.0 / (e * e);
        for i in 0..4 {
            for j in 0..4 {
                jtj[i][j] += w * g[i] * g[j];
            }
        }
    }
    jtj
}

/// Fit the crossover law to `(rate, nu, nu_err)` points (rates > 0, errors > 0). rc is
/// searched from 1/100 of the smallest rate up to the third largest rate (at least
/// three rates above it determine a and b). None with fewer than [`MIN_RATES`] usable
/// points or a singular fit.
pub fn fit_crossover(points: &[(f64, f64, f64)]) -> Option<CrossoverLaw> {
    let mut pts: Vec<(f64, f64, f64)> = points
        .iter()
        .copied()
        .filter(|&(r, nu, e)| r > 0.0 && nu.is_finite() && e > 0.0 && e.is_finite())
        .collect();
    pts.sort_by(|p, q| p.0.total_cmp(&q.0));
    if pts.len() < MIN_RATES {
        return None;
    }
    let b_grid: Vec<f64> = (0..=100).map(|k| 0.01 + 4.99 * k as f64 / 100.0).collect();
    let best_b = |rc: f64| {
        grid_then_golden(
            &|b| linear(&pts, rc, b).map_or(f64::INFINITY, |l| l.2),
            &b_grid,
        )
    };
    let profile = |lrc: f64| {
        let rc = lrc.exp();
        linear(&pts, rc, best_b(rc)).map_or(f64::INFINITY, |l| l.2)
    };
    let (lo, hi) = ((pts[0].0 / 100.0).ln(), (0.999 * pts[pts.len() - 3].0).ln());
    let grid: Vec<f64> = (0..=80).map(|k| lo + (hi - lo) * k as f64 / 80.0).collect();
    // the profile jumps where rc crosses a rate, so the golden refinement stays
    // between the grid neighbours of the best grid point
    let k = (0..grid.len())
        .min_by(|&i, &j| profile(grid[i]).total_cmp(&profile(grid[j])))
        .unwrap_or(0);
    let lrc = golden(
        &profile,
        grid[k.saturating_sub(1)],
        grid[(k + 1).min(grid.len() - 1)],
    );
    let lrc = if profile(lrc) <= profile(grid[k]) {
        lrc
    } else {
        grid[k]
    };
    let rc = lrc.exp();
    let b = best_b(rc);
    let (nu0, a, chi2) = linear(&pts, rc, b)?;
    let jtj = information_matrix(&pts, a, b, rc);
    let cov = invert(&jtj)?;
    let se: Vec<f64> = (0..4).map(|i| cov[i][i].max(0.0).sqrt()).collect();
    let mut correlation = [[f64::NAN; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            correlation[i][j] = cov[i][j] / (se[i] * se[j]);
        }
    }
    Some(CrossoverLaw {
        nu0,
        nu0_err: se[0],
        a,
        a_err: se[1],
        b,
        b_err: se[2],
        rc,
        rc_err: se[3],
        correlation,
        chi2,
        dof: pts.len() - 4,
        below_rc: pts.iter().filter(|p| p.0 <= rc).count(),
        points: pts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduce::scaling::power_law::gaussian;
    use rand::SeedableRng;

    fn law(rate: f64, nu0: f64, a: f64, b: f64, rc: f64) -> f64 {
        let x = (rate - rc) / rc;
        nu0 + if x > 0.0 { a * x.powf(b) } else { 0.0 }
    }

    const RATES: [f64; 9] = [1e-6, 2e-6, 5e-6, 1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 5e-4];

    /// Noise-free points of a known law give it back.
    #[test]
    fn recovers_an_exact_law() {
        let (nu0, a, b, rc) = (1.21, 0.05, 0.7, 7e-6);
        let pts: Vec<_> = RATES
            .iter()
            .map(|&r| (r, law(r, nu0, a, b, rc), 0.01))
            .collect();
        let fit = fit_crossover(&pts).unwrap();
        assert!((fit.nu0 - nu0).abs() < 1e-6, "{fit:?}");
        assert!(
            (fit.a - a).abs() < 1e-4 && (fit.b - b).abs() < 1e-4,
            "{fit:?}"
        );
        assert!((fit.rc / rc - 1.0).abs() < 1e-3, "{fit:?}");
        assert!(
            fit.chi2 < 1e-8 && fit.dof == 5 && fit.below_rc == 3,
            "{fit:?}"
        );
        // correlations are correlations
        for i in 0..4 {
            assert!((fit.correlation[i][i] - 1.0).abs() < 1e-9);
            for j in 0..4 {
                assert!(fit.correlation[i][j].abs() <= 1.0 + 1e-9);
            }
        }
    }

    /// With noise, the planted parameters lie within their errors about as often as
    /// Gaussian errors promise (here: nu0 and b within 2 sigma in most of 40 trials).
    #[test]
    fn errors_cover_the_planted_law() {
        let (nu0, a, b, rc) = (1.21, 0.03, 0.73, 1e-5);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let (mut nu0_in, mut b_in, mut trials) = (0, 0, 0);
        for _ in 0..40 {
            let pts: Vec<_> = RATES
                .iter()
                .chain(&[1e-3])
                .map(|&r| (r, law(r, nu0, a, b, rc) + 0.01 * gaussian(&mut rng), 0.01))
                .collect();
            let Some(fit) = fit_crossover(&pts) else {
                continue;
            };
            trials += 1;
            nu0_in += ((fit.nu0 - nu0).abs() < 2.0 * fit.nu0_err) as usize;
            b_in += ((fit.b - b).abs() < 2.0 * fit.b_err) as usize;
        }
        assert!(trials >= 38, "{trials} fits of 40");
        // 2 sigma holds 95%; the linearised errors of a nonlinear fit are rougher
        assert!(
            nu0_in as f64 >= 0.8 * trials as f64,
            "nu0 covered {nu0_in}/{trials}"
        );
        assert!(
            b_in as f64 >= 0.7 * trials as f64,
            "b covered {b_in}/{trials}"
        );
    }

    /// Too few rates: no fit.
    #[test]
    fn needs_five_rates() {
        let pts: Vec<_> = RATES[..4]
            .iter()
            .map(|&r| (r, law(r, 1.2, 0.1, 0.7, 1e-6), 0.01))
            .collect();
        assert!(fit_crossover(&pts).is_none());
    }
}
