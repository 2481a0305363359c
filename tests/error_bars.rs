//! Are the reported error bars honest (issue 11, SPEC §4)? Ten independent replicas of
//! a small square-lattice ensemble (L = 12, 16, 24, 32; 3 runs x 60 independent frames
//! a size; thresholds lin:0.36:0.64:57): the spread of the replicas' f_c, nu, beta/nu,
//! gamma/nu and d_f must match the errors each replica reports, within [0.6, 1.6], and
//! the reported errors must be stable across replicas (max / min < 4). About a minute
//! on 2 cores.

use shearperc::reduce::scaling::exponents::FitOptions;
use shearperc::reduce::scaling::lattice_validation::{
    linear_grid, replica_error_check, ErrorBarCheck, LatticeEnsemble,
};

const SIZES: [usize; 4] = [12, 16, 24, 32];

fn check(block_frames: Option<usize>) -> ErrorBarCheck {
    let grid = linear_grid(0.36, 0.64, 57);
    let ensemble = LatticeEnsemble {
        sizes: &SIZES,
        runs: 3,
        frames_per_run: 60,
        block_frames,
        thresholds: &grid,
    };
    replica_error_check(&ensemble, 10, &FitOptions::default(), 11)
}

#[test]
fn replicas_scatter_as_their_error_bars_say() {
    // Blocks of 2 frames (what the analyzer's rule, 4 tau_int with tau_int = 1/2 for
    // independent frames, gives), pooled across the 3 runs of a size: 90 units a size.
    let c = check(Some(2));
    assert_eq!(c.failed, 0, "every replica fits");
    for (name, r) in c.all() {
        eprintln!("{name}: {r:?}");
        assert!(
            (0.6..=1.6).contains(&r.ratio),
            "{name}: replicas scatter by {} but report {} (ratio {})",
            r.spread,
            r.median_error,
            r.ratio
        );
        assert!(
            r.stability < 4.0,
            "{name}: reported errors vary {}x across replicas",
            r.stability
        );
    }
}

/// What the bootstrap did before issue 11: whole runs as units (3 a size). Its error
/// bars are 2.9x (f_c) and 3.4x (nu) too small. Ignored: it only documents the old
/// behaviour (`cargo test --release --test error_bars -- --ignored`).
#[test]
#[ignore]
fn whole_runs_as_units_understate_the_errors() {
    let c = check(None);
    let (f, n) = (c.f_c(), c.nu());
    eprintln!("f_c: {f:?}\nnu: {n:?}");
    assert!(f.ratio > 1.6 && n.ratio > 1.6);
}

/// The same check on a larger ensemble (L = 16-64, 4 runs x 250 independent frames a
/// size, 24 replicas; thresholds lin:0.40:0.60:81), where 24 replicas pin the ratio to
/// about +-15%. Measured: f_c 0.96, nu 0.99, beta/nu 0.85, gamma/nu 0.97, d_f 0.90. So the
/// bootstrap is honest for the amplitude exponents too when frames are independent;
/// the campaign's runs scatter more than their errors for other reasons
/// (docs/steady-state.md). Ignored: ~2 min (`cargo test --release --test error_bars --
/// --ignored`).
#[test]
#[ignore]
fn replicas_of_a_larger_lattice_ensemble_scatter_as_their_error_bars_say() {
    let grid = linear_grid(0.40, 0.60, 81);
    let ensemble = LatticeEnsemble {
        sizes: &[16, 24, 32, 48, 64],
        runs: 4,
        frames_per_run: 250,
        block_frames: Some(2),
        thresholds: &grid,
    };
    let c = replica_error_check(&ensemble, 24, &FitOptions::default(), 11);
    assert_eq!(c.failed, 0, "every replica fits");
    for (name, r) in c.all() {
        eprintln!("{name}: {r:?}");
        assert!((0.6..=1.6).contains(&r.ratio), "{name}: {r:?}");
    }
}

/// Why realizations are not the resampling unit when there are four of them (issue 27.5):
/// the same small ensemble with 4 runs a size, each run one unit (what resampling whole
/// realizations gives), against blocks of 2 frames pooled over the 4 runs. With 4 units a
/// bootstrap has 35 distinct resamples and its error is biased low by sqrt(3/4) before
/// the units' own scatter; the measured ratios (printed) say how far. Ignored: it
/// documents a choice (`cargo test --release --test error_bars -- --ignored`).
#[test]
#[ignore]
fn four_whole_runs_as_units_against_blocks() {
    let grid = linear_grid(0.36, 0.64, 57);
    let run = |block_frames: Option<usize>| {
        let ensemble = LatticeEnsemble {
            sizes: &SIZES,
            runs: 4,
            frames_per_run: 60,
            block_frames,
            thresholds: &grid,
        };
        replica_error_check(&ensemble, 10, &FitOptions::default(), 11)
    };
    let (whole, blocks) = (run(None), run(Some(2)));
    for ((name, w), (_, b)) in whole.all().into_iter().zip(blocks.all()) {
        eprintln!(
            "{name}: whole runs ratio {:.2} stability {:.1}; blocks ratio {:.2} stability {:.1}",
            w.ratio, w.stability, b.ratio, b.stability
        );
    }
    // Measured (10 replicas, so each ratio is uncertain by about 20%): whole runs report
    // errors 1.3-1.9 times too small (f_c 1.29, nu 1.92, beta/nu 1.30, gamma/nu 1.33, d_f
    // 1.42) that vary 1.8-3.5x from replica to replica; blocks 0.59-1.15, varying 1.3-2.4x.
    // The realizations' slow component the blocks miss is checked on the campaign itself
    // instead (`shearperc realizations`, `shearperc systematics --realizations`).
    for ((name, w), (_, b)) in whole.all().into_iter().zip(blocks.all()) {
        assert!(
            w.ratio > 1.3 * b.ratio,
            "{name}: whole runs' errors not clearly smaller: {} against {}",
            w.ratio,
            b.ratio
        );
    }
}
