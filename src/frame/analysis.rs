//! The analysis pipeline over runs: frames are read per run (one reader per run,
//! streaming), assembled and swept in parallel (rayon), and reduced into per-run
//! block sums and groups. Nothing is kept per frame but the small observables.

use crate::error::{Error, Result};
use crate::frame::percolation::{self, SIZE_BINS};
use crate::frame::{AssembleFrame, Frame, FrameSource};
use crate::read::dump::{PairColumns, Run, Truncation};
use crate::reduce::curves::{FrameObservables, GroupCurves, GroupKey, RunSums};
use rand::SeedableRng;
use rayon::prelude::*;

/// What one run produced: the run, its ensemble key, and the computed [`RunData`]
/// (reachable directly through `Deref`, e.g. `result.frames`).
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The run.
    pub run: Run,
    /// Its ensemble key.
    pub key: GroupKey,
    /// What the sweep computed (the part cached on disk for resuming).
    pub data: RunData,
}

impl std::ops::Deref for RunResult {
    type Target = RunData;
    fn deref(&self) -> &RunData {
        &self.data
    }
}

/// The computed part of a run's analysis, serialisable so that a finished run can be
/// cached and a killed analysis resumed.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct RunData {
    /// Particles per frame.
    pub n_particles: usize,
    /// Timesteps of the analysed frames, in order.
    pub timesteps: Vec<i64>,
    /// Observables per frame at every threshold.
    pub frames: Vec<FrameObservables>,
    /// Per frame, the force at which the network first spans (None: never).
    pub first_spanning_force: Vec<Option<f64>>,
    /// Per frame, the fraction of the frame's bonds (contacts with f > 0) kept at its
    /// first spanning force: its critical bond occupation q* (None: never spans).
    /// None for results read from partials written before it was recorded.
    #[serde(default)]
    pub first_spanning_kept: Option<Vec<Option<f64>>>,
    /// Per frame, number of bonds (contacts with force > 0).
    pub bonds: Vec<u32>,
    /// Per frame, mean force over bonds.
    pub mean_force: Vec<f64>,
    /// Truncated frames dropped at the end of the dumps.
    pub truncations: Vec<Truncation>,
    /// Per threshold, the number of clusters in each log2 size bin, summed over frames.
    pub size_histogram: Vec<[f64; SIZE_BINS]>,
    /// Rigid-cluster observables per frame (empty unless the pass asked for rigidity).
    #[serde(default)]
    pub rigid_frames: Vec<FrameObservables>,
    /// Per frame, the force at which a rigid cluster first spans (None: never), when
    /// the pass asked for rigidity. None for results read from partials written before
    /// it was recorded.
    #[serde(default)]
    pub rigid_first_spanning_force: Option<Vec<Option<f64>>>,
    /// g(r) pair counts at every threshold, in blocks of frames (None when the pass
    /// did not ask for the critical observables).
    #[serde(default)]
    pub pair_counts: Option<crate::frame::critical::RunPairCounts>,
    /// Leading frames dropped as the start-up transient (`--discard-strain`); 0 when
    /// none were. They count as written when the run's completeness is judged.
    #[serde(default)]
    pub discarded_frames: usize,
}

/// Options of a pass over runs.
#[derive(Clone, Debug, Default)]
pub struct PassOptions {
    /// Pair column roles from the command line (else run.json, else defaults).
    pub pair_columns: Option<PairColumns>,
    /// Analyse at most this many frames per run (None: all).
    pub max_frames: Option<usize>,
    /// Frames handed to the thread pool at once per run.
    pub batch: usize,
    /// Also sweep rigid clusters (the (2,3) pebble game) at every threshold.
    pub rigidity: bool,
    /// Also record the g(r) pair counts at every threshold (for the critical
    /// observables); None skips them.
    pub pair_counts: Option<crate::frame::critical::CriticalOptions>,
    /// Unit of the thresholds (and of the forces every per-frame analysis sees).
    pub threshold_unit: crate::frame::ThresholdUnit,
}

/// The per-frame part of an analysis: one frame in, plain data out. Pure, so frames
/// are analysed in parallel.
pub trait FrameAnalysis: Sync {
    /// Per-frame output.
    type Output: Send;
    /// Analyse one frame.
    fn analyse(&self, frame: &Frame) -> Result<Self::Output>;
}

/// An analysis over a stream of frames with a life cycle (MDAnalysis's
/// `AnalysisBase.run`: `_prepare`, `_single_frame`, `_conclude`): `prepare` gives
/// the per-frame part, whose outputs are `accumulate`d in frame order, and
/// `conclude` turns the accumulators into the result. It never sees how the frames
/// were read ([`FrameSource`]).
pub trait RunAnalysis {
    /// The per-frame part.
    type PerFrame: FrameAnalysis;
    /// What the analysis concludes with.
    type Output;
    /// Set up; the per-frame part to run on every frame.
    fn prepare(&mut self) -> Self::PerFrame;
    /// Take one frame's output (in frame order).
    fn accumulate(&mut self, timestep: i64, output: <Self::PerFrame as FrameAnalysis>::Output);
    /// The result, given the incomplete frames the source dropped at its end.
    fn conclude(self, truncations: Vec<Truncation>) -> Result<Self::Output>;
}

/// Run `analysis` over the frames of `source`: at most `options.max_frames`, in
/// parallel batches of `options.batch`.
pub fn run_analysis<S: FrameSource + Send, A: RunAnalysis>(
    source: S,
    options: &PassOptions,
    mut analysis: A,
) -> Result<A::Output> {
    let per_frame = analysis.prepare();
    let truncations = stream(source, options, &per_frame, |t, out| {
        analysis.accumulate(t, out)
    })?;
    analysis.conclude(truncations)
}

/// Stream the frames of `run`, analysing each on the thread pool, in order, and
/// hand each output to `sink`. Returns the truncated frames dropped at the end.
pub fn for_each_frame<A: FrameAnalysis>(
    run: &Run,
    options: &PassOptions,
    analysis: &A,
    sink: impl FnMut(i64, A::Output),
) -> Result<Vec<Truncation>> {
    stream(
        run.frames(options.pair_columns.as_ref())?,
        options,
        analysis,
        sink,
    )
}

/// Read `source` and analyse its frames on the thread pool, in order, handing each
/// output to `sink`. Returns the truncated frames dropped at the end.
///
/// With one worker thread, reading and analysing alternate on this thread. With more,
/// a reader thread reads (and decompresses) ahead while the pool assembles and
/// analyses the previous batch: reading is serial, and without the overlap it was
/// the whole cost of a gz or zstd run on one core while the others waited. At most
/// `3 * batch` raw frames are held at once (one batch in analysis, two read ahead).
fn stream<S: FrameSource + Send, A: FrameAnalysis>(
    mut source: S,
    options: &PassOptions,
    analysis: &A,
    mut sink: impl FnMut(i64, A::Output),
) -> Result<Vec<Truncation>> {
    let assembler = source.assembler();
    let batch = options.batch.max(1);
    let limit = options.max_frames.unwrap_or(usize::MAX);
    let mut analyse_batch = |raws: &[S::Raw]| -> Result<()> {
        let outputs: Vec<Result<(i64, A::Output)>> = raws
            .par_iter()
            .map(|raw| {
                let frame = assembler.assemble(raw)?;
                Ok((frame.timestep, analysis.analyse(&frame)?))
            })
            .collect();
        for o in outputs {
            let (t, out) = o?;
            sink(t, out);
        }
        Ok(())
    };
    if rayon::current_num_threads() < 2 {
        in_batches(batch, limit, || source.next_raw(), &mut analyse_batch)?;
        return Ok(source.truncations());
    }
    std::thread::scope(|scope| {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Result<S::Raw>>(2 * batch);
        let reader = scope.spawn(move || -> Result<Vec<Truncation>> {
            for _ in 0..limit {
                match source.next_raw() {
                    Ok(Some(raw)) => {
                        if tx.send(Ok(raw)).is_err() {
                            break; // the consumer stopped on an error
                        }
                    }
                    Ok(None) => break,
                    Err(e) => {
                        let _ = tx.send(Err(e));
                        break;
                    }
                }
            }
            Ok(source.truncations())
        });
        // the reader is ahead unless it is done; a closed channel is the end
        let received = || rx.recv().map_or(Ok(None), |raw| raw.map(Some));
        let consumed = in_batches(batch, limit, received, &mut analyse_batch);
        drop(rx); // unblocks a reader waiting to send, after an error
        let truncations = reader
            .join()
            .map_err(|_| crate::error::Error::Invalid("the dump reader thread panicked".into()))?;
        consumed?;
        truncations
    })
}

/// Hand the raw frames `next` yields to `analyse_batch`, `batch` at a time and at
/// most `limit` in all, until `next` says there are no more; the first error of
/// either ends it.
fn in_batches<R>(
    batch: usize,
    limit: usize,
    mut next: impl FnMut() -> Result<Option<R>>,
    mut analyse_batch: impl FnMut(&[R]) -> Result<()>,
) -> Result<()> {
    let mut done = 0usize;
    while done < limit {
        let mut raws = Vec::with_capacity(batch);
        while raws.len() < batch && done + raws.len() < limit {
            match next()? {
                Some(r) => raws.push(r),
                None => break,
            }
        }
        if raws.is_empty() {
            break;
        }
        done += raws.len();
        analyse_batch(&raws)?;
    }
    Ok(())
}

/// The threshold sweep of one frame.
pub struct Sweep<'a> {
    /// Ascending thresholds.
    pub thresholds: &'a [f64],
    /// Also the rigid-cluster sweep.
    pub rigidity: bool,
    /// Also the g(r) pair counts at every threshold, over these bins.
    pub pair_counts: Option<(
        &'a crate::frame::critical::CriticalOptions,
        &'a crate::frame::correlation::RadialBins,
    )>,
    /// Unit of the thresholds.
    pub unit: crate::frame::ThresholdUnit,
}

/// Per-frame output of [`Sweep`].
pub struct SweepOutput {
    /// Observables at every threshold.
    pub observables: FrameObservables,
    /// First spanning force.
    pub first_spanning_force: Option<f64>,
    /// Fraction of the bonds kept at the first spanning force.
    pub first_spanning_kept: Option<f64>,
    /// Number of bonds.
    pub bonds: u32,
    /// Mean bond force.
    pub mean_force: f64,
    /// Particles in the frame.
    pub n_particles: usize,
    /// Cluster-size histogram per threshold.
    pub size_histogram: Vec<[f64; SIZE_BINS]>,
    /// Rigid-cluster observables, when asked for.
    pub rigid: Option<FrameObservables>,
    /// First rigid spanning force, when rigid clusters were asked for.
    pub rigid_first_spanning_force: Option<f64>,
    /// g(r) pair counts at every threshold, when asked for.
    pub pair_counts: Option<crate::frame::correlation::ThresholdPairCounts>,
}

impl FrameAnalysis for Sweep<'_> {
    type Output = SweepOutput;
    fn analyse(&self, frame: &Frame) -> Result<SweepOutput> {
        // mean_force stays absolute (Kn d0) in either unit.
        let (net, mean_force) = frame.network_in(self.unit);
        let bonds = net.bonds.len() as u32;
        let mut size_histogram = vec![[0.0; SIZE_BINS]; self.thresholds.len()];
        let first_spanning = percolation::first_spanning(&net);
        let rigid = self
            .rigidity
            .then(|| crate::frame::rigidity::rigid_sweep(&net, self.thresholds));
        Ok(SweepOutput {
            observables: percolation::sweep_with_sizes(&net, self.thresholds, &mut size_histogram),
            size_histogram,
            first_spanning_force: first_spanning.map(|(f, _)| f),
            first_spanning_kept: first_spanning.map(|(_, q)| q),
            bonds,
            mean_force,
            n_particles: frame.n_particles(),
            rigid_first_spanning_force: rigid.as_ref().and_then(|r| r.first_spanning_force),
            rigid: rigid.map(|r| r.observables),
            pair_counts: self.pair_counts.map(|(options, bins)| {
                let n = frame.n_particles();
                let references = if n <= options.exact_max_n {
                    n
                } else {
                    options.references
                };
                let mut rng = rand_pcg::Pcg64::seed_from_u64(options.seed ^ frame.timestep as u64);
                crate::frame::correlation::pair_counts_at_thresholds(
                    &frame.cell,
                    &frame.positions,
                    &net,
                    bins,
                    self.thresholds,
                    references,
                    &mut rng,
                )
            }),
        })
    }
}

/// The ensemble key of a run: N, rate, phi, Kn from run.json, else N from the dump.
pub fn group_key(run: &Run, n_from_dump: usize) -> GroupKey {
    let c = run.config.clone().unwrap_or_default();
    GroupKey {
        n_particles: n_from_dump,
        rate: c.rate,
        phi: c.phi,
        kn: c.kn,
    }
}

impl RunData {
    /// Drop the first `k` frames (the start-up transient) from every per-frame
    /// record, and the g(r) pair-count blocks that hold any of them (a block cannot
    /// be split, so g(r) starts at the first whole block after them). The cluster-size
    /// histogram is a sum over all frames and keeps them.
    pub fn drop_leading_frames(&mut self, k: usize) {
        let k = k.min(self.frames.len());
        self.timesteps.drain(..k.min(self.timesteps.len()));
        self.frames.drain(..k);
        self.first_spanning_force
            .drain(..k.min(self.first_spanning_force.len()));
        if let Some(kept) = self.first_spanning_kept.as_mut() {
            kept.drain(..k.min(kept.len()));
        }
        self.bonds.drain(..k.min(self.bonds.len()));
        self.mean_force.drain(..k.min(self.mean_force.len()));
        if let Some(rigid) = self.rigid_first_spanning_force.as_mut() {
            rigid.drain(..k.min(rigid.len()));
        }
        if !self.rigid_frames.is_empty() {
            self.rigid_frames.drain(..k.min(self.rigid_frames.len()));
        }
        if let Some(p) = self.pair_counts.as_mut() {
            let blocks = k.div_ceil(p.block_frames.max(1)).min(p.blocks.len());
            p.blocks.drain(..blocks);
        }
        self.discarded_frames += k;
    }
}

impl RunResult {
    /// A result of `run` from its computed data (e.g. read back from the cache).
    pub fn new(run: &Run, data: RunData) -> RunResult {
        RunResult {
            run: run.clone(),
            key: group_key(run, data.n_particles),
            data,
        }
    }

    /// The per-frame first spanning force as a series for autocorrelation times (the
    /// frame's own critical threshold, what P_s is built from); frames that never
    /// span count as the smallest threshold seen.
    pub fn first_spanning_series(&self) -> Vec<f64> {
        let floor = self
            .first_spanning_force
            .iter()
            .flatten()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let floor = if floor.is_finite() { floor } else { 0.0 };
        self.first_spanning_force
            .iter()
            .map(|f| f.unwrap_or(floor))
            .collect()
    }

    /// Integrated autocorrelation time of [`RunResult::first_spanning_series`], in frames.
    pub fn tau_int(&self) -> f64 {
        crate::reduce::scaling::autocorrelation::integrated_autocorrelation_time(
            &self.first_spanning_series(),
        )
    }
}

/// Sweep every frame of one run.
pub fn analyse_run(
    run: &Run,
    thresholds: &[f64],
    options: &PassOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RunResult> {
    // g(r) bins from the first frame's cell (its area, so every frame's).
    let bins = match &options.pair_counts {
        Some(c) => run
            .frames(options.pair_columns.as_ref())?
            .next()
            .transpose()?
            .map(|frame| {
                crate::frame::correlation::RadialBins::up_to_eta_window(&frame.cell, c.bins)
            }),
        None => None,
    };
    let pair_counts = options.pair_counts.as_ref().zip(bins.as_ref());
    let sweep = SweepRun {
        run,
        thresholds,
        rigidity: options.rigidity,
        pair_counts,
        unit: options.threshold_unit,
        progress,
        data: RunData {
            pair_counts: pair_counts.map(|(c, bins)| crate::frame::critical::RunPairCounts {
                bins: bins.clone(),
                block_frames: c.block_frames.max(1),
                references: 0,
                blocks: Vec::new(),
            }),
            ..RunData::default()
        },
        frames_seen: 0,
        n_seen: None,
        mismatch: None,
    };
    let frames = run.frames(options.pair_columns.as_ref())?;
    run_analysis(frames, options, sweep)
}

/// [`Sweep`] over a whole run, reduced into its [`RunData`].
struct SweepRun<'a> {
    run: &'a Run,
    thresholds: &'a [f64],
    rigidity: bool,
    pair_counts: Option<(
        &'a crate::frame::critical::CriticalOptions,
        &'a crate::frame::correlation::RadialBins,
    )>,
    unit: crate::frame::ThresholdUnit,
    progress: &'a (dyn Fn(u64) + Sync),
    data: RunData,
    /// Frames accumulated so far (for the blocks of pair counts).
    frames_seen: usize,
    /// Particles of the first frame.
    n_seen: Option<usize>,
    /// The first frame with another N: (timestep, N).
    mismatch: Option<(i64, usize)>,
}

impl<'a> RunAnalysis for SweepRun<'a> {
    type PerFrame = Sweep<'a>;
    type Output = RunResult;

    fn prepare(&mut self) -> Sweep<'a> {
        self.data.size_histogram = vec![[0.0; SIZE_BINS]; self.thresholds.len()];
        Sweep {
            thresholds: self.thresholds,
            rigidity: self.rigidity,
            pair_counts: self.pair_counts,
            unit: self.unit,
        }
    }

    fn accumulate(&mut self, t: i64, out: SweepOutput) {
        match self.n_seen {
            None => self.n_seen = Some(out.n_particles),
            Some(n) if n != out.n_particles && self.mismatch.is_none() => {
                self.mismatch = Some((t, out.n_particles))
            }
            _ => {}
        }
        let result = &mut self.data;
        result.timesteps.push(t);
        result.frames.push(out.observables);
        if out.rigid.is_some() {
            result
                .rigid_first_spanning_force
                .get_or_insert_with(Vec::new)
                .push(out.rigid_first_spanning_force);
        }
        result.rigid_frames.extend(out.rigid);
        result.first_spanning_force.push(out.first_spanning_force);
        result
            .first_spanning_kept
            .get_or_insert_with(Vec::new)
            .push(out.first_spanning_kept);
        result.bonds.push(out.bonds);
        result.mean_force.push(out.mean_force);
        for (acc, h) in result.size_histogram.iter_mut().zip(&out.size_histogram) {
            for (a, v) in acc.iter_mut().zip(h) {
                *a += v;
            }
        }
        if let (Some(acc), Some(counts)) = (&mut result.pair_counts, out.pair_counts) {
            if self.frames_seen % acc.block_frames == 0 {
                acc.blocks.push(counts);
            } else if let Some(last) = acc.blocks.last_mut() {
                last.add(&counts);
            }
        }
        self.frames_seen += 1;
        (self.progress)(1);
    }

    fn conclude(mut self, truncations: Vec<Truncation>) -> Result<RunResult> {
        let run = self.run;
        if let (Some((t, n)), Some(n0)) = (self.mismatch, self.n_seen) {
            return Err(Error::input(
                &run.atoms,
                format!("timestep {t} has {n} atoms, earlier frames {n0}: a run must keep N fixed"),
            ));
        }
        let n = self
            .n_seen
            .ok_or_else(|| Error::input(&run.atoms, "no complete frame in this run"))?;
        if let Some(expected) = run.config.as_ref().and_then(|c| c.n_particles) {
            if expected != n {
                return Err(Error::input(
                    &run.atoms,
                    format!("run.json says n_particles = {expected}, the dump has {n} atoms"),
                ));
            }
        }
        self.data.n_particles = n;
        self.data.truncations = truncations;
        if let (Some(pc), Some((c, _))) = (&mut self.data.pair_counts, self.pair_counts) {
            pc.references = if n <= c.exact_max_n {
                n
            } else {
                c.references.min(n)
            };
        }
        Ok(RunResult::new(run, self.data))
    }
}

/// Choose a threshold grid around the transition from the first spanning forces
/// f* of pilot frames: P_s(f_t) is the survival function of f*, so a grid from
/// below the smallest f* to above the largest covers the whole rise of every
/// P_s curve. The grid spans [min f* - w/2, max f* + w/2] with w = max - min,
/// clipped at 0, with `count` points.
pub fn grid_from_first_spanning(forces: &[f64], count: usize) -> Result<Vec<f64>> {
    let finite: Vec<f64> = forces.iter().copied().filter(|f| f.is_finite()).collect();
    if finite.is_empty() {
        return Err(Error::Invalid(
            "no pilot frame ever spans, so no threshold grid can be chosen: pass --thresholds"
                .into(),
        ));
    }
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let w = (hi - lo).max(1e-3 * hi.abs().max(1e-12));
    let (a, b) = ((lo - 0.5 * w).max(0.0), hi + 0.5 * w);
    Ok(linspace(a, b, count.max(2)))
}

/// `count` evenly spaced points from `a` to `b` inclusive.
pub fn linspace(a: f64, b: f64, count: usize) -> Vec<f64> {
    if count == 1 {
        return vec![a];
    }
    (0..count)
        .map(|k| a + (b - a) * k as f64 / (count - 1) as f64)
        .collect()
}

/// Most thresholds of one grid: every frame's curves hold one value per threshold, so a
/// larger grid is a typo (e.g. `lin:0:1:1000000000`) rather than a wish.
pub const MAX_THRESHOLDS: usize = 100_000;

/// Parse `--thresholds`: `T1,T2,...` or `lin:START:STOP:COUNT`; returned ascending.
pub fn parse_thresholds(spec: &str) -> Result<Vec<f64>> {
    let bad = |m: String| {
        Error::Invalid(format!(
            "--thresholds '{spec}': {m} (expected T1,T2,... or lin:START:STOP:COUNT)"
        ))
    };
    let mut t = if let Some(rest) = spec.strip_prefix("lin:") {
        let parts: Vec<&str> = rest.split(':').collect();
        if parts.len() != 3 {
            return Err(bad("lin needs START:STOP:COUNT".into()));
        }
        let a: f64 = parts[0]
            .trim()
            .parse()
            .map_err(|_| bad(format!("START '{}' is not a number", parts[0])))?;
        let b: f64 = parts[1]
            .trim()
            .parse()
            .map_err(|_| bad(format!("STOP '{}' is not a number", parts[1])))?;
        let n: usize = parts[2]
            .trim()
            .parse()
            .map_err(|_| bad(format!("COUNT '{}' is not a whole number", parts[2])))?;
        if n == 0 {
            return Err(bad("COUNT must be at least 1".into()));
        }
        if n > MAX_THRESHOLDS {
            return Err(bad(format!(
                "COUNT {n} is above the limit of {MAX_THRESHOLDS}"
            )));
        }
        linspace(a, b, n)
    } else {
        spec.split(',')
            .map(|s| {
                s.trim()
                    .parse::<f64>()
                    .map_err(|_| bad(format!("'{s}' is not a number")))
            })
            .collect::<Result<Vec<f64>>>()?
    };
    if t.iter().any(|v| !v.is_finite()) {
        return Err(bad("thresholds must be finite".into()));
    }
    if t.len() > MAX_THRESHOLDS {
        return Err(bad(format!(
            "{} thresholds are above the limit of {MAX_THRESHOLDS}",
            t.len()
        )));
    }
    t.sort_by(f64::total_cmp);
    t.dedup();
    Ok(t)
}

/// Group run results by key (order: N ascending, then rate), blocks of
/// `block_frames(run)` frames.
pub fn group_runs(
    results: &[RunResult],
    thresholds: &[f64],
    block_frames: impl Fn(&RunResult) -> usize,
) -> Vec<GroupCurves> {
    group_frames(results, thresholds, block_frames, |r| &r.frames, true)
}

/// [`group_runs`] over any other per-frame observables of the runs (e.g. the rigid
/// ones), without the first spanning forces (which belong to the connected clusters).
pub fn group_runs_of(
    results: &[RunResult],
    thresholds: &[f64],
    block_frames: impl Fn(&RunResult) -> usize,
    frames_of: impl Fn(&RunResult) -> &[FrameObservables],
) -> Vec<GroupCurves> {
    group_frames(results, thresholds, block_frames, frames_of, false)
}

fn group_frames(
    results: &[RunResult],
    thresholds: &[f64],
    block_frames: impl Fn(&RunResult) -> usize,
    frames_of: impl Fn(&RunResult) -> &[FrameObservables],
    first_spanning: bool,
) -> Vec<GroupCurves> {
    let mut groups: Vec<GroupCurves> = Vec::new();
    for r in results {
        let mut sums = RunSums::from_frames(
            r.run.dir.display().to_string(),
            frames_of(r),
            block_frames(r),
            thresholds.len(),
        );
        if first_spanning {
            sums = sums.with_first_spanning(r.first_spanning_force.clone());
        }
        match groups.iter_mut().find(|g| g.key.same_group(&r.key)) {
            Some(g) => g.runs.push(sums),
            None => groups.push(GroupCurves {
                key: r.key.clone(),
                thresholds: thresholds.to_vec(),
                runs: vec![sums],
            }),
        }
    }
    groups.sort_by(|a, b| {
        (a.key.rate.unwrap_or(f64::NAN), a.key.n_particles)
            .partial_cmp(&(b.key.rate.unwrap_or(f64::NAN), b.key.n_particles))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    groups
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threshold_specs() {
        assert_eq!(
            parse_thresholds("0.3, 0.1,0.2").unwrap(),
            vec![0.1, 0.2, 0.3]
        );
        assert_eq!(parse_thresholds("lin:0:1:3").unwrap(), vec![0.0, 0.5, 1.0]);
        assert!(parse_thresholds("lin:0:1").is_err());
        assert!(parse_thresholds("a,b")
            .unwrap_err()
            .to_string()
            .contains("'a'"));
        assert!(parse_thresholds("lin:0:1:0").is_err());
        // a grid too large to hold is refused before anything is allocated (issue 13)
        let e = parse_thresholds("lin:0:1:1000000000")
            .unwrap_err()
            .to_string();
        assert!(e.contains("1000000000") && e.contains("limit"), "{e}");
        assert_eq!(parse_thresholds("-5,-1").unwrap(), vec![-5.0, -1.0]);
    }

    #[test]
    fn grid_brackets_pilot_forces() {
        let g = grid_from_first_spanning(&[1.0, 2.0, 1.5], 5).unwrap();
        assert_eq!(g, vec![0.5, 1.0, 1.5, 2.0, 2.5]);
        assert!(grid_from_first_spanning(&[], 5).is_err());
    }

    /// Frames from memory: any source plugs into the analyses.
    struct InMemory(std::vec::IntoIter<Frame>);

    struct Clone_;
    impl AssembleFrame<Frame> for Clone_ {
        fn assemble(&self, raw: &Frame) -> Result<Frame> {
            Ok(raw.clone())
        }
    }

    impl FrameSource for InMemory {
        type Raw = Frame;
        type Assembler = Clone_;
        fn next_raw(&mut self) -> Result<Option<Frame>> {
            Ok(self.0.next())
        }
        fn assembler(&self) -> Clone_ {
            Clone_
        }
        fn truncations(&self) -> Vec<Truncation> {
            Vec::new()
        }
    }

    struct Contacts;
    impl FrameAnalysis for Contacts {
        type Output = usize;
        fn analyse(&self, frame: &Frame) -> Result<usize> {
            Ok(frame.contacts.len())
        }
    }

    struct CountContacts(Vec<(i64, usize)>);
    impl RunAnalysis for CountContacts {
        type PerFrame = Contacts;
        type Output = Vec<(i64, usize)>;
        fn prepare(&mut self) -> Contacts {
            Contacts
        }
        fn accumulate(&mut self, t: i64, n: usize) {
            self.0.push((t, n));
        }
        fn conclude(self, _: Vec<Truncation>) -> Result<Self::Output> {
            Ok(self.0)
        }
    }

    /// `f(threads)` on a pool of one thread (reading and analysing alternate) and of
    /// two (a reader thread reads ahead of the pool).
    fn on_one_and_two_threads(f: impl Fn(usize) + Send + Sync) {
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| f(threads));
        }
    }

    #[test]
    fn analyses_run_over_any_source_in_order_and_stop_at_the_limit() {
        // the same frames, in order, up to the limit
        on_one_and_two_threads(in_order_up_to_the_limit);
    }

    fn in_order_up_to_the_limit(threads: usize) {
        let frames: Vec<Frame> = (0..5)
            .map(|k| Frame {
                timestep: 10 * k,
                cell: crate::cell::Cell::tilted([0.0, 0.0], 4.0, 4.0, 0.0),
                ids: vec![1, 2],
                positions: vec![[0.0, 0.0], [1.0, 0.0]],
                radii: None,
                contacts: vec![
                    crate::frame::Contact {
                        i: 0,
                        j: 1,
                        force: 1.0
                    };
                    k as usize
                ],
            })
            .collect();
        let options = PassOptions {
            max_frames: Some(3),
            batch: 2,
            ..PassOptions::default()
        };
        let out = run_analysis(
            InMemory(frames.into_iter()),
            &options,
            CountContacts(Vec::new()),
        )
        .unwrap();
        assert_eq!(out, vec![(0, 0), (10, 1), (20, 2)], "{threads} threads");
    }

    /// Frames from memory that fail at one frame: reading (`next_raw`) or assembling.
    struct Failing {
        next: i64,
        read_error_at: Option<i64>,
    }
    struct FailingAssembler(Option<i64>);
    impl AssembleFrame<i64> for FailingAssembler {
        fn assemble(&self, &t: &i64) -> Result<Frame> {
            if Some(t) == self.0 {
                return Err(crate::error::Error::Invalid(format!("bad frame {t}")));
            }
            Ok(Frame {
                timestep: t,
                cell: crate::cell::Cell::tilted([0.0, 0.0], 4.0, 4.0, 0.0),
                ids: vec![1],
                positions: vec![[0.0, 0.0]],
                radii: None,
                contacts: Vec::new(),
            })
        }
    }
    impl FrameSource for (Failing, Option<i64>) {
        type Raw = i64;
        type Assembler = FailingAssembler;
        fn next_raw(&mut self) -> Result<Option<i64>> {
            let t = self.0.next;
            self.0.next += 1;
            if Some(t) == self.0.read_error_at {
                return Err(crate::error::Error::Invalid(format!(
                    "unreadable frame {t}"
                )));
            }
            Ok(Some(t)) // endless: only an error or the limit stops it
        }
        fn assembler(&self) -> FailingAssembler {
            FailingAssembler(self.1)
        }
        fn truncations(&self) -> Vec<Truncation> {
            Vec::new()
        }
    }

    /// An error while reading or assembling frame k ends the pass with that error, on
    /// one thread and with the reader thread (which must stop, not read on forever).
    #[test]
    fn a_bad_frame_ends_the_pass_with_its_error() {
        on_one_and_two_threads(|threads| {
            for (read_error_at, assemble_error_at, expected) in [
                (Some(37), None, "unreadable frame 37"),
                (None, Some(41), "bad frame 41"),
                (Some(50), Some(41), "bad frame 41"),
            ] {
                let options = PassOptions {
                    batch: 4,
                    ..PassOptions::default()
                };
                let source = (
                    Failing {
                        next: 0,
                        read_error_at,
                    },
                    assemble_error_at,
                );
                let e = run_analysis(source, &options, CountContacts(Vec::new()))
                    .unwrap_err()
                    .to_string();
                assert!(e.contains(expected), "{threads} threads: {e}");
            }
        });
    }
}
