//! A run directory: `atoms.dump[.gz|.zst]`, `pairs.dump[.gz|.zst]` and optionally `run.json`
//! (SPEC §7). Runs are found recursively; their frames are matched by timestep.

use super::frame::{assemble, PairColumns};
use super::reader::{DumpReader, RawFrame};
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::frame::Truncation;
use crate::read::run_json::RunConfig;
use std::path::{Path, PathBuf};

/// A run directory and what is known about it.
#[derive(Clone, Debug)]
pub struct Run {
    /// The directory.
    pub dir: PathBuf,
    /// Its atoms dump.
    pub atoms: PathBuf,
    /// Its pairs dump.
    pub pairs: PathBuf,
    /// run.json, if present.
    pub config: Option<RunConfig>,
    /// run.json's text as read when the run was opened (for a partial result: as
    /// recorded when it was swept); empty when there is none. The cache key hashes it
    /// and a partial records it.
    pub run_json: String,
    /// Whether the DONE marker that run.json names (`files.done`) exists; None when
    /// run.json names none (dumps not made by our decks), or, for a partial result,
    /// when the partial did not record it.
    pub done: Option<bool>,
}

fn dump_in(dir: &Path, stem: &str) -> Option<PathBuf> {
    [
        format!("{stem}.dump"),
        format!("{stem}.dump.gz"),
        format!("{stem}.dump.zst"),
    ]
    .into_iter()
    .map(|n| dir.join(n))
    .find(|p| p.is_file())
}

impl Run {
    /// Open the run in `dir` (which must hold both dumps, each once).
    pub fn open(dir: &Path) -> Result<Run> {
        for stem in ["atoms", "pairs"] {
            let present: Vec<String> = ["dump", "dump.gz", "dump.zst"]
                .iter()
                .map(|ext| format!("{stem}.{ext}"))
                .filter(|name| dir.join(name).is_file())
                .collect();
            if present.len() > 1 {
                return Err(Error::input(
                    dir,
                    format!(
                        "holds both {}: remove the one(s) that are not this run's",
                        present.join(" and ")
                    ),
                ));
            }
        }

        let atoms = dump_in(dir, "atoms").ok_or_else(|| {
            Error::input(
                dir,
                "no atoms.dump, atoms.dump.gz or atoms.dump.zst in this run directory",
            )
        })?;
        let pairs = dump_in(dir, "pairs").ok_or_else(|| {
            Error::input(
                dir,
                "no pairs.dump, pairs.dump.gz or pairs.dump.zst in this run directory",
            )
        })?;
        let (config, run_json) = match RunConfig::read_with_text(dir)? {
            Some((config, text)) => (Some(config), text),
            None => (None, String::new()),
        };
        let done = config
            .as_ref()
            .and_then(|c| c.files.as_ref())
            .and_then(|f| f.done.as_ref())
            .map(|name| dir.join(name).is_file());
        Ok(Run {
            dir: dir.to_path_buf(),
            atoms,
            pairs,
            config,
            run_json,
            done,
        })
    }

    /// The pair column roles: the command line's, else run.json's, else `id1 id2 force`.
    pub fn pair_columns(&self, cli: Option<&PairColumns>) -> PairColumns {
        cli.cloned()
            .or_else(|| {
                self.config
                    .as_ref()
                    .and_then(|c| c.columns.as_ref())
                    .and_then(|c| c.pairs.clone())
            })
            .unwrap_or_default()
    }

    /// Stream the run's frames.
    pub fn frames(&self, cli_columns: Option<&PairColumns>) -> Result<RunFrames> {
        Ok(RunFrames {
            atoms: DumpReader::open(&self.atoms)?,
            pairs: DumpReader::open(&self.pairs)?,
            roles: self.pair_columns(cli_columns),
            last_timestep: None,
        })
    }
}

/// Find run directories under `paths` (each a run directory or a tree of them),
/// sorted by path. A directory holding an atoms dump without a pairs dump (or the
/// reverse) is an error, not silently skipped.
pub fn discover(paths: &[PathBuf]) -> Result<Vec<Run>> {
    let runs = discover_any(paths)?;
    if runs.is_empty() {
        let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
        return Err(Error::Invalid(format!(
            "no run directories (with atoms.dump[.gz|.zst] and pairs.dump[.gz|.zst]) under {}",
            names.join(", ")
        )));
    }
    Ok(runs)
}

/// [`discover`], where finding no run is not an error (the inputs may hold only
/// partial results).
pub fn discover_any(paths: &[PathBuf]) -> Result<Vec<Run>> {
    Ok(discover_tree(paths, |_| false)?.runs)
}

/// What a walk over the inputs found.
#[derive(Debug, Default)]
pub struct Tree {
    /// Run directories, sorted by path.
    pub runs: Vec<Run>,
    /// Files the caller asked for (`wanted`), anywhere below the inputs, also inside
    /// run directories; sorted.
    pub files: Vec<PathBuf>,
    /// Directories with a run.json but no dumps yet (a run not started, or being
    /// set up), sorted.
    pub unstarted: Vec<PathBuf>,
    /// Run directories whose dumps were deleted once partial results stood for them
    /// (a [`DUMPS_DELETED_FILE`] record, no dumps), sorted.
    pub pruned: Vec<PathBuf>,
    /// Aliases counted once (a symlink to a run, a run given twice, a symlink loop).
    pub warnings: Vec<String>,
}

/// The record a run directory keeps once `shearperc prune` deleted its dumps (JSON;
/// `output::partial::DumpsDeleted`).
pub const DUMPS_DELETED_FILE: &str = "DUMPS_DELETED";

/// The one walk over the inputs: run directories (each a directory holding an atoms
/// or a pairs dump; the directories inside a run are searched for files only) and the
/// files for which `wanted` holds. Every directory and file is taken once, by its
/// (device, inode) and its canonical path: a run reached again through an alias
/// (`latest -> run1`), given twice (`run ./run /abs/run`) or inside a symlink loop
/// counts once, with a warning, and a loop ends instead of recursing forever. The
/// first path by which a run is reached names it (real directories before symlinks).
pub fn discover_tree(paths: &[PathBuf], wanted: impl Fn(&Path) -> bool) -> Result<Tree> {
    let mut walk = Walk {
        wanted: &wanted,
        seen: std::collections::HashMap::new(),
        run_dirs: Vec::new(),
        tree: Tree::default(),
    };
    for p in paths {
        if !p.exists() {
            return Err(Error::input(p, "no such file or directory"));
        }
        if p.is_file() {
            if wanted(p) {
                walk.file(p)?;
                continue;
            }
            return Err(Error::input(
                p,
                "expected a run directory (holding atoms.dump and pairs.dump), got a file",
            ));
        }
        walk.dir(p, false)?;
    }
    let mut tree = walk.tree;
    walk.run_dirs.sort();
    tree.runs = walk
        .run_dirs
        .iter()
        .map(|d| Run::open(d))
        .collect::<Result<_>>()?;
    tree.files.sort();
    tree.unstarted.sort();
    tree.pruned.sort();
    Ok(tree)
}

struct Walk<'a> {
    wanted: &'a dyn Fn(&Path) -> bool,
    /// (device, inode) -> the path by which it was first reached
    seen: std::collections::HashMap<(u64, u64), PathBuf>,
    run_dirs: Vec<PathBuf>,
    tree: Tree,
}

impl Walk<'_> {
    /// Whether `path` is new (not reached before by another path); warns when not.
    fn first_visit(&mut self, path: &Path) -> Result<bool> {
        use std::os::unix::fs::MetadataExt;
        // (device, inode) of what the path leads to: the same for every path to it,
        // its canonical path included, and for hard links and bind mounts too
        let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
        let key = (meta.dev(), meta.ino());
        let Some(first) = self.seen.get(&key).cloned() else {
            self.seen.insert(key, path.to_path_buf());
            return Ok(true);
        };
        if self.is_counted(&first) {
            self.tree.warnings.push(format!(
                "{} is {} again (an alias, a repeated input or a symlink loop): counted once",
                path.display(),
                first.display()
            ));
        }
        Ok(false)
    }

    /// Whether a path reached before holds something the analysis uses (only
    /// aliases of those are worth a warning; a loop back to a plain directory is not).
    fn is_counted(&self, first: &Path) -> bool {
        self.run_dirs.iter().any(|d| d == first)
            || self.tree.files.iter().any(|f| f == first)
            || self.run_dirs.iter().any(|d| d.starts_with(first))
    }

    fn file(&mut self, path: &Path) -> Result<()> {
        if self.first_visit(path)? {
            self.tree.files.push(path.to_path_buf());
        }
        Ok(())
    }

    fn dir(&mut self, dir: &Path, in_run: bool) -> Result<()> {
        if !self.first_visit(dir)? {
            return Ok(());
        }
        let is_run =
            !in_run && (dump_in(dir, "atoms").is_some() || dump_in(dir, "pairs").is_some());
        let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
        let mut paths: Vec<PathBuf> = entries
            .map(|e| e.map(|e| e.path()).map_err(|e| Error::io(dir, e)))
            .collect::<Result<_>>()?;
        if is_run {
            self.run_dirs.push(dir.to_path_buf());
        } else if !in_run && dir.join(DUMPS_DELETED_FILE).is_file() {
            self.tree.pruned.push(dir.to_path_buf());
        } else if !in_run
            && crate::read::run_json::exists(dir)
            && !paths.iter().any(|p| p.is_file() && (self.wanted)(p))
        {
            // A run.json beside a partial result is a finished run kept as its partial
            // (the campaign's results layout), not a run not started.
            self.tree.unstarted.push(dir.to_path_buf());
        }
        // real directories before symlinks, so that a run is named by its own path
        // rather than by an alias of it
        paths.sort_by_key(|p| (p.is_symlink(), p.clone()));
        for p in paths {
            // what the entry leads to; an error other than a dangling link (a path
            // longer than PATH_MAX, no permission) is the user's to see, not a skip
            let meta = match std::fs::metadata(&p) {
                Ok(m) => m,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound && p.is_symlink() => {
                    self.tree.warnings.push(format!(
                        "{}: a symbolic link to nothing, skipped",
                        p.display()
                    ));
                    continue;
                }
                Err(e) => return Err(Error::io(&p, e)),
            };
            if meta.is_dir() {
                self.dir(&p, in_run || is_run)?;
            } else if meta.is_file() && (self.wanted)(&p) {
                self.file(&p)?;
            }
        }
        Ok(())
    }
}

/// The raw frames of one timestep from both dumps.
pub struct RawPair {
    /// Atoms frame.
    pub atoms: RawFrame,
    /// Pairs frame.
    pub pairs: RawFrame,
}

/// Iterator over a run's frames, matched by timestep.
pub struct RunFrames {
    atoms: DumpReader,
    pairs: DumpReader,
    roles: PairColumns,
    last_timestep: Option<i64>,
}

impl RunFrames {
    /// The next matched raw frames, or None at the end of either file.
    pub fn next_raw(&mut self) -> Result<Option<RawPair>> {
        let a = self.atoms.next_frame()?;
        let p = self.pairs.next_frame()?;
        match (a, p) {
            (Some(a), Some(p)) => {
                if a.timestep != p.timestep {
                    return Err(Error::input(
                        self.pairs.path(),
                        format!(
                            "frames do not match: {}:{} is timestep {}, {}:{} is timestep {} (the two dumps must share every timestep)",
                            self.atoms.path().display(),
                            a.first_line,
                            a.timestep,
                            self.pairs.path().display(),
                            p.first_line,
                            p.timestep
                        ),
                    ));
                }
                if let Some(prev) = self.last_timestep {
                    if a.timestep <= prev {
                        return Err(Error::parse(
                            self.atoms.path(),
                            a.first_line,
                            format!("timestep {} does not increase (previous {prev}); was a restarted run appended twice?", a.timestep),
                        ));
                    }
                }
                self.last_timestep = Some(a.timestep);
                Ok(Some(RawPair { atoms: a, pairs: p }))
            }
            (None, None) => Ok(None),
            (Some(a), None) if self.pairs.truncation().is_none() => Err(Error::input(
                self.pairs.path(),
                format!(
                    "ends before timestep {} of {}:{}",
                    a.timestep,
                    self.atoms.path().display(),
                    a.first_line
                ),
            )),
            (None, Some(p)) if self.atoms.truncation().is_none() => Err(Error::input(
                self.atoms.path(),
                format!(
                    "ends before timestep {} of {}:{}",
                    p.timestep,
                    self.pairs.path().display(),
                    p.first_line
                ),
            )),
            // One file's last frame was truncated: the complete partner is dropped too.
            _ => Ok(None),
        }
    }

    /// Assemble a raw pair into a frame (pure; may run on any thread).
    pub fn assemble(&self, raw: &RawPair) -> Result<Frame> {
        assemble(
            self.atoms.path(),
            &raw.atoms,
            self.pairs.path(),
            &raw.pairs,
            &self.roles,
        )
    }

    /// Paths and roles needed to assemble frames elsewhere.
    pub fn assembler(&self) -> Assembler {
        Assembler {
            atoms: self.atoms.path().to_path_buf(),
            pairs: self.pairs.path().to_path_buf(),
            roles: self.roles.clone(),
        }
    }

    /// Truncated frames dropped at the end of either file.
    pub fn truncations(&self) -> Vec<Truncation> {
        [self.atoms.truncation(), self.pairs.truncation()]
            .into_iter()
            .flatten()
            .cloned()
            .collect()
    }
}

impl crate::frame::FrameSource for RunFrames {
    type Raw = RawPair;
    type Assembler = Assembler;
    fn next_raw(&mut self) -> Result<Option<RawPair>> {
        RunFrames::next_raw(self)
    }
    fn assembler(&self) -> Assembler {
        RunFrames::assembler(self)
    }
    fn truncations(&self) -> Vec<Truncation> {
        RunFrames::truncations(self)
    }
}

impl crate::frame::AssembleFrame<RawPair> for Assembler {
    fn assemble(&self, raw: &RawPair) -> Result<Frame> {
        Assembler::assemble(self, raw)
    }
}

impl Iterator for RunFrames {
    type Item = Result<Frame>;
    fn next(&mut self) -> Option<Result<Frame>> {
        match self.next_raw() {
            Ok(Some(raw)) => Some(self.assemble(&raw)),
            Ok(None) => None,
            Err(e) => Some(Err(e)),
        }
    }
}

/// What a worker thread needs to assemble frames of one run.
#[derive(Clone, Debug)]
pub struct Assembler {
    atoms: PathBuf,
    pairs: PathBuf,
    roles: PairColumns,
}

impl Assembler {
    /// Assemble one matched raw pair.
    pub fn assemble(&self, raw: &RawPair) -> Result<Frame> {
        assemble(
            &self.atoms,
            &raw.atoms,
            &self.pairs,
            &raw.pairs,
            &self.roles,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Aliases, repeated inputs and symlink loops count each run once and end
    /// (issue 13: a loop and an alias counted one run 41 times; two loops hung).
    #[cfg(unix)]
    #[test]
    fn runs_are_deduplicated_by_canonical_path() {
        use crate::read::dump::writer::{write_run, WriteOptions};
        use crate::read::lattice::{lattice_frames, LatticeKind};
        use std::os::unix::fs::symlink;
        let root = tempfile::tempdir().unwrap();
        let tree = root.path().join("tree");
        let run1 = tree.join("run1");
        let frames = lattice_frames(LatticeKind::Square, 4, 1, 1);
        write_run(
            &run1,
            &frames,
            &WriteOptions::default(),
            serde_json::json!({"n_particles": 16}),
        )
        .unwrap();
        symlink(&run1, tree.join("latest")).unwrap();
        std::fs::create_dir(tree.join("sub")).unwrap();
        symlink(&tree, tree.join("sub").join("back")).unwrap();
        symlink(tree.join("sub"), tree.join("sub").join("again")).unwrap();
        let inputs = vec![
            tree.clone(),
            run1.clone(),
            tree.join("sub").join("..").join("run1"),
            tree.join("latest"),
        ];
        let h5 = |p: &Path| p.extension().is_some_and(|e| e == "h5");
        let found = discover_tree(&inputs, h5).unwrap();
        let runs = &found.runs;
        assert_eq!(
            runs.len(),
            1,
            "{:?}",
            runs.iter().map(|r| &r.dir).collect::<Vec<_>>()
        );
        assert_eq!(runs[0].dir, run1);
        // each alias of the run is named in a warning
        for alias in ["latest", "sub/../run1"] {
            assert!(
                found
                    .warnings
                    .iter()
                    .any(|w| w.contains(alias) && w.contains("counted once")),
                "{alias}: {:?}",
                found.warnings
            );
        }
        // files inside runs and behind loops count once too, and a hard link (same
        // device and inode, another path) is the same file
        std::fs::write(run1.join("a.h5"), b"x").unwrap();
        std::fs::hard_link(run1.join("a.h5"), tree.join("b.h5")).unwrap();
        // a directory with run.json but no dumps is a run not started
        std::fs::create_dir(tree.join("later")).unwrap();
        std::fs::write(tree.join("later").join("run.json"), "{}").unwrap();
        let again = discover_tree(&inputs, h5).unwrap();
        assert_eq!(again.files.len(), 1, "{:?}", again.files);
        assert_eq!(again.unstarted, vec![tree.join("later")]);
        assert_eq!(again.runs.len(), 1);
    }
}
