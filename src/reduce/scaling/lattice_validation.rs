//! Square-lattice bond percolation through the whole analysis (SPEC §6): U(0,1)
//! forces on a periodic L x L lattice ([`crate::read::lattice`]), the wrapping sweep
//! ([`crate::frame::percolation::sweep`]), curve sums ([`crate::reduce::curves`]), then
//! [`super::exponents::fit_rate_group`]. Exactly known: f_c = 1/2, nu = 4/3,
//! beta/nu = 5/48, gamma/nu = 43/24, d_f = 91/48.
//!
//! Samples are independent, so each size's samples are split into `runs` runs of
//! equal length (the bootstrap resamples runs, as for several realizations).

use crate::frame::percolation::sweep_and_first_spanning;
use crate::group::GroupKey;
use crate::read::lattice::{Lattice, LatticeKind};
use crate::reduce::curves::{GroupCurves, RunSums};
use rand::SeedableRng;
use rand_pcg::Pcg64;
use rayon::prelude::*;

/// Exact 2D percolation values (SPEC §6), from [`crate::reference`].
pub mod exact {
    pub use crate::reference::random_percolation::{
        BETA_OVER_NU, D_F, F_C_SQUARE as F_C, GAMMA_OVER_NU, NU,
    };
}

/// Evenly spaced thresholds (the analysis' own grid helper).
pub use crate::frame::thresholds::linspace as linear_grid;

/// One size: `samples` independent lattices of linear size `l`, in `runs` runs, swept
/// on `thresholds`. Seeded per (seed, l, run), so it does not depend on threads.
pub fn square_lattice_group(
    l: usize,
    samples: usize,
    runs: usize,
    thresholds: &[f64],
    seed: u64,
) -> GroupCurves {
    square_lattice_group_in_blocks(l, samples, runs, None, thresholds, seed)
}

/// Like [`square_lattice_group`], each run cut into blocks of `block_frames` frames
/// (`None`: one block per run). Frames are independent, so blocks of one frame are
/// honest resampling units; the analyzer's rule
/// ([`super::autocorrelation::block_length`] of the per-frame first spanning
/// threshold) gives 1-2 frames here.
pub fn square_lattice_group_in_blocks(
    l: usize,
    samples: usize,
    runs: usize,
    block_frames: Option<usize>,
    thresholds: &[f64],
    seed: u64,
) -> GroupCurves {
    let lattice = Lattice::new(LatticeKind::Square, l);
    let runs = runs.clamp(1, samples.max(1));
    let per_run = samples / runs;
    let t = thresholds.len();
    let run_sums: Vec<RunSums> = (0..runs)
        .into_par_iter()
        .map(|r| {
            let mut rng = Pcg64::seed_from_u64(
                seed ^ ((l as u64) << 32) ^ (r as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
            );
            let (frames, first_spanning): (Vec<_>, Vec<_>) = (0..per_run)
                .map(|_| {
                    let net = lattice.with_random_forces(&mut rng);
                    let (obs, first) = sweep_and_first_spanning(&net, thresholds);
                    (obs, first.map(|(f, _)| f))
                })
                .unzip();
            let block = block_frames.unwrap_or(per_run).clamp(1, per_run.max(1));
            RunSums::from_frames(format!("square L={l} run {r}"), &frames, block, t)
                .with_first_spanning(first_spanning)
        })
        .collect();
    GroupCurves {
        key: GroupKey {
            n_particles: l * l,
            rate: None,
            phi: None,
            kn: None,
        },
        threshold_unit: Default::default(),
        thresholds: thresholds.to_vec(),
        runs: run_sums,
    }
}

/// Pair connectedness g(r) on an L x L square lattice at threshold `f_t`: the fraction
/// of node pairs at lattice distance r along x or y (r = 1..=r_max) in the same
/// cluster, averaged over `samples` lattices; errors from the spread between samples.
/// Returns (r, g, err). (For validating [`super::eta::fit_eta`]; the granular g(r) is
/// the consumer's.)
pub fn square_lattice_pair_connectedness(
    l: usize,
    samples: usize,
    f_t: f64,
    r_max: usize,
    seed: u64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let lattice = Lattice::new(LatticeKind::Square, l);
    let per_sample: Vec<Vec<f64>> = (0..samples)
        .into_par_iter()
        .map(|s| {
            let mut rng =
                Pcg64::seed_from_u64(seed ^ (s as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
            let labels =
                crate::frame::percolation::clusters_at(&lattice.with_random_forces(&mut rng), f_t);
            (1..=r_max)
                .map(|r| {
                    let mut same = 0u64;
                    for v in 0..l {
                        for u in 0..l {
                            let i = labels.root[u + l * v];
                            same += (i == labels.root[(u + r) % l + l * v]) as u64;
                            same += (i == labels.root[u + l * ((v + r) % l)]) as u64;
                        }
                    }
                    same as f64 / (2 * l * l) as f64
                })
                .collect()
        })
        .collect();
    let r: Vec<f64> = (1..=r_max).map(|r| r as f64).collect();
    let (g, err): (Vec<f64>, Vec<f64>) = (0..r_max)
        .map(|k| {
            let (m, sd) = super::mean_and_std(&per_sample.iter().map(|v| v[k]).collect::<Vec<_>>());
            (m, sd / (samples as f64).sqrt())
        })
        .unzip();
    (r, g, err)
}

/// Generate the sizes and fit them as one group.
pub fn validate_square_lattice(
    sizes: &[usize],
    samples: usize,
    thresholds: &[f64],
    opts: &super::exponents::FitOptions,
    seed: u64,
) -> Result<super::exponents::RateGroupFit, super::ScalingError> {
    let groups: Vec<GroupCurves> = sizes
        .iter()
        .map(|&l| square_lattice_group(l, samples, 100, thresholds, seed))
        .collect();
    super::exponents::fit_rate_group(&groups, opts)
}

/// One replica's fit: the exponents row with the errors the analysis reports.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplicaFit {
    /// The replica's fitted row (values and bootstrap errors).
    pub row: super::exponents::ExponentsRow,
}

/// Are the reported error bars honest? Independent replicas of one ensemble should
/// scatter by about what each replica's error bar says (SPEC §4).
#[derive(Clone, Debug)]
pub struct ErrorBarCheck {
    /// One fit per replica that could be fitted.
    pub fits: Vec<ReplicaFit>,
    /// Replicas whose fit failed.
    pub failed: usize,
}

/// Spread of the replicas' values over the median of their reported errors, and the
/// reported errors' max / min across replicas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorBarRatio {
    /// Standard deviation of the replicas' estimates.
    pub spread: f64,
    /// Median of the errors the replicas report.
    pub median_error: f64,
    /// spread / median_error (1 when the error bars are honest).
    pub ratio: f64,
    /// Largest over smallest reported error.
    pub stability: f64,
}

impl ErrorBarCheck {
    fn ratio_of(
        &self,
        value: impl Fn(&ReplicaFit) -> f64,
        err: impl Fn(&ReplicaFit) -> f64,
    ) -> ErrorBarRatio {
        let values: Vec<f64> = self.fits.iter().map(&value).collect();
        let mut errs: Vec<f64> = self
            .fits
            .iter()
            .map(&err)
            .filter(|e| e.is_finite())
            .collect();
        errs.sort_by(f64::total_cmp);
        let spread = super::mean_and_std(&values).1;
        let median_error = match errs.len() {
            0 => f64::NAN,
            n if n % 2 == 1 => errs[n / 2],
            n => 0.5 * (errs[n / 2 - 1] + errs[n / 2]),
        };
        let stability = match (errs.first(), errs.last()) {
            (Some(&lo), Some(&hi)) if lo > 0.0 => hi / lo,
            _ => f64::INFINITY,
        };
        ErrorBarRatio {
            spread,
            median_error,
            ratio: spread / median_error,
            stability,
        }
    }

    /// The check for f_c.
    pub fn f_c(&self) -> ErrorBarRatio {
        self.ratio_of(|f| f.row.f_c, |f| f.row.f_c_err)
    }

    /// The check for nu.
    pub fn nu(&self) -> ErrorBarRatio {
        self.ratio_of(|f| f.row.nu, |f| f.row.nu_err)
    }

    /// The check for beta/nu (from the P_inf collapse).
    pub fn beta_over_nu(&self) -> ErrorBarRatio {
        self.ratio_of(|f| f.row.beta_over_nu, |f| f.row.beta_over_nu_err)
    }

    /// The check for gamma/nu (from the chi collapse).
    pub fn gamma_over_nu(&self) -> ErrorBarRatio {
        self.ratio_of(|f| f.row.gamma_over_nu, |f| f.row.gamma_over_nu_err)
    }

    /// The check for d_f (M at f_c against N).
    pub fn d_f(&self) -> ErrorBarRatio {
        self.ratio_of(|f| f.row.d_f, |f| f.row.d_f_err)
    }

    /// Every check above, named.
    pub fn all(&self) -> [(&'static str, ErrorBarRatio); 5] {
        [
            ("f_c", self.f_c()),
            ("nu", self.nu()),
            ("beta/nu", self.beta_over_nu()),
            ("gamma/nu", self.gamma_over_nu()),
            ("d_f", self.d_f()),
        ]
    }
}

/// A square-lattice ensemble for the error-bar check: per size L, `runs` runs of
/// `frames_per_run` independent frames, each run cut into blocks of `block_frames`
/// (`None`: whole runs), swept on `thresholds`.
#[derive(Clone, Copy, Debug)]
pub struct LatticeEnsemble<'a> {
    /// Linear sizes L.
    pub sizes: &'a [usize],
    /// Runs per size.
    pub runs: usize,
    /// Frames per run.
    pub frames_per_run: usize,
    /// Frames per resampling block (`None`: one block per run).
    pub block_frames: Option<usize>,
    /// Threshold grid.
    pub thresholds: &'a [f64],
}

/// Fit `replicas` independent replicas of `ensemble`. The seeds of replica k derive
/// from `seed + k`, so the replicas are independent and the check is reproducible.
pub fn replica_error_check(
    ensemble: &LatticeEnsemble,
    replicas: usize,
    opts: &super::exponents::FitOptions,
    seed: u64,
) -> ErrorBarCheck {
    let mut fits = Vec::new();
    let mut failed = 0;
    for k in 0..replicas {
        let replica_seed = seed
            .wrapping_add(k as u64)
            .wrapping_mul(0x2545_F491_4F6C_DD1D);
        let groups: Vec<GroupCurves> = ensemble
            .sizes
            .iter()
            .map(|&l| {
                square_lattice_group_in_blocks(
                    l,
                    ensemble.runs * ensemble.frames_per_run,
                    ensemble.runs,
                    ensemble.block_frames,
                    ensemble.thresholds,
                    replica_seed,
                )
            })
            .collect();
        match super::exponents::fit_rate_group(&groups, opts) {
            Ok(fit) => fits.push(ReplicaFit { row: fit.row }),
            Err(_) => failed += 1,
        }
    }
    ErrorBarCheck { fits, failed }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduce::scaling::exponents::{ExponentsRow, FitOptions};

    /// |value - exact| within 3 sigma and within `tolerance` (absolute).
    fn check(
        name: &str,
        value: f64,
        sigma: f64,
        exact: f64,
        tolerance: f64,
        three_sigma: bool,
    ) -> Result<(), String> {
        let dev = (value - exact).abs();
        let sigma_ok = !three_sigma || dev <= 3.0 * sigma;
        if sigma_ok && dev <= tolerance && sigma > 0.0 {
            Ok(())
        } else {
            Err(format!("{name} = {value} +- {sigma}, exact {exact}: deviation {dev} (tolerance {tolerance})"))
        }
    }

    fn report(row: &ExponentsRow) -> String {
        format!(
            "f_c {}+-{} nu {}+-{} beta/nu {}+-{} gamma/nu {}+-{} d_f {}+-{} S {} | at f_c: beta/nu {}+-{} gamma/nu {}+-{} | without smallest: nu {} beta/nu {} gamma/nu {} d_f {}",
            row.f_c,
            row.f_c_err,
            row.nu,
            row.nu_err,
            row.beta_over_nu,
            row.beta_over_nu_err,
            row.gamma_over_nu,
            row.gamma_over_nu_err,
            row.d_f,
            row.d_f_err,
            row.quality,
            row.beta_over_nu_at_f_c,
            row.beta_over_nu_at_f_c_err,
            row.gamma_over_nu_at_f_c,
            row.gamma_over_nu_at_f_c_err,
            row.nu_without_smallest,
            row.beta_over_nu_without_smallest,
            row.gamma_over_nu_without_smallest,
            row.d_f_without_smallest
        )
    }

    /// Checks of SPEC §6; `gamma_three_sigma` off where the chi collapse's finite-size
    /// bias is larger than the statistical error (see docs/scaling.md).
    fn assert_exact(row: &ExponentsRow, gamma_three_sigma: bool) {
        let results = [
            check("f_c", row.f_c, row.f_c_err, exact::F_C, 0.005, true),
            check(
                "f_c crossing",
                row.f_c_crossing,
                row.f_c_crossing_err,
                exact::F_C,
                0.005,
                true,
            ),
            check("nu", row.nu, row.nu_err, exact::NU, 0.05 * exact::NU, true),
            check(
                "beta/nu",
                row.beta_over_nu,
                row.beta_over_nu_err,
                exact::BETA_OVER_NU,
                0.05 * exact::BETA_OVER_NU,
                true,
            ),
            check(
                "gamma/nu",
                row.gamma_over_nu,
                row.gamma_over_nu_err,
                exact::GAMMA_OVER_NU,
                0.05 * exact::GAMMA_OVER_NU,
                gamma_three_sigma,
            ),
            check(
                "d_f",
                row.d_f,
                row.d_f_err,
                exact::D_F,
                0.05 * exact::D_F,
                true,
            ),
            check(
                "beta/nu at f_c",
                row.beta_over_nu_at_f_c,
                row.beta_over_nu_at_f_c_err,
                exact::BETA_OVER_NU,
                0.05 * exact::BETA_OVER_NU,
                true,
            ),
            check(
                "gamma/nu at f_c",
                row.gamma_over_nu_at_f_c,
                row.gamma_over_nu_at_f_c_err,
                exact::GAMMA_OVER_NU,
                0.05 * exact::GAMMA_OVER_NU,
                true,
            ),
        ];
        let failures: Vec<String> = results.into_iter().filter_map(Result::err).collect();
        assert!(
            failures.is_empty(),
            "{}\n{}",
            failures.join("\n"),
            report(row)
        );
    }

    #[test]
    fn square_lattice_l32_to_128_gives_exact_exponents() {
        let grid = linear_grid(0.3, 0.7, 801);
        let opts = FitOptions {
            bootstrap: 100,
            ..Default::default()
        };
        let fit =
            validate_square_lattice(&[32, 48, 64, 96, 128], 4000, &grid, &opts, 2026).unwrap();
        eprintln!("L 32..128: {}", report(&fit.row));
        assert_exact(&fit.row, false);
    }

    #[test]
    #[ignore = "about 40 s on 2 cores: cargo test --release -- --ignored"]
    fn square_lattice_eta_from_pair_connectedness() {
        // Printed for docs/scaling.md: windows reaching L/4 are biased low (g flattens
        // where the spanning cluster dominates); r <= L/8 is within 5% at L = 256.
        let eta_exact = 5.0 / 24.0;
        for l in [64, 128, 256] {
            let (r, g, err) = square_lattice_pair_connectedness(l, 400, exact::F_C, l / 2, 7);
            for (lo, hi) in [
                (2.0, l as f64 / 8.0),
                (4.0, l as f64 / 4.0),
                (2.0, l as f64 / 4.0),
            ] {
                let fit = crate::reduce::scaling::eta::fit_eta(&r, &g, &err, lo, hi).unwrap();
                eprintln!(
                    "L {l} window {lo}..{hi}: eta {} +- {} (exact {eta_exact})",
                    fit.eta, fit.eta_err
                );
                if l == 256 && hi == l as f64 / 8.0 {
                    assert!((fit.eta - eta_exact).abs() < 0.05 * eta_exact, "{fit:?}");
                }
            }
        }
    }

    #[test]
    #[ignore = "about 6 minutes on 2 cores: cargo test --release -- --ignored"]
    fn square_lattice_l64_to_256_gives_exact_exponents() {
        let grid = linear_grid(0.3, 0.7, 801);
        let opts = FitOptions {
            bootstrap: 100,
            ..Default::default()
        };
        let fit =
            validate_square_lattice(&[64, 96, 128, 192, 256], 12000, &grid, &opts, 2026).unwrap();
        eprintln!("L 64..256: {}", report(&fit.row));
        assert_exact(&fit.row, true);
    }
}
