//! The threshold sweep: every frame of a source swept on the grid (connected clusters,
//! and on request rigid clusters and g(r) pair counts), in parallel through the pass
//! protocol ([`crate::frame::pass`]), into the run's [`RunData`]. Nothing is kept per
//! frame but the small observables.

use crate::error::{Error, Result};
use crate::frame::observables::FrameObservables;
use crate::frame::pass::{run_analysis, FrameAnalysis, PassOptions, RunAnalysis};
use crate::frame::percolation::{self, SIZE_BINS};
use crate::frame::rigidity::SpanningClusterRigidity;
use crate::frame::{Frame, FrameSource, Truncation};
use rand::SeedableRng;
use std::path::Path;

/// The computed part of a run's analysis, serialisable so that a finished run can be
/// cached and a killed analysis resumed.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct RunData {
    /// Particles per frame.
    pub n_particles: usize,
    /// Timesteps of the analyzed frames, in order.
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
    /// Per frame, the fraction of its bonds kept at the rigid first spanning force
    /// (None: never spans rigidly), when the pass asked for rigidity. None for results
    /// read from partials written before it was recorded.
    #[serde(default)]
    pub rigid_first_spanning_kept: Option<Vec<Option<f64>>>,
    /// Per frame, the spanning force cluster at the connected first spanning force and
    /// its rigid part (None: never spans), when the pass asked for rigidity. None for
    /// results read from partials written before it was recorded.
    #[serde(default)]
    pub spanning_cluster_rigidity: Option<Vec<Option<SpanningClusterRigidity>>>,
    /// g(r) pair counts at every threshold, in blocks of frames (None when the pass
    /// did not ask for the critical observables).
    #[serde(default)]
    pub pair_counts: Option<crate::frame::correlation::RunPairCounts>,
    /// Leading frames dropped as the start-up transient (`--discard-strain`); 0 when
    /// none were. They count as written when the run's completeness is judged.
    #[serde(default)]
    pub discarded_frames: usize,
    /// Trailing frames dropped as sheared beyond `--max-strain`; 0 when none were.
    /// They count as written when the run's completeness is judged.
    #[serde(default)]
    pub late_frames_dropped: usize,
}

/// The threshold sweep of one frame.
pub struct Sweep<'a> {
    /// Ascending thresholds.
    pub thresholds: &'a [f64],
    /// Also the rigid-cluster sweep.
    pub rigidity: bool,
    /// Also the g(r) pair counts at every threshold, over these bins.
    pub pair_counts: Option<(
        &'a crate::frame::correlation::CriticalOptions,
        &'a crate::frame::correlation::RadialBins,
    )>,
    /// Unit of the thresholds.
    pub unit: crate::frame::thresholds::ThresholdUnit,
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
    /// Fraction of the bonds kept at the first rigid spanning force.
    pub rigid_first_spanning_kept: Option<f64>,
    /// The spanning force cluster's rigid part at the connected f*.
    pub spanning_cluster_rigidity: Option<SpanningClusterRigidity>,
    /// g(r) pair counts at every threshold, when asked for.
    pub pair_counts: Option<crate::frame::correlation::ThresholdPairCounts>,
}

impl FrameAnalysis for Sweep<'_> {
    type Output = SweepOutput;
    fn analyze(&self, frame: &Frame) -> Result<SweepOutput> {
        if !self.unit.spans_above() {
            return Ok(self.analyze_on(frame, self.thresholds));
        }
        // The rank unit: the sweep keeps bonds from a threshold down, so the user's
        // ascending q are swept as the ascending 1 - q, and every per-threshold
        // output is turned back to the user's order and every threshold to q.
        let unit = self.unit;
        let sweep: Vec<f64> = self
            .thresholds
            .iter()
            .rev()
            .map(|&q| unit.sweep_threshold(q))
            .collect();
        let mut out = self.analyze_on(frame, &sweep);
        out.observables.reverse_thresholds();
        out.size_histogram.reverse();
        if let Some(r) = out.rigid.as_mut() {
            r.reverse_thresholds();
        }
        if let Some(p) = out.pair_counts.as_mut() {
            p.reverse_thresholds();
        }
        out.first_spanning_force = out.first_spanning_force.map(|t| unit.user_threshold(t));
        out.rigid_first_spanning_force = out
            .rigid_first_spanning_force
            .map(|t| unit.user_threshold(t));
        Ok(out)
    }
}

impl Sweep<'_> {
    /// The sweep of one frame on `thresholds` as the sweep uses them (ascending; bonds
    /// kept from a threshold down).
    fn analyze_on(&self, frame: &Frame, thresholds: &[f64]) -> SweepOutput {
        // mean_force stays absolute (Kn d0) in every unit.
        let (net, mean_force) = frame.network_in(self.unit);
        let bonds = net.bonds.len() as u32;
        let mut size_histogram = vec![[0.0; SIZE_BINS]; thresholds.len()];
        let (observables, first_spanning) =
            percolation::sweep_with_sizes(&net, thresholds, &mut size_histogram);
        let rigid = self
            .rigidity
            .then(|| crate::frame::rigidity::rigid_sweep(&net, thresholds));
        SweepOutput {
            observables,
            size_histogram,
            first_spanning_force: first_spanning.map(|(f, _)| f),
            first_spanning_kept: first_spanning.map(|(_, q)| q),
            bonds,
            mean_force,
            n_particles: frame.n_particles(),
            rigid_first_spanning_force: rigid.as_ref().and_then(|r| r.first_spanning_force),
            rigid_first_spanning_kept: rigid.as_ref().and_then(|r| r.first_spanning_kept),
            spanning_cluster_rigidity: rigid.as_ref().and_then(|r| r.spanning_cluster),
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
                    thresholds,
                    references,
                    &mut rng,
                )
            }),
        }
    }
}

impl RunData {
    /// Keep only the frames `keep` (indices into the frames held now) of every
    /// per-frame record.
    fn keep_frames(&mut self, keep: std::ops::Range<usize>) {
        fn cut<T>(v: &mut Vec<T>, keep: &std::ops::Range<usize>) {
            v.truncate(keep.end);
            v.drain(..keep.start.min(v.len()));
        }
        cut(&mut self.timesteps, &keep);
        cut(&mut self.frames, &keep);
        cut(&mut self.first_spanning_force, &keep);
        if let Some(kept) = self.first_spanning_kept.as_mut() {
            cut(kept, &keep);
        }
        cut(&mut self.bonds, &keep);
        cut(&mut self.mean_force, &keep);
        for rigid in [
            self.rigid_first_spanning_force.as_mut(),
            self.rigid_first_spanning_kept.as_mut(),
        ]
        .into_iter()
        .flatten()
        {
            cut(rigid, &keep);
        }
        if let Some(s) = self.spanning_cluster_rigidity.as_mut() {
            cut(s, &keep);
        }
        cut(&mut self.rigid_frames, &keep);
    }

    /// Drop the first `k` frames (the start-up transient) from every per-frame
    /// record, and the g(r) pair-count blocks that hold any of them (a block cannot
    /// be split, so g(r) starts at the first whole block after them). The cluster-size
    /// histogram is a sum over all frames and keeps them.
    pub fn drop_leading_frames(&mut self, k: usize) {
        let k = k.min(self.frames.len());
        self.keep_frames(k..self.frames.len());
        if let Some(p) = self.pair_counts.as_mut() {
            let blocks = k.div_ceil(p.block_frames.max(1)).min(p.blocks.len());
            p.blocks.drain(..blocks);
        }
        self.discarded_frames += k;
    }

    /// Drop the last `k` frames (those sheared beyond `--max-strain`) from every
    /// per-frame record, and the g(r) pair-count blocks that hold any of them. Call it
    /// after [`RunData::drop_leading_frames`]: the blocks are counted from the run's
    /// first frame. The cluster-size histogram keeps them, as for the leading frames.
    pub fn drop_trailing_frames(&mut self, k: usize) {
        let held = self.frames.len();
        let k = k.min(held);
        if k == 0 {
            return;
        }
        self.keep_frames(0..held - k);
        if let Some(p) = self.pair_counts.as_mut() {
            // frames of the run (leading ones included) that are kept, and where the
            // held blocks begin in the run's own block numbering
            let bf = p.block_frames.max(1);
            let kept_end = self.discarded_frames + held - k;
            let first_block = self.discarded_frames.div_ceil(bf);
            let whole = (kept_end / bf).saturating_sub(first_block);
            p.blocks.truncate(whole);
        }
        self.late_frames_dropped += k;
    }
}

/// Sweep every frame of `source` on `thresholds` into the run's [`RunData`]. `bins`:
/// the g(r) radial bins when `options` asks for pair counts (from the run's first
/// frame: [`crate::frame::correlation::RadialBins::up_to_eta_window`]); `source_path`
/// is named in errors; `expected_n` is N as the run's metadata gives it, checked.
pub fn sweep_frames<S: FrameSource + Send>(
    source: S,
    source_path: &Path,
    expected_n: Option<usize>,
    thresholds: &[f64],
    options: &PassOptions,
    bins: Option<&crate::frame::correlation::RadialBins>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RunData> {
    let pair_counts = options.pair_counts.as_ref().zip(bins);
    let sweep = SweepAccumulator {
        source_path,
        expected_n,
        thresholds,
        rigidity: options.rigidity,
        pair_counts,
        unit: options.threshold_unit,
        progress,
        data: RunData {
            pair_counts: pair_counts.map(|(c, bins)| crate::frame::correlation::RunPairCounts {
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
    run_analysis(source, options, sweep)
}

/// [`Sweep`] over a whole run, reduced into its [`RunData`].
struct SweepAccumulator<'a> {
    /// The file the frames come from, named in errors.
    source_path: &'a Path,
    /// N that run.json promises, if it does.
    expected_n: Option<usize>,
    thresholds: &'a [f64],
    rigidity: bool,
    pair_counts: Option<(
        &'a crate::frame::correlation::CriticalOptions,
        &'a crate::frame::correlation::RadialBins,
    )>,
    unit: crate::frame::thresholds::ThresholdUnit,
    progress: &'a (dyn Fn(u64) + Sync),
    data: RunData,
    /// Frames accumulated so far (for the blocks of pair counts).
    frames_seen: usize,
    /// Particles of the first frame.
    n_seen: Option<usize>,
    /// The first frame with another N: (timestep, N).
    mismatch: Option<(i64, usize)>,
}

impl<'a> RunAnalysis for SweepAccumulator<'a> {
    type PerFrame = Sweep<'a>;
    type Output = RunData;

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
        // per-frame records that older results may lack (None), pushed when present
        let push =
            |series: &mut Option<Vec<Option<f64>>>, v| series.get_or_insert_with(Vec::new).push(v);
        if out.rigid.is_some() {
            push(
                &mut result.rigid_first_spanning_force,
                out.rigid_first_spanning_force,
            );
            push(
                &mut result.rigid_first_spanning_kept,
                out.rigid_first_spanning_kept,
            );
            result
                .spanning_cluster_rigidity
                .get_or_insert_with(Vec::new)
                .push(out.spanning_cluster_rigidity);
        }
        result.rigid_frames.extend(out.rigid);
        result.first_spanning_force.push(out.first_spanning_force);
        push(&mut result.first_spanning_kept, out.first_spanning_kept);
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

    fn conclude(mut self, truncations: Vec<Truncation>) -> Result<RunData> {
        let path = self.source_path;
        if let (Some((t, n)), Some(n0)) = (self.mismatch, self.n_seen) {
            return Err(Error::input(
                path,
                format!("timestep {t} has {n} atoms, earlier frames {n0}: a run must keep N fixed"),
            ));
        }
        let n = self
            .n_seen
            .ok_or_else(|| Error::input(path, "no complete frame in this run"))?;
        if let Some(expected) = self.expected_n {
            if expected != n {
                return Err(Error::input(
                    path,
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
        Ok(self.data)
    }
}
