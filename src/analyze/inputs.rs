//! Stage 1: what the inputs hold. Run directories (found recursively) are swept;
//! partial results (`*.partial.h5`, found recursively too, also inside run
//! directories) stand in for the runs they were made from. Partials that do not
//! belong together, or a run given twice, are refused naming both.

use super::{AnalyzeOptions, Grid, RunSource};
use crate::error::{Error, Result};
use crate::output::partial::{self, DumpsDeleted, Partial, RunIdentity};
use crate::read::dump::{self, Run};
use crate::reduce::runs::SweepSpec;
use std::path::PathBuf;

/// Run directories and partial results below the inputs.
#[derive(Debug, Default)]
pub struct Inputs {
    /// Run directories with dumps.
    pub runs: Vec<Run>,
    /// Partial results in the analysis' threshold unit.
    pub partials: Vec<Partial>,
    /// Directories with a run.json but no dumps yet: runs not started, incomplete
    /// with 0 frames.
    pub unstarted: Vec<PathBuf>,
    /// Run directories whose dumps were deleted (`shearperc prune`), with their record.
    pub pruned: Vec<(PathBuf, DumpsDeleted)>,
    /// What was set aside or counted once, for summary.json.
    pub warnings: Vec<String>,
}

impl Inputs {
    /// The options of this analysis once partials are among the inputs: a merge
    /// uses the options its partials were made with (pair columns, frame limit,
    /// rigidity, g(r) options), so that run directories given beside them are swept
    /// alike and the outputs equal one analysis of all the dumps.
    pub fn effective_options(&self, options: &AnalyzeOptions) -> AnalyzeOptions {
        let Some(p) = self.partials.first() else {
            return options.clone();
        };
        AnalyzeOptions {
            pair_columns: p.options.settings.pair_columns.clone(),
            max_frames: p.options.settings.max_frames,
            rigidity: p.options.settings.rigidity,
            critical: p.options.settings.critical.clone(),
            ..options.clone()
        }
    }
}

/// Stage 1: the runs and partials below `options.inputs`, partials of another
/// threshold unit set aside; creates the output directory and checks that it is
/// writable before any work is done.
pub fn discover_inputs(options: &AnalyzeOptions) -> Result<Inputs> {
    let mut inputs = Inputs::discover(&options.inputs)?;
    let unit = options.threshold_unit;
    let before = inputs.partials.len();
    inputs
        .partials
        .retain(|p| p.options.settings.threshold_unit == unit);
    let aside = before - inputs.partials.len();
    if aside > 0 {
        inputs.warnings.push(format!(
            "{aside} partial result(s) in another threshold unit than {} set aside",
            unit.as_str()
        ));
    }
    if inputs.runs.is_empty() && inputs.partials.is_empty() {
        return Err(Error::Invalid(format!(
            "the inputs hold only partial results in another threshold unit than --threshold-unit {} ({aside} set aside)",
            unit.as_str()
        )));
    }
    crate::output::create_out_dir(&options.out)?;
    crate::output::probe_writable(&options.out)?;
    Ok(inputs)
}

impl Inputs {
    /// Run directories and `*.partial.h5` files under `paths` (files or trees), by
    /// the one walk of [`dump::discover_tree`] (aliases and loops counted once).
    pub fn discover(paths: &[PathBuf]) -> Result<Inputs> {
        let tree = dump::discover_tree(paths, partial::is_partial_name)?;
        let pruned = tree
            .pruned
            .iter()
            .map(|dir| {
                DumpsDeleted::read(dir).and_then(|r| {
                    r.map(|r| (dir.clone(), r)).ok_or_else(|| {
                        Error::input(dir, "its DUMPS_DELETED record vanished during the walk")
                    })
                })
            })
            .collect::<Result<Vec<_>>>()?;
        if tree.runs.is_empty() && tree.files.is_empty() {
            if let Some((dir, record)) = pruned.first() {
                return Err(Error::Invalid(format!(
                    "no dumps and no partial results under {}: the dumps of {} run(s) were deleted after partial results were verified (e.g. {}: {}); give those partial results as inputs",
                    paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "),
                    pruned.len(),
                    dir.display(),
                    record.partials.join(", ")
                )));
            }
            let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
            let unstarted = match tree.unstarted.is_empty() {
                true => String::new(),
                false => format!(
                    "; {} hold(s) a run.json but no dumps yet (a run not started or being set up)",
                    tree.unstarted
                        .iter()
                        .map(|d| d.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            };
            return Err(Error::Invalid(format!(
                "no run directories (with atoms.dump[.gz|.zst] and pairs.dump[.gz|.zst]) and no partial results (*{}) under {}{unstarted}",
                partial::SUFFIX,
                names.join(", ")
            )));
        }
        let partials = tree
            .files
            .iter()
            .map(|p| partial::read(p))
            .collect::<Result<Vec<_>>>()?;
        Ok(Inputs {
            runs: tree.runs,
            partials,
            unstarted: tree.unstarted,
            pruned,
            warnings: tree.warnings,
        })
    }

    /// The sources to sweep, sorted by run directory: every partial, and every run
    /// that no partial stands for. Refuses partials made with other options or
    /// another grid than `grid`, and any run given twice.
    pub fn sources(&self, options: &AnalyzeOptions, grid: &Grid) -> Result<Vec<RunSource>> {
        let wanted = options.sweep_spec(&grid.thresholds);
        self.check_partials(&wanted, options.thresholds.is_some())?;
        let mut sources: Vec<RunSource> = Vec::new();
        for run in &self.runs {
            if !self.stands_for(run)? {
                sources.push(RunSource::Dumps(Box::new(run.clone())));
            }
        }
        sources.extend(
            self.partials
                .iter()
                .map(|p| RunSource::Partial(Box::new(p.clone()))),
        );
        sources.sort_by(|a, b| a.dir().cmp(b.dir()));
        Ok(sources)
    }

    fn check_partials(&self, wanted: &SweepSpec, grid_given: bool) -> Result<()> {
        for (i, p) in self.partials.iter().enumerate() {
            if let Some(q) = self.partials[..i].iter().find(|q| q.options != p.options) {
                return Err(Error::Invalid(format!(
                    "partial results {} and {} were made with different options or thresholds (they differ in: {}): remake one of them",
                    q.path.display(),
                    p.path.display(),
                    q.options.differences(&p.options).join(", ")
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
            if grid_given && p.options.thresholds != wanted.thresholds {
                return Err(Error::Invalid(format!(
                    "partial result {} was made on another threshold grid than --thresholds: leave --thresholds out to use the partials' grid, or remake it",
                    p.path.display(),
                )));
            }
        }
        Ok(())
    }

    /// Run directories whose dumps were deleted and for which no partial among the
    /// inputs stands (none made from the deleted dumps): incomplete, with the reason
    /// naming the partials their record lists.
    pub fn pruned_without_partial(&self) -> Vec<(PathBuf, &DumpsDeleted)> {
        self.pruned
            .iter()
            .filter(|(_, record)| {
                !self
                    .partials
                    .iter()
                    .any(|p| p.identity.same_content(&record.dumps))
            })
            .map(|(dir, record)| (dir.clone(), record))
            .collect()
    }

    /// Whether a partial stands for `run` (one inside the run directory, made from
    /// its dumps); a partial of the same dumps elsewhere is the run given twice.
    fn stands_for(&self, run: &Run) -> Result<bool> {
        if self.partials.is_empty() {
            return Ok(false);
        }
        let identity = RunIdentity::of(run)?;
        let inside = self.partials.iter().find(|p| p.path.starts_with(&run.dir));
        let twin = self
            .partials
            .iter()
            .find(|p| p.identity.same_content(&identity));
        match (inside, twin) {
            (Some(p), Some(t)) if p.path == t.path => Ok(true),
            (_, Some(t)) => Err(Error::Invalid(format!(
                "run {} and partial result {} are the same run (the same dumps): give each run once",
                run.dir.display(),
                t.path.display()
            ))),
            (Some(p), None) => Err(Error::Invalid(format!(
                "partial result {} lies in run {} but was made from other dumps: remake it or remove it",
                p.path.display(),
                run.dir.display()
            ))),
            (None, None) => Ok(false),
        }
    }
}
