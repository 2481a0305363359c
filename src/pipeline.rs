//! `shearperc-analyze` as a library call: runs → curves → files. The binary only
//! parses arguments and shows progress.

use crate::analysis::{self, PassOptions, RunResult, RunSummary};
use crate::critical::{self, GroupCritical, Snapshot};
use crate::curves::GroupCurves;
use crate::dump::{self, PairColumns, Run};
use crate::error::{Error, Result};
use crate::percolation;
use crate::storage::{self, fmt_f64, RunExtras};
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of one analysis.
#[derive(Clone, Debug)]
pub struct AnalyzeOptions {
    /// Run directories or trees of them.
    pub inputs: Vec<PathBuf>,
    /// Output directory (created).
    pub out: PathBuf,
    /// Threshold grid (ascending); None: chosen from pilot frames.
    pub thresholds: Option<Vec<f64>>,
    /// Points of an automatic grid.
    pub threshold_count: usize,
    /// Pilot frames per run for the automatic grid.
    pub pilot_frames: usize,
    /// Pair column roles from the command line.
    pub pair_columns: Option<PairColumns>,
    /// At most this many frames per run.
    pub max_frames: Option<usize>,
    /// Frames per resampling block (None: automatic).
    pub block_frames: Option<usize>,
    /// Write per-frame observables.
    pub per_frame: bool,
    /// The command line, for provenance.
    pub command: String,
    /// Run the scaling fits (rate groups with at least three sizes); None skips them.
    pub fit: Option<crate::scaling::exponents::FitOptions>,
    /// Options of the nu(rate) law.
    pub rate_law: crate::scaling::power_law::RateLawOptions,
    /// Also rigid clusters by the (2,3) pebble game: rigid_* columns in curves.csv,
    /// /rigid_groups in results.h5, and their fits in exponents_rigid.csv.
    pub rigidity: bool,
    /// Draw the figures into `out/figures` after the analysis.
    pub figures: bool,
    /// Cache finished runs in `out/.cache` and reuse them (resuming a killed analysis).
    pub cache: bool,
    /// The critical observables (M, g(r) at f_c, snapshot); None skips them.
    pub critical: Option<crate::critical::CriticalOptions>,
    /// Analyse the one run of the inputs into this partial result file and write
    /// nothing else ([`crate::partial`]).
    pub partial: Option<PathBuf>,
    /// Unit of the thresholds: absolute force (the paper's) or each frame's mean
    /// contact force. Partials of the other unit among the inputs are skipped.
    pub threshold_unit: crate::frame::ThresholdUnit,
}

impl Default for AnalyzeOptions {
    fn default() -> Self {
        AnalyzeOptions {
            inputs: Vec::new(),
            out: PathBuf::from("analysis"),
            thresholds: None,
            threshold_count: 64,
            pilot_frames: 20,
            pair_columns: None,
            max_frames: None,
            block_frames: None,
            per_frame: false,
            command: String::new(),
            cache: true,
            figures: true,
            rigidity: false,
            fit: Some(crate::scaling::exponents::FitOptions::default()),
            rate_law: crate::scaling::power_law::RateLawOptions::default(),
            critical: Some(crate::critical::CriticalOptions::default()),
            partial: None,
            threshold_unit: crate::frame::ThresholdUnit::Force,
        }
    }
}

/// What an analysis produced.
#[derive(Debug)]
pub struct AnalyzeOutcome {
    /// Groups of runs with their curves.
    pub groups: Vec<GroupCurves>,
    /// Per-run results.
    pub runs: Vec<RunResult>,
    /// Files written.
    pub written: Vec<PathBuf>,
    /// Warnings (also in summary.json).
    pub warnings: Vec<String>,
    /// Critical-pass results per group (same order as `groups`).
    pub critical: Vec<GroupCritical>,
    /// The scaling fits.
    pub fits: crate::fits::FitReport,
}

/// Progress callbacks (a terminal bar in the binary; nothing in tests/CI).
pub trait Progress: Sync {
    /// A new stage with an optional total of frames.
    fn stage(&self, name: &str, total: Option<u64>);
    /// `n` more frames done.
    fn advance(&self, n: u64);
}

/// No progress output.
pub struct Quiet;

impl Progress for Quiet {
    fn stage(&self, _: &str, _: Option<u64>) {}
    fn advance(&self, _: u64) {}
}

#[derive(Serialize)]
struct Summary<'a> {
    complete: bool,
    shearperc_version: &'a str,
    command: &'a str,
    threshold_source: &'a str,
    threshold_unit: &'a str,
    thresholds: &'a [f64],
    groups: Vec<GroupSummary>,
    runs: Vec<RunSummary>,
    warnings: &'a [String],
    critical: &'a [GroupCritical],
    fit_notes: &'a [String],
    exponents: Vec<&'a crate::scaling::exponents::ExponentsRow>,
    rate_law: Option<&'a crate::scaling::power_law::RateLaw>,
    seconds: f64,
    figures: Vec<String>,
    frames: usize,
    contacts: u64,
}

#[derive(Serialize)]
struct GroupSummary {
    n_particles: usize,
    rate: Option<f64>,
    phi: Option<f64>,
    kn: Option<f64>,
    runs: usize,
    frames: u64,
}

/// Frames per resampling block of a run: from the integrated autocorrelation time of
/// its per-frame first spanning force (the frame's own critical threshold, which is
/// what P_s is built from), see [`crate::scaling::autocorrelation::block_length`].
/// Frames that never span count as the smallest threshold seen.
pub fn default_block_frames(run: &RunResult) -> usize {
    let floor = run
        .first_spanning_force
        .iter()
        .flatten()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let series: Vec<f64> = run
        .first_spanning_force
        .iter()
        .map(|f| f.unwrap_or(if floor.is_finite() { floor } else { 0.0 }))
        .collect();
    crate::scaling::autocorrelation::block_length(&series)
}

/// Run the analysis and write `curves.csv`, `results.h5`, `summary.json`
/// (and `per_frame.csv` on request) into `options.out`.
pub fn analyze(options: &AnalyzeOptions, progress: &dyn Progress) -> Result<AnalyzeOutcome> {
    let start = Instant::now();
    if options.partial.is_some() {
        return write_partial(options, progress);
    }
    let mut inputs = Inputs::discover(&options.inputs)?;
    let skipped_other_unit = inputs.keep_unit(options.threshold_unit);
    if inputs.runs.is_empty() && inputs.partials.is_empty() {
        return Err(Error::Invalid(format!(
            "the inputs hold only partial results in another threshold unit than --threshold-unit {} ({skipped_other_unit} set aside)",
            options.threshold_unit.as_str()
        )));
    }
    std::fs::create_dir_all(&options.out).map_err(|e| Error::io(&options.out, e))?;
    probe_writable(&options.out)?;
    let pass = PassOptions {
        rigidity: options.rigidity,
        pair_columns: options.pair_columns.clone(),
        max_frames: options.max_frames,
        batch: 4 * rayon::current_num_threads().max(1),
        pair_counts: options.critical.clone(),
        threshold_unit: options.threshold_unit,
    };

    let (thresholds, source) = match (&options.thresholds, inputs.partials.first()) {
        (Some(t), _) if t.is_empty() => return Err(Error::Invalid("--thresholds is empty".into())),
        (Some(t), _) => (t.clone(), "given"),
        (None, Some(p)) => (p.thresholds(), "partial results"),
        (None, None) => {
            progress.stage("choosing thresholds from pilot frames", None);
            (pilot_grid(&inputs.runs, options, &pass)?, "auto")
        }
    };
    let runs = inputs.check_partials(&partial_options(options, &thresholds))?;

    progress.stage("sweeping thresholds", None);
    let advance = |n: u64| progress.advance(n);
    let cache_dir = options.out.join(".cache");
    let results: Vec<RunResult> = runs
        .par_iter()
        .map(|run| {
            let entry = options
                .cache
                .then(|| cache_entry(&cache_dir, run, &thresholds, options))
                .transpose()?;
            if let Some(path) = &entry {
                if let Some(cached) = read_cache(path) {
                    advance(cached.frames.len() as u64);
                    return Ok(RunResult::new(run, cached));
                }
            }
            let result = analysis::analyse_run(run, &thresholds, &pass, &advance)?;
            if let Some(path) = &entry {
                std::fs::create_dir_all(&cache_dir).map_err(|e| Error::io(&cache_dir, e))?;
                let json = serde_json::to_vec(&result.data)
                    .map_err(|e| Error::Invalid(format!("cache: {e}")))?;
                storage::write_atomic(path, &json)?;
            }
            Ok(result)
        })
        .collect::<Result<Vec<_>>>()?;
    // Partial results stand in for their runs; one order for every source of runs.
    let first_frames: Vec<(PathBuf, crate::frame::Frame)> = inputs
        .partials
        .iter()
        .filter_map(|p| Some((p.result.run.dir.clone(), p.first_frame.clone()?)))
        .collect();
    let mut results = results;
    results.extend(inputs.partials.into_iter().map(|p| p.result));
    results.sort_by(|a, b| a.run.dir.cmp(&b.run.dir));

    let mut warnings = Vec::new();
    if skipped_other_unit > 0 {
        warnings.push(format!(
            "{skipped_other_unit} partial result(s) in another threshold unit than {} set aside",
            options.threshold_unit.as_str()
        ));
    }
    for r in &results {
        for t in &r.truncations {
            warnings.push(format!(
                "{}:{}: truncated last frame (timestep {}) dropped: {}",
                t.path.display(),
                t.line,
                t.timestep
                    .map(|v| v.to_string())
                    .unwrap_or_else(|| "?".into()),
                t.message
            ));
        }
    }
    let block_of = |r: &RunResult| {
        options
            .block_frames
            .unwrap_or_else(|| default_block_frames(r))
    };
    let groups = analysis::group_runs(&results, &thresholds, block_of);
    // Rigid twins, index-aligned with `groups` (same runs, same blocks).
    let rigid_groups: Option<Vec<GroupCurves>> = options
        .rigidity
        .then(|| analysis::group_runs_of(&results, &thresholds, block_of, |r| &r.rigid_frames));

    // Scaling fits on the curves.
    let mut fit_report = match &options.fit {
        Some(fo) => {
            progress.stage("scaling fits", None);
            crate::fits::fit_all(&groups, fo)
        }
        None => crate::fits::FitReport::default(),
    };

    // The critical observables at f_c (M, g(r)) from the sweep's records, and the
    // Fig. 1 snapshot.
    let mut critical_results = Vec::new();
    let mut snapshot = None;
    if let Some(copts) = &options.critical {
        progress.stage("critical observables at f_c (M, g(r))", None);
        critical_results = groups
            .iter()
            .filter_map(|g| {
                let members: Vec<&RunResult> = results
                    .iter()
                    .filter(|r| r.key.same_group(&g.key))
                    .collect();
                let (f_c, source) = match fit_report.f_c_of(&g.key).filter(|f| f.is_finite()) {
                    Some(f_c) => (f_c, "fit"),
                    None => critical::median_first_spanning(&members)
                        .map(|f| (f, "median first spanning force (P_s = 1/2)"))?,
                };
                critical::group_critical(&g.key, &members, &thresholds, f_c, source, copts)
            })
            .collect();
        snapshot = snapshot_of(&results, &critical_results, &pass, &first_frames)?;
    }
    if options.fit.is_some() {
        fit_report.add_eta_from_gr(&critical_results);
        fit_report.add_rate_law(&options.rate_law);
    }

    // Files.
    let mut written = Vec::new();
    let out = &options.out;
    written.push(storage::write_atomic(
        &out.join("curves.csv"),
        storage::curves_csv(&groups, rigid_groups.as_deref()).as_bytes(),
    )?);
    written.extend(fit_report.write_files(out)?);
    if let (Some(rg), Some(fo)) = (&rigid_groups, &options.fit) {
        progress.stage("rigid scaling fits", None);
        let rigid_fits = crate::fits::fit_all(rg, fo);
        if !rigid_fits.fits.is_empty() {
            let rows: Vec<_> = rigid_fits.fits.iter().map(|f| f.row.clone()).collect();
            let mut csv = Vec::new();
            crate::scaling::exponents::write_exponents_csv(&mut csv, &rows)
                .map_err(|e| Error::io(out.join("exponents_rigid.csv"), e))?;
            written.push(storage::write_atomic(
                &out.join("exponents_rigid.csv"),
                &csv,
            )?);
        }
        fit_report
            .notes
            .extend(rigid_fits.notes.into_iter().map(|n| format!("rigid: {n}")));
    }
    if options.per_frame {
        written.push(storage::write_atomic(
            &out.join("per_frame.csv"),
            per_frame_csv(&results, &thresholds).as_bytes(),
        )?);
    }
    let extras: Vec<Vec<RunExtras>> = groups
        .iter()
        .map(|g| {
            g.runs
                .iter()
                .map(|rs| {
                    let r = results
                        .iter()
                        .find(|r| r.run.dir.display().to_string() == rs.run)
                        .expect("every grouped run has a result");
                    RunExtras {
                        timesteps: r.timesteps.clone(),
                        first_spanning_force: r
                            .first_spanning_force
                            .iter()
                            .map(|f| f.unwrap_or(f64::NAN))
                            .collect(),
                        mean_force: r.mean_force.clone(),
                        bonds: r.bonds.clone(),
                        size_histogram: r.size_histogram.clone(),
                    }
                })
                .collect()
        })
        .collect();
    let thresholds_attr = thresholds
        .iter()
        .map(|&t| fmt_f64(t))
        .collect::<Vec<_>>()
        .join(",");
    written.push(storage::write_results(
        &out.join("results.h5"),
        &groups,
        &extras,
        &[
            ("command", options.command.clone()),
            ("threshold_source", source.to_string()),
            (
                "threshold_unit",
                options.threshold_unit.as_str().to_string(),
            ),
            ("thresholds", thresholds_attr),
        ],
        |file| {
            storage::write_critical(file, &critical_results)?;
            fit_report.write_h5(file)?;
            if let Some(rg) = &rigid_groups {
                let root = file.create_group("rigid_groups")?;
                for (i, g) in rg.iter().enumerate() {
                    storage::write_group(&root, &format!("g{i:03}"), g, &[])?;
                }
            }
            if let Some(s) = &snapshot {
                storage::write_snapshot(file, s)?;
            }
            Ok(())
        },
    )?);

    let frames: usize = results.iter().map(|r| r.frames.len()).sum();
    let contacts: u64 = results
        .iter()
        .flat_map(|r| r.bonds.iter())
        .map(|&b| b as u64)
        .sum();
    let mut summary = Summary {
        complete: true,
        shearperc_version: env!("CARGO_PKG_VERSION"),
        command: &options.command,
        threshold_source: source,
        threshold_unit: options.threshold_unit.as_str(),
        thresholds: &thresholds,
        groups: groups
            .iter()
            .map(|g| GroupSummary {
                n_particles: g.key.n_particles,
                rate: g.key.rate,
                phi: g.key.phi,
                kn: g.key.kn,
                runs: g.runs.len(),
                frames: g.frames(),
            })
            .collect(),
        runs: results
            .iter()
            .map(|r| run_summary(r, block_of(r)))
            .collect(),
        warnings: &warnings,
        critical: &critical_results,
        fit_notes: &fit_report.notes,
        exponents: fit_report.fits.iter().map(|f| &f.row).collect(),
        rate_law: fit_report.rate_law.as_ref(),
        seconds: start.elapsed().as_secs_f64(),
        frames,
        contacts,
        figures: Vec::new(),
    };
    // Figures from the files just written (they are redrawable from them alone).
    let mut figure_lines = Vec::new();
    if options.figures {
        progress.stage("figures", None);
        let fit_inputs = crate::figures::FitInputs::read(out)?;
        let report = crate::figures::draw_from_results(
            &out.join("results.h5"),
            &fit_inputs,
            &out.join("figures"),
            &Default::default(),
        )?;
        figure_lines = report.lines();
        for d in &report.drawn {
            written.push(d.png.clone());
            written.push(d.svg.clone());
        }
    }
    summary.figures = figure_lines;
    let json = serde_json::to_string_pretty(&summary)
        .map_err(|e| Error::Invalid(format!("summary.json: {e}")))?;
    // summary.json last: its presence with "complete": true marks a finished analysis.
    written.push(storage::write_atomic(
        &out.join("summary.json"),
        json.as_bytes(),
    )?);
    Ok(AnalyzeOutcome {
        groups,
        runs: results,
        written,
        warnings,
        critical: critical_results,
        fits: fit_report,
    })
}

/// Fig. 1 shows one frame of the lowest-rate group whose N is closest to the
/// paper's 2048, at 0.9, 1.0 and 1.1 times that group's f_c (the paper's ratios).
fn snapshot_of(
    results: &[RunResult],
    critical: &[GroupCritical],
    pass: &PassOptions,
    first_frames: &[(PathBuf, crate::frame::Frame)],
) -> Result<Option<Snapshot>> {
    let pick = critical.iter().min_by(|a, b| {
        let ka = (
            a.key.rate.unwrap_or(0.0),
            (a.key.n_particles as f64 / 2048.0).ln().abs(),
        );
        let kb = (
            b.key.rate.unwrap_or(0.0),
            (b.key.n_particles as f64 / 2048.0).ln().abs(),
        );
        ka.partial_cmp(&kb).unwrap_or(std::cmp::Ordering::Equal)
    });
    let Some(c) = pick else { return Ok(None) };
    let Some(run) = results.iter().find(|r| r.key.same_group(&c.key)) else {
        return Ok(None);
    };
    let frame = match first_frames.iter().find(|(dir, _)| *dir == run.run.dir) {
        Some((_, frame)) => frame.clone(),
        None if first_frames.is_empty() || run.run.atoms.is_file() => {
            let mut frames = run.run.frames(pass.pair_columns.as_ref())?;
            let Some(frame) = frames.next().transpose()? else {
                return Ok(None);
            };
            frame
        }
        // A partial without its first frame (N > SNAPSHOT_MAX_N) and no dumps.
        None => return Ok(None),
    };
    Ok(Some(Snapshot::of(
        &frame,
        c.key.clone(),
        [0.9 * c.f_c, c.f_c, 1.1 * c.f_c],
        pass.threshold_unit,
    )))
}

/// The cache file of a run: a hash of everything its result depends on (the dump
/// files' paths, sizes and modification times, run.json, the grid and the options).
fn cache_entry(
    dir: &Path,
    run: &Run,
    thresholds: &[f64],
    options: &AnalyzeOptions,
) -> Result<PathBuf> {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    env!("CARGO_PKG_VERSION").hash(&mut h);
    for p in [&run.atoms, &run.pairs, &run.dir.join("run.json")] {
        p.hash(&mut h);
        if let Ok(m) = std::fs::metadata(p) {
            m.len().hash(&mut h);
            m.modified()
                .ok()
                .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
                .map(|d| d.as_nanos())
                .hash(&mut h);
        }
    }
    for t in thresholds {
        t.to_bits().hash(&mut h);
    }
    format!("{:?}", options.pair_columns).hash(&mut h);
    options.max_frames.hash(&mut h);
    options.rigidity.hash(&mut h);
    format!("{:?}", options.critical).hash(&mut h);
    options.threshold_unit.as_str().hash(&mut h);
    Ok(dir.join(format!("run-{:016x}.json", h.finish())))
}

fn read_cache(path: &Path) -> Option<analysis::RunData> {
    let bytes = std::fs::read(path).ok()?;
    serde_json::from_slice(&bytes).ok()
}

fn probe_writable(dir: &Path) -> Result<()> {
    let probe = dir.join(format!(".shearperc-write-test-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| Error::io(dir, e))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

fn pilot_grid(runs: &[Run], options: &AnalyzeOptions, pass: &PassOptions) -> Result<Vec<f64>> {
    /// Per pilot frame: the first spanning force of connected and (with --rigidity)
    /// of rigid clusters.
    struct FirstSpanning {
        rigidity: bool,
        unit: crate::frame::ThresholdUnit,
    }
    impl analysis::FrameAnalysis for FirstSpanning {
        type Output = (Option<f64>, Option<f64>);
        fn analyse(&self, frame: &crate::frame::Frame) -> Result<Self::Output> {
            let (net, _) = frame.network_in(self.unit);
            let rigid = if self.rigidity {
                crate::rigidity::bonds_to_first_rigid_span(&net).map(|k| net.bonds[k - 1].force)
            } else {
                None
            };
            Ok((percolation::first_spanning_force(&net), rigid))
        }
    }
    let pilot = PassOptions {
        max_frames: Some(options.pilot_frames.max(1)),
        ..pass.clone()
    };
    let analysis = FirstSpanning {
        rigidity: options.rigidity,
        unit: options.threshold_unit,
    };
    let per_run: Vec<Vec<(Option<f64>, Option<f64>)>> = runs
        .par_iter()
        .map(|run| {
            let mut v = Vec::new();
            analysis::for_each_frame(run, &pilot, &analysis, |_, f| v.push(f))?;
            Ok(v)
        })
        .collect::<Result<_>>()?;
    let all: Vec<(Option<f64>, Option<f64>)> = per_run.into_iter().flatten().collect();
    let connected: Vec<f64> = all.iter().filter_map(|p| p.0).collect();
    let mut grid = analysis::grid_from_first_spanning(&connected, options.threshold_count)?;
    if options.rigidity {
        // The rigid transition lies elsewhere (lower f_t); give it its own points.
        let rigid: Vec<f64> = all.iter().filter_map(|p| p.1).collect();
        if !rigid.is_empty() {
            grid.extend(analysis::grid_from_first_spanning(
                &rigid,
                options.threshold_count.div_ceil(2),
            )?);
            grid.sort_by(f64::total_cmp);
            grid.dedup();
        }
    }
    Ok(grid)
}

fn run_summary(r: &RunResult, block_frames: usize) -> RunSummary {
    let n = r.frames.len();
    RunSummary {
        run: r.run.dir.display().to_string(),
        n_particles: r.key.n_particles,
        rate: r.key.rate,
        frames: n,
        timesteps: r
            .timesteps
            .first()
            .zip(r.timesteps.last())
            .map(|(a, b)| (*a, *b)),
        mean_bonds: r.bonds.iter().map(|&b| b as f64).sum::<f64>() / n.max(1) as f64,
        mean_force: r.mean_force.iter().sum::<f64>() / n.max(1) as f64,
        block_frames,
        truncations: r.truncations.clone(),
    }
}

/// `per_frame.csv`: one row per (run, frame, threshold).
pub fn per_frame_csv(results: &[RunResult], thresholds: &[f64]) -> String {
    let mut out = String::from("run,n_particles,rate,timestep,f_t,wrap_x,wrap_y,wrap_both,largest,largest_wrap,chi_sum,first_spanning_force\n");
    for r in results {
        let run = r.run.dir.display().to_string();
        let rate = r.key.rate.map(fmt_f64).unwrap_or_default();
        for (f, obs) in r.frames.iter().enumerate() {
            let fs = r.first_spanning_force[f].map(fmt_f64).unwrap_or_default();
            for (k, &t) in thresholds.iter().enumerate() {
                out.push_str(&format!(
                    "{run},{},{rate},{},{},{},{},{},{},{},{},{fs}\n",
                    r.key.n_particles,
                    r.timesteps[f],
                    fmt_f64(t),
                    obs.wrap_x[k] as u8,
                    obs.wrap_y[k] as u8,
                    obs.wrap_both[k] as u8,
                    obs.largest[k],
                    obs.largest_wrap[k],
                    fmt_f64(obs.chi_sum[k])
                ));
            }
        }
    }
    out
}

/// The inputs of an analysis: run directories to sweep and partial results to merge.
struct Inputs {
    runs: Vec<Run>,
    partials: Vec<crate::partial::Partial>,
}

impl Inputs {
    /// Keep the partials made in `unit`; returns how many of the other unit were set
    /// aside (a run may carry one partial per unit).
    fn keep_unit(&mut self, unit: crate::frame::ThresholdUnit) -> usize {
        let before = self.partials.len();
        self.partials
            .retain(|p| p.options.threshold_unit == unit.as_str());
        before - self.partials.len()
    }

    /// Run directories and `*.partial.h5` files under `paths` (files or trees; a
    /// partial inside a run directory is found too).
    fn discover(paths: &[PathBuf]) -> Result<Inputs> {
        let mut partial_paths = Vec::new();
        let mut dirs = Vec::new();
        for p in paths {
            if p.is_file() && crate::partial::is_partial_name(p) {
                partial_paths.push(p.clone());
            } else {
                if p.is_dir() {
                    find_partials(p, &mut partial_paths)?;
                }
                dirs.push(p.clone());
            }
        }
        let runs = if dirs.is_empty() {
            Vec::new()
        } else {
            dump::discover_any(&dirs)?
        };
        partial_paths.sort();
        partial_paths.dedup();
        if runs.is_empty() && partial_paths.is_empty() {
            let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
            return Err(Error::Invalid(format!(
                "no run directories (with atoms.dump[.gz] and pairs.dump[.gz]) and no partial results (*{}) under {}",
                crate::partial::SUFFIX,
                names.join(", ")
            )));
        }
        let partials = partial_paths
            .iter()
            .map(|p| crate::partial::read(p))
            .collect::<Result<Vec<_>>>()?;
        Ok(Inputs { runs, partials })
    }

    /// Refuse partials that do not fit together or with this analysis (options, grid,
    /// a run twice), naming both files; drop the run directories that a partial
    /// inside them stands for. Returns the runs left to sweep.
    fn check_partials(&self, wanted: &crate::partial::PartialOptions) -> Result<Vec<Run>> {
        for (i, p) in self.partials.iter().enumerate() {
            if let Some(q) = self.partials[..i].iter().find(|q| q.options != p.options) {
                return Err(Error::Invalid(format!(
                    "partial results {} and {} were made with different options or thresholds ({} vs {}): remake one of them",
                    q.path.display(),
                    p.path.display(),
                    serde_json::to_string(&q.options).unwrap_or_default(),
                    serde_json::to_string(&p.options).unwrap_or_default()
                )));
            }
            if let Some(q) = self.partials[..i]
                .iter()
                .find(|q| q.identity.same_content(&p.identity))
            {
                return Err(Error::Invalid(format!(
                    "partial results {} and {} are of the same run (the same dumps): give each run once",
                    q.path.display(),
                    p.path.display()
                )));
            }
            if p.options != *wanted {
                return Err(Error::Invalid(format!(
                    "partial result {} was made with other options or thresholds than this analysis ({} vs {}): remake it, or analyse with its options",
                    p.path.display(),
                    serde_json::to_string(&p.options).unwrap_or_default(),
                    serde_json::to_string(wanted).unwrap_or_default()
                )));
            }
        }
        let mut runs = Vec::new();
        for run in &self.runs {
            let inside = self.partials.iter().find(|p| p.path.starts_with(&run.dir));
            let identity = if self.partials.is_empty() {
                None
            } else {
                Some(crate::partial::RunIdentity::of(run)?)
            };
            let twin = identity
                .as_ref()
                .and_then(|id| self.partials.iter().find(|p| p.identity.same_content(id)));
            match (inside, twin) {
                (Some(p), Some(t)) if p.path == t.path => continue,
                (_, Some(t)) => {
                    return Err(Error::Invalid(format!(
                        "run {} and partial result {} are the same run (the same dumps): give each run once",
                        run.dir.display(),
                        t.path.display()
                    )))
                }
                (Some(p), None) => {
                    return Err(Error::Invalid(format!(
                        "partial result {} lies in run {} but was made from other dumps: remake it or remove it",
                        p.path.display(),
                        run.dir.display()
                    )))
                }
                (None, None) => runs.push(run.clone()),
            }
        }
        Ok(runs)
    }
}

fn find_partials(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok()).map(|e| e.path()).collect();
    paths.sort();
    for p in paths {
        if p.is_dir() {
            find_partials(&p, out)?;
        } else if crate::partial::is_partial_name(&p) {
            out.push(p);
        }
    }
    Ok(())
}

/// What a partial's content depends on, for these options and this grid.
fn partial_options(options: &AnalyzeOptions, thresholds: &[f64]) -> crate::partial::PartialOptions {
    crate::partial::PartialOptions {
        thresholds: thresholds.iter().map(|t| t.to_bits()).collect(),
        threshold_unit: options.threshold_unit.as_str().into(),
        pair_columns: options.pair_columns.as_ref().map(|c| format!("{c:?}")),
        max_frames: options.max_frames,
        rigidity: options.rigidity,
        critical: options.critical.as_ref().map(|c| format!("{c:?}")),
    }
}

/// `--partial FILE`: sweep the one run of the inputs and write its partial result.
fn write_partial(options: &AnalyzeOptions, progress: &dyn Progress) -> Result<AnalyzeOutcome> {
    let dest = options.partial.as_ref().expect("called with --partial");
    let runs = dump::discover(&options.inputs)?;
    let [run] = &runs[..] else {
        return Err(Error::Invalid(format!(
            "--partial analyses exactly one run directory; {} found under the inputs",
            runs.len()
        )));
    };
    let thresholds = match &options.thresholds {
        Some(t) if !t.is_empty() => t.clone(),
        _ => {
            return Err(Error::Invalid(
                "--partial needs --thresholds: every partial of a group must share one grid (docs/partials.md says how to pick it)"
                    .into(),
            ))
        }
    };
    if !crate::partial::is_partial_name(dest) {
        return Err(Error::Invalid(format!(
            "--partial {}: the file name must end in {}, so that analyses find it",
            dest.display(),
            crate::partial::SUFFIX
        )));
    }
    if let Some(dir) = dest.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let pass = PassOptions {
        rigidity: options.rigidity,
        pair_columns: options.pair_columns.clone(),
        max_frames: options.max_frames,
        batch: 4 * rayon::current_num_threads().max(1),
        pair_counts: options.critical.clone(),
        threshold_unit: options.threshold_unit,
    };
    progress.stage("sweeping thresholds", None);
    let identity = crate::partial::RunIdentity::of(run)?;
    let result = analysis::analyse_run(run, &thresholds, &pass, &|n| progress.advance(n))?;
    let first_frame = if result.n_particles <= crate::partial::SNAPSHOT_MAX_N {
        run.frames(options.pair_columns.as_ref())?
            .next()
            .transpose()?
    } else {
        None
    };
    // The dumps must not have changed while they were read.
    if !crate::partial::RunIdentity::of(run)?.same_content(&identity) {
        return Err(Error::input(
            &run.dir,
            "the dumps changed while they were analysed (is the run still being written?)",
        ));
    }
    let written = crate::partial::write(
        dest,
        &result,
        &partial_options(options, &thresholds),
        &identity,
        first_frame.as_ref(),
    )?;
    Ok(AnalyzeOutcome {
        groups: Vec::new(),
        runs: vec![result],
        written: vec![written],
        warnings: Vec::new(),
        critical: Vec::new(),
        fits: crate::fits::FitReport::default(),
    })
}
