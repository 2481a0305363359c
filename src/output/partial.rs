//! Per-run partial results (`*.partial.h5`): everything the analysis of a set of runs
//! needs from one run, so that runs can be analysed one at a time (a SLURM analysis
//! task per run, a campaign that commits results instead of dumps) and merged later
//! with the same outputs, byte for byte, as one process reading every dump.
//!
//! A partial holds the run's [`RunData`] at full resolution (per frame and threshold:
//! wrap flags, largest and largest spanning cluster, chi sum; per frame: timestep,
//! first spanning force, bonds, mean force; size histograms; rigid twins; g(r) pair
//! counts per block at every threshold), the options and threshold grid it was made
//! with, the run's run.json, the identity of its dump files, and for N <= 2048 its
//! first frame (for Fig. 1). Layout and schema version: `docs/partials.md`.
//!
//! Safety: the file is written under a temporary name and renamed when complete, and
//! its `complete` attribute is written last; a reader refuses a file without it.

use crate::cell::Cell;
use crate::error::{Error, Result};
use crate::frame::analysis::{RunData, RunResult};
use crate::frame::correlation::{RadialBins, ThresholdPairCounts};
use crate::frame::critical::RunPairCounts;
use crate::frame::percolation::SIZE_BINS;
use crate::frame::{Contact, Frame};
use crate::output::Staged;
use crate::read::dump::Run;
use crate::reduce::curves::FrameObservables;
use hdf5::types::VarLenUnicode;
use ndarray::{Array1, Array2};
use serde::{Deserialize, Serialize};
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// Schema name in the root attribute `schema`.
pub const SCHEMA: &str = "shearperc-partial";
/// Version of the layout; readers refuse other versions.
pub const SCHEMA_VERSION: u32 = 1;
/// File name suffix by which inputs are recognised as partials.
pub const SUFFIX: &str = ".partial.h5";
/// Runs up to this N keep their first frame (for the Fig. 1 snapshot).
pub const SNAPSHOT_MAX_N: usize = 2048;
/// Bytes hashed at each end of a dump file for its identity.
const IDENTITY_BYTES: u64 = 1 << 16;

/// One input file's identity: size, modification time and FNV-1a hashes of its first
/// and last 64 KiB (the first and last frame of a text dump, or the gzip members
/// holding them).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileIdentity {
    /// Path as given.
    pub path: String,
    /// Size, bytes.
    pub size: u64,
    /// Modification time, ns since the Unix epoch (0 when unknown).
    pub mtime_ns: u128,
    /// FNV-1a 64 of the first bytes, hex.
    pub head: String,
    /// FNV-1a 64 of the last bytes, hex.
    pub tail: String,
}

impl FileIdentity {
    /// Identify `path`.
    pub fn of(path: &Path) -> Result<FileIdentity> {
        let mut f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        let meta = f.metadata().map_err(|e| Error::io(path, e))?;
        let size = meta.len();
        let mtime_ns = meta
            .modified()
            .ok()
            .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        let mut read_at = |offset: u64| -> Result<String> {
            let mut buf = Vec::new();
            f.seek(SeekFrom::Start(offset))
                .and_then(|_| (&mut f).take(IDENTITY_BYTES).read_to_end(&mut buf))
                .map_err(|e| Error::io(path, e))?;
            Ok(format!("{:016x}", fnv1a(&buf)))
        };
        let head = read_at(0)?;
        let tail = read_at(size.saturating_sub(IDENTITY_BYTES))?;
        Ok(FileIdentity {
            path: path.display().to_string(),
            size,
            mtime_ns,
            head,
            tail,
        })
    }

    /// The same content (size and both hashes), wherever it lives.
    pub fn same_content(&self, other: &FileIdentity) -> bool {
        self.size == other.size && self.head == other.head && self.tail == other.tail
    }
}

/// FNV-1a, 64 bit: a stable hash (unlike std's `DefaultHasher`, which may change
/// between Rust releases) for file identities.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    fnv1a_extend(FNV_OFFSET, bytes)
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// Continue an FNV-1a 64 hash `h` over `bytes`.
fn fnv1a_extend(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// FNV-1a 64 of a whole file, read in blocks.
pub fn fnv1a_file(path: &Path) -> Result<u64> {
    let mut f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut h = FNV_OFFSET;
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f.read(&mut buf).map_err(|e| Error::io(path, e))?;
        if n == 0 {
            return Ok(h);
        }
        h = fnv1a_extend(h, &buf[..n]);
    }
}

/// The identity of a run's inputs: its two dumps.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunIdentity {
    /// The atoms dump.
    pub atoms: FileIdentity,
    /// The pairs dump.
    pub pairs: FileIdentity,
}

impl RunIdentity {
    /// Identify a run's dumps.
    pub fn of(run: &Run) -> Result<RunIdentity> {
        Ok(RunIdentity {
            atoms: FileIdentity::of(&run.atoms)?,
            pairs: FileIdentity::of(&run.pairs)?,
        })
    }

    /// The same dumps' content.
    pub fn same_content(&self, other: &RunIdentity) -> bool {
        self.atoms.same_content(&other.atoms) && self.pairs.same_content(&other.pairs)
    }
}

pub use crate::read::dump::run::DUMPS_DELETED_FILE;

/// What `DUMPS_DELETED` records (JSON): the deleted dumps as they were, and the
/// partial results that were checked to hold every one of their frames.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct DumpsDeleted {
    /// The atoms and pairs dumps, as identified before deletion.
    pub dumps: RunIdentity,
    /// The verified partial results, as absolute paths when they were checked.
    pub partials: Vec<String>,
    /// Frames of the run (every planned frame, checked in each partial).
    pub frames: u64,
    /// Bytes deleted.
    pub bytes: u64,
    /// Which program deleted them, and when (seconds since the Unix epoch).
    pub deleted_by: String,
    pub unix_time: u64,
}

impl DumpsDeleted {
    /// The record in `dir`, if there is one; an unreadable record is an error naming it.
    pub fn read(dir: &Path) -> Result<Option<DumpsDeleted>> {
        let path = dir.join(DUMPS_DELETED_FILE);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(Error::io(&path, e)),
        };
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| Error::input(&path, format!("not a readable DUMPS_DELETED record: {e}")))
    }
}

/// Everything a partial's content depends on besides the dumps; partials merge only
/// when these agree exactly.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartialOptions {
    /// Threshold grid, ascending, as f64 bit patterns (exact comparison).
    pub thresholds: Vec<u64>,
    /// Unit of the thresholds ("force": absolute f_t in Kn d0).
    pub threshold_unit: String,
    /// Pair column roles given on the command line, if any.
    pub pair_columns: Option<crate::read::dump::PairColumns>,
    /// Frame limit per run.
    pub max_frames: Option<usize>,
    /// Rigid clusters swept too.
    pub rigidity: bool,
    /// g(r) options (None: no pair counts).
    pub critical: Option<crate::frame::critical::CriticalOptions>,
}

impl PartialOptions {
    /// Names of the options in which `self` and `other` differ.
    pub fn differences(&self, other: &PartialOptions) -> Vec<&'static str> {
        let mut d = Vec::new();
        if self.thresholds != other.thresholds {
            d.push("threshold grid");
        }
        if self.threshold_unit != other.threshold_unit {
            d.push("threshold unit");
        }
        if self.pair_columns != other.pair_columns {
            d.push("--pair-columns");
        }
        if self.max_frames != other.max_frames {
            d.push("--max-frames");
        }
        if self.rigidity != other.rigidity {
            d.push("--rigidity");
        }
        if self.critical != other.critical {
            d.push(
                "g(r) options (--no-critical, --gr-bins, --gr-references, --critical-block-frames)",
            );
        }
        d
    }
}

/// A partial read back.
#[derive(Clone, Debug)]
pub struct Partial {
    /// The file.
    pub path: PathBuf,
    /// The run's result, as computed from its dumps.
    pub result: RunResult,
    /// The options it was made with.
    pub options: PartialOptions,
    /// Its dumps' identity.
    pub identity: RunIdentity,
    /// The first frame, for runs up to [`SNAPSHOT_MAX_N`].
    pub first_frame: Option<Frame>,
}

impl Partial {
    /// The threshold grid.
    pub fn thresholds(&self) -> Vec<f64> {
        self.options
            .thresholds
            .iter()
            .map(|&b| f64::from_bits(b))
            .collect()
    }
}

fn h5(path: &Path) -> impl Fn(hdf5::Error) -> Error + '_ {
    move |e| Error::input(path, format!("HDF5: {e}"))
}

fn set_str(loc: &hdf5::Location, name: &str, v: &str) -> hdf5::Result<()> {
    let s: VarLenUnicode = v.parse().map_err(|e| hdf5::Error::from(format!("{e:?}")))?;
    loc.new_attr::<VarLenUnicode>()
        .create(name)?
        .write_scalar(&s)
}

fn get_str(loc: &hdf5::Location, name: &str) -> hdf5::Result<String> {
    Ok(loc
        .attr(name)?
        .read_scalar::<VarLenUnicode>()?
        .as_str()
        .to_string())
}

fn json<T: Serialize>(v: &T) -> String {
    serde_json::to_string(v).expect("plain data serialises")
}

/// Write a compressed dataset (shuffle + deflate: the per-frame flags and sizes
/// compress to a few bytes per value).
fn put<'a, T: hdf5::H5Type + 'a, D: ndarray::Dimension>(
    g: &hdf5::Group,
    name: &str,
    data: impl Into<ndarray::ArrayView<'a, T, D>>,
) -> hdf5::Result<()> {
    let view = data.into();
    if view.is_empty() {
        g.new_dataset_builder().with_data(view).create(name)?;
    } else {
        g.new_dataset_builder()
            .shuffle()
            .deflate(6)
            .with_data(view)
            .create(name)?;
    }
    Ok(())
}

fn write_observables(g: &hdf5::Group, frames: &[FrameObservables], k: usize) -> hdf5::Result<()> {
    let f = frames.len();
    let flags = |pick: fn(&FrameObservables) -> &Vec<bool>| {
        Array2::from_shape_fn((f, k), |(i, t)| pick(&frames[i])[t] as u8)
    };
    put(g, "wrap_x", &flags(|o| &o.wrap_x))?;
    put(g, "wrap_y", &flags(|o| &o.wrap_y))?;
    put(g, "wrap_both", &flags(|o| &o.wrap_both))?;
    put(
        g,
        "largest",
        &Array2::from_shape_fn((f, k), |(i, t)| frames[i].largest[t]),
    )?;
    put(
        g,
        "largest_wrap",
        &Array2::from_shape_fn((f, k), |(i, t)| frames[i].largest_wrap[t]),
    )?;
    put(
        g,
        "chi_sum",
        &Array2::from_shape_fn((f, k), |(i, t)| frames[i].chi_sum[t]),
    )?;
    // Optional (added after schema version 1 was fixed; older partials lack it and
    // their groups then have no chi_ns): only when every frame measured it.
    if f > 0 && frames.iter().all(|o| o.chi_ns_sum.len() == k) {
        put(
            g,
            "chi_ns_sum",
            &Array2::from_shape_fn((f, k), |(i, t)| frames[i].chi_ns_sum[t]),
        )?;
    }
    Ok(())
}

fn read_observables(g: &hdf5::Group, k: usize) -> hdf5::Result<Vec<FrameObservables>> {
    let u8s = |n: &str| g.dataset(n)?.read_2d::<u8>();
    let (wx, wy, wb) = (u8s("wrap_x")?, u8s("wrap_y")?, u8s("wrap_both")?);
    let largest = g.dataset("largest")?.read_2d::<u32>()?;
    let largest_wrap = g.dataset("largest_wrap")?.read_2d::<u32>()?;
    let chi = g.dataset("chi_sum")?.read_2d::<f64>()?;
    let chi_ns = match g.dataset("chi_ns_sum") {
        Ok(d) => Some(d.read_2d::<f64>()?),
        Err(_) => None,
    };
    let f = wx.nrows();
    if let Some(a) = &chi_ns {
        if a.dim() != (f, k) {
            return Err(hdf5::Error::from(format!(
                "chi_ns_sum of shape {:?}, expected ({f}, {k})",
                a.dim()
            )));
        }
    }
    for a in [
        wy.dim(),
        wb.dim(),
        largest.dim(),
        largest_wrap.dim(),
        chi.dim(),
    ] {
        if a != (f, k) && !(f == 0 && a.0 == 0) {
            return Err(hdf5::Error::from(format!(
                "observables of shape {a:?}, expected ({f}, {k})"
            )));
        }
    }
    Ok((0..f)
        .map(|i| FrameObservables {
            wrap_x: wx.row(i).iter().map(|&v| v != 0).collect(),
            wrap_y: wy.row(i).iter().map(|&v| v != 0).collect(),
            wrap_both: wb.row(i).iter().map(|&v| v != 0).collect(),
            largest: largest.row(i).to_vec(),
            largest_wrap: largest_wrap.row(i).to_vec(),
            chi_sum: chi.row(i).to_vec(),
            chi_ns_sum: chi_ns.as_ref().map_or(Vec::new(), |a| a.row(i).to_vec()),
        })
        .collect())
}

/// Write the partial of one analysed run to `dest` (atomically: a killed writer
/// leaves no file under `dest`).
pub fn write(
    dest: &Path,
    result: &RunResult,
    options: &PartialOptions,
    identity: &RunIdentity,
    first_frame: Option<&Frame>,
) -> Result<PathBuf> {
    let staged = Staged::new(dest);
    write_file(staged.path(), result, options, identity, first_frame).map_err(h5(dest))?;
    staged.commit()
}

fn write_file(
    path: &Path,
    r: &RunResult,
    options: &PartialOptions,
    identity: &RunIdentity,
    first_frame: Option<&Frame>,
) -> hdf5::Result<()> {
    let file = hdf5::File::create(path)?;
    let d: &RunData = &r.data;
    let k = options.thresholds.len();
    set_str(&file, "schema", SCHEMA)?;
    file.new_attr::<u32>()
        .create("schema_version")?
        .write_scalar(&SCHEMA_VERSION)?;
    set_str(&file, "shearperc_version", env!("CARGO_PKG_VERSION"))?;
    set_str(&file, "run", &r.run.dir.display().to_string())?;
    set_str(&file, "atoms", &r.run.atoms.display().to_string())?;
    set_str(&file, "pairs", &r.run.pairs.display().to_string())?;
    let run_json = std::fs::read_to_string(r.run.dir.join("run.json")).unwrap_or_default();
    set_str(&file, "run_json", &run_json)?;
    set_str(&file, "options", &json(options))?;
    set_str(&file, "identity", &json(identity))?;
    set_str(&file, "truncations", &json(&d.truncations))?;
    if let Some(done) = r.run.done {
        // whether the run's DONE marker existed when it was swept (absent: run.json
        // names none, or a partial written before this attribute)
        file.new_attr::<u8>()
            .create("done")?
            .write_scalar(&(done as u8))?;
    }
    file.new_attr::<u64>()
        .create("n_particles")?
        .write_scalar(&(d.n_particles as u64))?;
    let thresholds: Vec<f64> = options
        .thresholds
        .iter()
        .map(|&b| f64::from_bits(b))
        .collect();
    put(&file, "thresholds", &Array1::from(thresholds))?;
    put(&file, "timesteps", &Array1::from(d.timesteps.clone()))?;
    let fsf: Vec<f64> = d
        .first_spanning_force
        .iter()
        .map(|f| f.unwrap_or(f64::NAN))
        .collect();
    put(&file, "first_spanning_force", &Array1::from(fsf))?;
    put(&file, "bonds", &Array1::from(d.bonds.clone()))?;
    put(&file, "mean_force", &Array1::from(d.mean_force.clone()))?;
    let hist = Array2::from_shape_fn((d.size_histogram.len(), SIZE_BINS), |(t, b)| {
        d.size_histogram[t][b]
    });
    put(&file, "size_histogram", &hist)?;
    write_observables(&file.create_group("frames")?, &d.frames, k)?;
    if options.rigidity {
        write_observables(&file.create_group("rigid_frames")?, &d.rigid_frames, k)?;
    }
    if let Some(pc) = &d.pair_counts {
        let g = file.create_group("pair_counts")?;
        g.new_attr::<u64>()
            .create("block_frames")?
            .write_scalar(&(pc.block_frames as u64))?;
        g.new_attr::<u64>()
            .create("references")?
            .write_scalar(&(pc.references as u64))?;
        put(&g, "r_edges", &Array1::from(pc.bins.edges.clone()))?;
        let nb = pc.bins.len();
        let pairs = Array2::from_shape_fn((pc.blocks.len(), nb), |(i, b)| pc.blocks[i].pairs[b]);
        let connected = Array2::from_shape_fn((pc.blocks.len(), k * nb), |(i, c)| {
            pc.blocks[i].connected[c]
        });
        put(&g, "pairs", &pairs)?;
        put(&g, "connected", &connected)?;
    }
    if let Some(frame) = first_frame {
        let g = file.create_group("first_frame")?;
        g.new_attr::<i64>()
            .create("timestep")?
            .write_scalar(&frame.timestep)?;
        let c = &frame.cell;
        put(
            &g,
            "cell",
            &Array1::from(vec![c.origin[0], c.origin[1], c.lx, c.ly, c.xy]),
        )?;
        put(&g, "ids", &Array1::from(frame.ids.clone()))?;
        let n = frame.positions.len();
        put(
            &g,
            "positions",
            &Array2::from_shape_fn((n, 2), |(i, a)| frame.positions[i][a]),
        )?;
        if let Some(radii) = &frame.radii {
            put(&g, "radii", &Array1::from(radii.clone()))?;
        }
        let m = frame.contacts.len();
        put(
            &g,
            "contact_nodes",
            &Array2::from_shape_fn((m, 2), |(i, a)| {
                if a == 0 {
                    frame.contacts[i].i
                } else {
                    frame.contacts[i].j
                }
            }),
        )?;
        let forces: Vec<f64> = frame.contacts.iter().map(|c| c.force).collect();
        put(&g, "contact_forces", &Array1::from(forces))?;
    }
    // Last: the mark of a finished file.
    file.new_attr::<u8>()
        .create("complete")?
        .write_scalar(&1u8)?;
    file.close()?;
    Ok(())
}

/// Is `path` named like a partial?
pub fn is_partial_name(path: &Path) -> bool {
    path.file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.ends_with(SUFFIX) && !n.starts_with('.'))
}

/// Read a partial, refusing unfinished files, other schemas and other versions.
pub fn read(path: &Path) -> Result<Partial> {
    let file = crate::output::results_h5::open_finished(path)
        .map_err(|e| Error::input(path, format!("not a readable partial result (HDF5: {e})")))?;
    let schema = get_str(&file, "schema").unwrap_or_default();
    if schema != SCHEMA {
        return Err(Error::input(
            path,
            format!("not a shearperc partial result (schema {schema:?}, expected {SCHEMA:?})"),
        ));
    }
    let version = file
        .attr("schema_version")
        .and_then(|a| a.read_scalar::<u32>())
        .map_err(h5(path))?;
    if version != SCHEMA_VERSION {
        return Err(Error::input(
            path,
            format!(
                "partial schema version {version}, this shearperc reads version {SCHEMA_VERSION}: \
                 remake it from its run with this version"
            ),
        ));
    }
    if file
        .attr("complete")
        .and_then(|a| a.read_scalar::<u8>())
        .ok()
        != Some(1)
    {
        return Err(Error::input(
            path,
            "unfinished partial (its writer stopped before the end): remake it",
        ));
    }
    read_body(path, &file).map_err(h5(path))?
}

fn parse_json<T: for<'de> Deserialize<'de>>(path: &Path, what: &str, text: &str) -> Result<T> {
    serde_json::from_str(text)
        .map_err(|e| Error::input(path, format!("partial: invalid {what} attribute: {e}")))
}

fn read_body(path: &Path, file: &hdf5::File) -> hdf5::Result<Result<Partial>> {
    let options: PartialOptions = match parse_json(path, "options", &get_str(file, "options")?) {
        Ok(o) => o,
        Err(e) => return Ok(Err(e)),
    };
    let identity: RunIdentity = match parse_json(path, "identity", &get_str(file, "identity")?) {
        Ok(o) => o,
        Err(e) => return Ok(Err(e)),
    };
    let truncations = match parse_json(path, "truncations", &get_str(file, "truncations")?) {
        Ok(o) => o,
        Err(e) => return Ok(Err(e)),
    };
    let k = options.thresholds.len();
    let n_particles = file.attr("n_particles")?.read_scalar::<u64>()? as usize;
    let hist = file.dataset("size_histogram")?.read_2d::<f64>()?;
    let size_histogram = hist
        .rows()
        .into_iter()
        .map(|row| {
            let mut a = [0.0; SIZE_BINS];
            for (x, v) in a.iter_mut().zip(row) {
                *x = *v;
            }
            a
        })
        .collect();
    let pair_counts = match file.group("pair_counts") {
        Ok(g) => {
            let bins = RadialBins {
                edges: g.dataset("r_edges")?.read_raw::<f64>()?,
            };
            let pairs = g.dataset("pairs")?.read_2d::<f64>()?;
            let connected = g.dataset("connected")?.read_2d::<f64>()?;
            Some(RunPairCounts {
                block_frames: g.attr("block_frames")?.read_scalar::<u64>()? as usize,
                references: g.attr("references")?.read_scalar::<u64>()? as usize,
                blocks: pairs
                    .rows()
                    .into_iter()
                    .zip(connected.rows())
                    .map(|(p, c)| ThresholdPairCounts {
                        pairs: p.to_vec(),
                        connected: c.to_vec(),
                    })
                    .collect(),
                bins,
            })
        }
        Err(_) => None,
    };
    let data = RunData {
        n_particles,
        timesteps: file.dataset("timesteps")?.read_raw::<i64>()?,
        frames: read_observables(&file.group("frames")?, k)?,
        first_spanning_force: file
            .dataset("first_spanning_force")?
            .read_raw::<f64>()?
            .into_iter()
            .map(|f| (!f.is_nan()).then_some(f))
            .collect(),
        bonds: file.dataset("bonds")?.read_raw::<u32>()?,
        mean_force: file.dataset("mean_force")?.read_raw::<f64>()?,
        truncations,
        size_histogram,
        rigid_frames: match file.group("rigid_frames") {
            Ok(g) => read_observables(&g, k)?,
            Err(_) => Vec::new(),
        },
        pair_counts,
        discarded_frames: 0,
    };
    let run_json = get_str(file, "run_json")?;
    let config = if run_json.trim().is_empty() {
        None
    } else {
        match parse_json(path, "run_json", &run_json) {
            Ok(c) => Some(c),
            Err(e) => return Ok(Err(e)),
        }
    };
    let run = Run {
        dir: PathBuf::from(get_str(file, "run")?),
        atoms: PathBuf::from(get_str(file, "atoms")?),
        pairs: PathBuf::from(get_str(file, "pairs")?),
        config,
        done: file
            .attr("done")
            .and_then(|a| a.read_scalar::<u8>())
            .ok()
            .map(|v| v != 0),
    };
    let first_frame = match file.group("first_frame") {
        Ok(g) => Some(read_frame(&g)?),
        Err(_) => None,
    };
    Ok(Ok(Partial {
        path: path.to_path_buf(),
        result: RunResult::new(&run, data),
        options,
        identity,
        first_frame,
    }))
}

fn read_frame(g: &hdf5::Group) -> hdf5::Result<Frame> {
    let c = g.dataset("cell")?.read_raw::<f64>()?;
    if c.len() != 5 {
        return Err(hdf5::Error::from("first_frame/cell must hold 5 numbers"));
    }
    let positions = g.dataset("positions")?.read_2d::<f64>()?;
    let nodes = g.dataset("contact_nodes")?.read_2d::<u32>()?;
    let forces = g.dataset("contact_forces")?.read_raw::<f64>()?;
    Ok(Frame {
        timestep: g.attr("timestep")?.read_scalar::<i64>()?,
        cell: Cell::tilted([c[0], c[1]], c[2], c[3], c[4]),
        ids: g.dataset("ids")?.read_raw::<u64>()?,
        positions: positions.rows().into_iter().map(|r| [r[0], r[1]]).collect(),
        radii: g.dataset("radii").and_then(|d| d.read_raw::<f64>()).ok(),
        contacts: nodes
            .rows()
            .into_iter()
            .zip(forces)
            .map(|(n, force)| Contact {
                i: n[0],
                j: n[1],
                force,
            })
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_reference_values() {
        // Published FNV-1a 64 test vectors.
        assert_eq!(fnv1a(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x85944171f73967e8);
    }

    #[test]
    fn partial_names() {
        assert!(is_partial_name(Path::new("runs/a/analysis.partial.h5")));
        assert!(!is_partial_name(Path::new(
            "runs/a/.analysis.partial.h5.partial-12"
        )));
        assert!(!is_partial_name(Path::new("results.h5")));
    }
}
