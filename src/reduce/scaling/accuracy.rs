//! Speed against error of the finite-size-scaling fits (issue 4, item 7): square-lattice
//! bond percolation (exactly known, SPEC §6; [`super::lattice_validation`]) at
//! increasing numbers of samples per size. For each number, the deviation of f_c, nu,
//! beta/nu, gamma/nu and d_f from the exact values, their bootstrap sigma, the true
//! spread over repetitions, and the CPU seconds spent (generation + sweep + fits).
//!
//! `shearperc-accuracy` is this study behind command-line arguments; its table is in
//! docs/scaling.md and `docs/accuracy_square.csv`.

use super::exponents::{fit_rate_group, FitOptions};
use super::lattice_validation::{exact, linear_grid, square_lattice_group};
use super::{mean_and_std, ScalingError};
use std::time::Instant;

/// The five estimates the study follows, in the order of every array below.
pub const NAMES: [&str; 5] = ["f_c", "nu", "beta_over_nu", "gamma_over_nu", "d_f"];

/// Their exact values on the square lattice (SPEC §6).
pub const EXACT: [f64; 5] = [
    exact::F_C,
    exact::NU,
    exact::BETA_OVER_NU,
    exact::GAMMA_OVER_NU,
    exact::D_F,
];

/// What to measure.
#[derive(Clone, Debug)]
pub struct AccuracyOptions {
    /// Linear lattice sizes L (N = L^2).
    pub sizes: Vec<usize>,
    /// Samples (independent lattices) per size; one row each.
    pub samples: Vec<usize>,
    /// Independent repetitions per row (>= 2 also gives the true spread).
    pub repeats: usize,
    /// Bootstrap replicates per fit.
    pub bootstrap: usize,
    /// The uniform threshold grid shared by all sizes: start, stop, count.
    pub grid: (f64, f64, usize),
    /// Base seed.
    pub seed: u64,
}

/// One row of the study: one number of samples per size, averaged over the repeats.
#[derive(Clone, Debug)]
pub struct AccuracyRow {
    /// Samples per size.
    pub samples: usize,
    /// Repetitions averaged.
    pub repeats: usize,
    /// Mean CPU seconds (user + system, all threads) of one repetition.
    pub cpu_seconds: f64,
    /// Mean wall seconds of one repetition.
    pub wall_seconds: f64,
    /// Mean deviation from the exact value, per estimate ([`NAMES`]).
    pub deviation: [f64; 5],
    /// Mean bootstrap sigma, per estimate.
    pub sigma: [f64; 5],
    /// Sample sd of the estimates over the repeats (NaN with one repeat).
    pub spread: [f64; 5],
}

/// CPU seconds (user + system, all threads) of this process so far, from
/// `getrusage` (microseconds; the study's rows and `benches/analyze.rs` both time
/// with it).
pub fn process_cpu_seconds() -> f64 {
    // SAFETY: rusage is plain data, and getrusage writes into the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: as above; RUSAGE_SELF is always a valid target.
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } != 0 {
        return f64::NAN;
    }
    let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    seconds(u.ru_utime) + seconds(u.ru_stime)
}

/// One repetition: every size at `samples` samples, fitted.
struct Trial {
    cpu: f64,
    wall: f64,
    values: [f64; 5],
    errors: [f64; 5],
}

fn trial(
    opts: &AccuracyOptions,
    grid: &[f64],
    samples: usize,
    repeat: usize,
) -> Result<Trial, ScalingError> {
    let (c0, t0) = (process_cpu_seconds(), Instant::now());
    let seed = opts
        .seed
        .wrapping_add(1000 * repeat as u64)
        .wrapping_add(samples as u64);
    let groups: Vec<_> = opts
        .sizes
        .iter()
        .map(|&l| square_lattice_group(l, samples, 100, grid, seed))
        .collect();
    let fit = fit_rate_group(
        &groups,
        &FitOptions {
            bootstrap: opts.bootstrap,
            seed,
            ..Default::default()
        },
    )?;
    let row = fit.row;
    Ok(Trial {
        cpu: process_cpu_seconds() - c0,
        wall: t0.elapsed().as_secs_f64(),
        values: [
            row.f_c,
            row.nu,
            row.beta_over_nu,
            row.gamma_over_nu,
            row.d_f,
        ],
        errors: [
            row.f_c_err,
            row.nu_err,
            row.beta_over_nu_err,
            row.gamma_over_nu_err,
            row.d_f_err,
        ],
    })
}

/// Runs the study, handing each row to `on_row` as soon as it is measured (the rows
/// take seconds to minutes each), and returns them all. An error of `on_row` (a row
/// that could not be written) stops the study there and is returned.
pub fn accuracy_study<E: From<ScalingError>>(
    opts: &AccuracyOptions,
    mut on_row: impl FnMut(&AccuracyRow) -> Result<(), E>,
) -> Result<Vec<AccuracyRow>, E> {
    let grid = linear_grid(opts.grid.0, opts.grid.1, opts.grid.2);
    let mut rows = Vec::with_capacity(opts.samples.len());
    for &samples in &opts.samples {
        let trials: Vec<Trial> = (0..opts.repeats)
            .map(|r| trial(opts, &grid, samples, r))
            .collect::<Result<_, _>>()?;
        let mean =
            |f: &dyn Fn(&Trial) -> f64| mean_and_std(&trials.iter().map(f).collect::<Vec<_>>());
        let mut row = AccuracyRow {
            samples,
            repeats: opts.repeats,
            cpu_seconds: mean(&|t| t.cpu).0,
            wall_seconds: mean(&|t| t.wall).0,
            deviation: [f64::NAN; 5],
            sigma: [f64::NAN; 5],
            spread: [f64::NAN; 5],
        };
        for (k, exact_value) in EXACT.iter().enumerate() {
            (row.deviation[k], row.spread[k]) = mean(&|t| t.values[k] - exact_value);
            row.sigma[k] = mean(&|t| t.errors[k]).0;
        }
        on_row(&row)?;
        rows.push(row);
    }
    Ok(rows)
}

/// The header of `accuracy_square.csv`.
pub fn csv_header() -> String {
    let mut header = vec![
        "sizes".to_string(),
        "samples".into(),
        "repeats".into(),
        "cpu_s".into(),
        "wall_s".into(),
    ];
    for n in NAMES {
        for s in ["dev", "sigma_boot", "spread"] {
            header.push(format!("{n}_{s}"));
        }
    }
    header.join(",")
}

impl AccuracyRow {
    /// The row's line of `accuracy_square.csv` (`sizes` as the label of the sizes,
    /// space-separated); numbers shortest round-trip, an undefined spread empty.
    pub fn csv_line(&self, sizes: &str) -> String {
        let mut fields = vec![
            sizes.to_string(),
            self.samples.to_string(),
            self.repeats.to_string(),
            format!("{}", self.cpu_seconds),
            format!("{}", self.wall_seconds),
        ];
        for k in 0..NAMES.len() {
            fields.push(format!("{}", self.deviation[k]));
            fields.push(format!("{}", self.sigma[k]));
            fields.push(if self.spread[k].is_nan() {
                String::new()
            } else {
                format!("{}", self.spread[k])
            });
        }
        fields.join(",")
    }

    /// The row of the Markdown table [`MARKDOWN_HEADER`] heads.
    pub fn markdown_line(&self) -> String {
        let (dev, sigma) = (&self.deviation, &self.sigma);
        format!(
            "| {} | {:.1} | {:.1} | {:+.5} | {:.5} | {:+.4} | {:.4} | {:+.2} | {:.4}({:.4}) | {:.4}({:.4}) | {:.4}({:.4}) |",
            self.samples,
            self.cpu_seconds,
            self.wall_seconds,
            dev[0],
            sigma[0],
            dev[1],
            sigma[1],
            100.0 * dev[1] / exact::NU,
            dev[2] + EXACT[2],
            sigma[2],
            dev[3] + EXACT[3],
            sigma[3],
            dev[4] + EXACT[4],
            sigma[4],
        )
    }
}

/// The head of the Markdown table the rows print.
pub const MARKDOWN_HEADER: &str = "| samples/size | CPU s | wall s | f_c - 1/2 | sigma(f_c) | nu - 4/3 | sigma(nu) | nu dev % | beta/nu | gamma/nu | d_f |\n|---|---|---|---|---|---|---|---|---|---|---|";

#[cfg(test)]
mod tests {
    use super::*;

    /// Two repeats of a tiny study: the deviations are the estimates minus the exact
    /// values, so adding EXACT back gives numbers near them, and the spread is defined.
    #[test]
    fn a_tiny_study_measures_deviation_and_spread() {
        let opts = AccuracyOptions {
            sizes: vec![8, 12, 16],
            samples: vec![40],
            repeats: 2,
            bootstrap: 10,
            grid: (0.3, 0.7, 41),
            seed: 3,
        };
        let mut seen = 0;
        let rows = accuracy_study(&opts, |_| {
            seen += 1;
            Ok::<(), ScalingError>(())
        })
        .unwrap();
        assert_eq!((rows.len(), seen), (1, 1));
        // a row that cannot be written stops the study with that error
        let two = AccuracyOptions {
            samples: vec![20, 40],
            ..opts.clone()
        };
        let mut calls = 0;
        let stopped = accuracy_study(&two, |_| {
            calls += 1;
            Err::<(), ScalingError>(ScalingError::Inconsistent("disk full".into()))
        });
        assert!(stopped.is_err());
        assert_eq!(calls, 1, "the study went on after its row failed");
        let row = &rows[0];
        assert!(
            (row.deviation[0]).abs() < 0.05,
            "f_c off by {}",
            row.deviation[0]
        );
        assert!(row.spread.iter().all(|s| s.is_finite() && *s >= 0.0));
        assert!(row.sigma[0] > 0.0);
        let line = row.csv_line("8 12 16");
        assert_eq!(line.split(',').count(), csv_header().split(',').count());
        assert!(row.markdown_line().starts_with("| 40 | "));
    }
}
