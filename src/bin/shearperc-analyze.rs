//! `shearperc-analyze RUNS... --out DIR`: force-network percolation curves (and,
//! with enough sizes, the scaling fits) from LAMMPS dumps. See `--help`.

#[path = "common/exit.rs"]
mod exit;
#[path = "common/memory.rs"]
mod memory;

use anyhow::Context;
use clap::Parser;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use shearperc::analyze::{analyze, AnalyzeOptions, Progress};
use shearperc::frame::correlation::CriticalOptions;
use shearperc::frame::thresholds::{parse_thresholds, MAX_THRESHOLDS};
use shearperc::read::dump::PairColumns;
use shearperc::reduce::scaling::exponents::FitOptions;
use shearperc::reduce::scaling::power_law::RateLawOptions;
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    version,
    about = "Force-network percolation of LAMMPS granular-shear dumps: curves, critical points, exponents"
)]
struct Args {
    /// Run directories (each with atoms.dump[.gz] and pairs.dump[.gz]), partial results
    /// (*.partial.h5), or trees of them.
    #[arg(required = true)]
    runs: Vec<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "analysis")]
    out: PathBuf,
    /// Force thresholds f_t: T1,T2,... or lin:START:STOP:COUNT (default: chosen around
    /// the transition from the first spanning forces of pilot frames).
    #[arg(long, allow_hyphen_values = true)]
    thresholds: Option<String>,
    /// Unit of the thresholds: force (absolute f_t in Kn d0, the paper's), mean-force
    /// (every frame's forces divided by its mean over contacts with f > 0) or rank (q,
    /// the fraction of each frame's bonds kept, the strongest first: the analogue of
    /// the bond occupation, P_s rising with it, blind to the frame's force scale). f_t in
    /// curves.csv, f_c and the figures are in this unit; partials of the other unit
    /// among the inputs are set aside.
    #[arg(long, default_value = "force")]
    threshold_unit: shearperc::frame::thresholds::ThresholdUnit,
    /// Points of the automatic threshold grid over the whole pilot range; each rate adds 30
    /// more over its largest size's transition (docs/analyze.md).
    #[arg(long, default_value_t = 64)]
    threshold_count: usize,
    /// Pilot frames per run for the automatic grid.
    #[arg(long, default_value_t = 20)]
    pilot_frames: usize,
    /// Pair-dump column roles, e.g. `id1=c_prl[1],id2=c_prl[2],force=c_pl[2]`
    /// (default: run.json's map, else columns named id1 id2 force).
    #[arg(long)]
    pair_columns: Option<String>,
    /// Analyze at most this many frames per run.
    #[arg(long)]
    max_frames: Option<usize>,
    /// Frames per resampling block for the error bars (default: automatic).
    #[arg(long)]
    block_frames: Option<usize>,
    /// Drop every run's frames at a shear strain below S (rate x dt x timestep since
    /// the shear began): the start-up transient beyond the deck's strain_discard
    /// (docs/steady-state.md; the campaign's analyses use 2). Default: keep all frames
    #[arg(long, value_name = "S")]
    discard_strain: Option<f64>,
    /// Drop every run's frames at a shear strain above S, so that every size is
    /// analyzed over the same strain window (with --discard-strain; a large system's
    /// run covers less strain than a small one's). Default: keep all frames
    #[arg(long, value_name = "S")]
    max_strain: Option<f64>,
    /// Also write per_frame.csv (one row per run, frame and threshold).
    #[arg(long)]
    per_frame: bool,
    /// Also rigid clusters (the (2,3) pebble game): rigid_P_s, rigid_P_inf, rigid_P_max,
    /// rigid_chi in curves.csv, /rigid_groups in results.h5, exponents_rigid.csv.
    #[arg(long)]
    rigidity: bool,
    /// Do not draw the figures into OUT/figures.
    #[arg(long)]
    no_figures: bool,
    /// Skip the finite-size-scaling fits (they run for rate groups with >= 3 sizes).
    #[arg(long)]
    no_fit: bool,
    /// Bootstrap replicates of the fits' error bars.
    #[arg(long, default_value_t = 200)]
    bootstrap: usize,
    /// Crossover rate rc of the nu(rate) law, 1/tau0.
    #[arg(long, default_value_t = 1e-5)]
    rc: f64,
    /// Fit rc too instead of fixing it.
    #[arg(long)]
    fit_rc: bool,
    /// Skip the critical observables (M, g(r) at f_c, the Fig. 1 snapshot).
    #[arg(long)]
    no_critical: bool,
    /// Frames per block of the g(r) pair counts and of the errors of M and g(r)
    /// (larger blocks make smaller partial results).
    #[arg(long, default_value_t = 10)]
    critical_block_frames: usize,
    /// g(r) reference particles per frame (every particle is one up to N = 512).
    #[arg(long, default_value_t = 128)]
    gr_references: usize,
    /// Radial bins of g(r).
    #[arg(long, default_value_t = 16)]
    gr_bins: usize,
    /// Do not reuse or write the per-run cache in OUT/.cache (which lets a killed
    /// analysis resume with the runs it had finished).
    #[arg(long)]
    no_cache: bool,
    /// Analyze the one run directory given into this partial result (HDF5, name
    /// ending in .partial.h5) and write nothing else; partials are inputs like run
    /// directories, and merging them gives the outputs of one analysis of all the dumps.
    #[arg(long, value_name = "FILE")]
    partial: Option<PathBuf>,
    /// Analyze incomplete runs (fewer frames than run.json plans, no DONE marker, a
    /// frame cut short) instead of failing; summary.json lists them either way and
    /// then says "complete": false.
    #[arg(long)]
    allow_incomplete: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// Most radial bins of g(r).
const MAX_GR_BINS: usize = 10_000;

/// Refuse sizes that would make no sense or exhaust the machine before anything is
/// allocated or spawned: an empty g(r), a grid or thread count far beyond any use.
fn check_limits(args: &Args) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=MAX_GR_BINS).contains(&args.gr_bins),
        "--gr-bins {}: g(r) needs between 1 and {MAX_GR_BINS} radial bins",
        args.gr_bins
    );
    anyhow::ensure!(
        (1..=MAX_THRESHOLDS).contains(&args.threshold_count),
        "--threshold-count {}: the grid needs between 1 and {MAX_THRESHOLDS} thresholds",
        args.threshold_count
    );
    if let Some(spec) = &args.pair_columns {
        PairColumns::parse(spec)?;
    }
    if let Some(t) = args.threads {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        anyhow::ensure!(
            (1..=4 * cores).contains(&t),
            "--threads {t}: this machine has {cores} cores; give between 1 and {}",
            4 * cores
        );
    }
    Ok(())
}

struct Bar(ProgressBar);

impl Progress for Bar {
    fn stage(&self, name: &str, total: Option<u64>) {
        self.0.set_message(name.to_string());
        if let Some(t) = total {
            self.0.set_length(t);
        }
    }
    fn advance(&self, n: u64) {
        self.0.inc(n);
    }
}

fn main() -> std::process::ExitCode {
    memory::keep_freed_memory();
    exit::exit_status(run(Args::parse()))
}

/// The library's options from the command line (thresholds and pair columns parsed).
fn analyze_options(args: &Args) -> anyhow::Result<AnalyzeOptions> {
    Ok(AnalyzeOptions {
        inputs: args.runs.clone(),
        out: args.out.clone(),
        thresholds: args
            .thresholds
            .as_deref()
            .map(parse_thresholds)
            .transpose()?,
        threshold_count: args.threshold_count,
        pilot_frames: args.pilot_frames,
        pair_columns: args
            .pair_columns
            .as_deref()
            .map(PairColumns::parse)
            .transpose()?,
        max_frames: args.max_frames,
        block_frames: args.block_frames,
        discard_strain: args.discard_strain,
        max_strain: args.max_strain,
        per_frame: args.per_frame,
        command: std::env::args().collect::<Vec<_>>().join(" "),
        cache: !args.no_cache,
        figures: !args.no_figures,
        rigidity: args.rigidity,
        fit: (!args.no_fit).then(|| FitOptions {
            bootstrap: args.bootstrap,
            ..FitOptions::default()
        }),
        rate_law: RateLawOptions {
            rc: args.rc,
            fit_rc: args.fit_rc,
            ..RateLawOptions::default()
        },
        critical: (!args.no_critical).then(|| CriticalOptions {
            references: args.gr_references,
            block_frames: args.critical_block_frames.max(1),
            bins: args.gr_bins,
            ..CriticalOptions::default()
        }),
        partial: args.partial.clone(),
        threshold_unit: args.threshold_unit,
        allow_incomplete: args.allow_incomplete,
    })
}

/// Analyze as `args` asks; errors go back to `main`, which prints them without a backtrace.
fn run(args: Args) -> anyhow::Result<()> {
    check_limits(&args)?;
    if let Some(t) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .context("setting up the thread pool")?;
    }
    let options = analyze_options(&args)?;
    let show = !args.quiet && std::io::stderr().is_terminal() && std::env::var_os("CI").is_none();
    let bar = ProgressBar::with_draw_target(
        None,
        if show {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        },
    );
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} {msg}: {pos} frames [{elapsed_precise}, {per_sec}]",
        )
        .expect("static template"),
    );
    let outcome = analyze(&options, &Bar(bar.clone()));
    bar.finish_and_clear();
    let outcome = outcome?;
    for w in &outcome.warnings {
        eprintln!("warning: {w}");
    }
    for n in &outcome.fits.notes {
        eprintln!("note: {n}");
    }
    let frames: usize = outcome.runs.iter().map(|r| r.frames.len()).sum();
    eprintln!(
        "{} runs, {} groups, {} frames analyzed",
        outcome.runs.len(),
        outcome.groups.len(),
        frames
    );
    for p in &outcome.written {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}
