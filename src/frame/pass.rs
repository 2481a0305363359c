//! The pass protocol: an analysis over the frames of any [`FrameSource`], frames
//! assembled and analyzed in parallel (rayon), outputs taken in frame order
//! (MDAnalysis's `AnalysisBase`: prepare, single frame, conclude).

use crate::error::Result;
use crate::frame::Truncation;
use crate::frame::{AssembleFrame, Frame, FrameSource};
use rayon::prelude::*;

/// Options of a pass over runs.
#[derive(Clone, Debug, Default)]
pub struct PassOptions {
    /// Analyze at most this many frames per run (None: all).
    pub max_frames: Option<usize>,
    /// Frames handed to the thread pool at once per run.
    pub batch: usize,
    /// Also sweep rigid clusters (the (2,3) pebble game) at every threshold.
    pub rigidity: bool,
    /// Also record the g(r) pair counts at every threshold (for the critical
    /// observables); None skips them.
    pub pair_counts: Option<crate::frame::correlation::CriticalOptions>,
    /// Unit of the thresholds (and of the forces every per-frame analysis sees).
    pub threshold_unit: crate::frame::thresholds::ThresholdUnit,
}

/// The per-frame part of an analysis: one frame in, plain data out. Pure, so frames
/// are analyzed in parallel.
pub trait FrameAnalysis: Sync {
    /// Per-frame output.
    type Output: Send;
    /// Analyze one frame.
    fn analyze(&self, frame: &Frame) -> Result<Self::Output>;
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

/// Read `source` and analyze its frames on the thread pool, in order, handing each
/// output to `sink`. Returns the truncated frames dropped at the end.
///
/// With one worker thread, reading and analyzing alternate on this thread. With more,
/// a reader thread reads (and decompresses) ahead while the pool assembles and
/// analyzes the previous batch: reading is serial, and without the overlap it was
/// the whole cost of a gz or zstd run on one core while the others waited. At most
/// `3 * batch` raw frames are held at once (one batch in analysis, two read ahead).
pub fn stream<S: FrameSource + Send, A: FrameAnalysis>(
    mut source: S,
    options: &PassOptions,
    analysis: &A,
    mut sink: impl FnMut(i64, A::Output),
) -> Result<Vec<Truncation>> {
    let assembler = source.assembler();
    let batch = options.batch.max(1);
    let limit = options.max_frames.unwrap_or(usize::MAX);
    let mut analyze_batch = |raws: &[S::Raw]| -> Result<()> {
        let outputs: Vec<Result<(i64, A::Output)>> = raws
            .par_iter()
            .map(|raw| {
                let frame = assembler.assemble(raw)?;
                Ok((frame.timestep, analysis.analyze(&frame)?))
            })
            .collect();
        for o in outputs {
            let (t, out) = o?;
            sink(t, out);
        }
        Ok(())
    };
    if rayon::current_num_threads() < 2 {
        in_batches(batch, limit, || source.next_raw(), &mut analyze_batch)?;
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
        let consumed = in_batches(batch, limit, received, &mut analyze_batch);
        drop(rx); // unblocks a reader waiting to send, after an error
        let truncations = reader
            .join()
            .map_err(|_| crate::error::Error::Invalid("the dump reader thread panicked".into()))?;
        consumed?;
        truncations
    })
}

/// Hand the raw frames `next` yields to `analyze_batch`, `batch` at a time and at
/// most `limit` in all, until `next` says there are no more; the first error of
/// either ends it.
fn in_batches<R>(
    batch: usize,
    limit: usize,
    mut next: impl FnMut() -> Result<Option<R>>,
    mut analyze_batch: impl FnMut(&[R]) -> Result<()>,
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
        analyze_batch(&raws)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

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
        fn analyze(&self, frame: &Frame) -> Result<usize> {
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

    /// `f(threads)` on a pool of one thread (reading and analyzing alternate) and of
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
