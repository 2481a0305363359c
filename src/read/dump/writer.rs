//! Writing frames as LAMMPS text dumps (the same layout our decks produce), for
//! synthetic data (lattices) and for invariance tests: the same physical frame
//! written with shuffled rows, swapped pair ids, relabelled ids, a flipped cell
//! description, or gzip must analyze to identical numbers.

use crate::cell::Cell;
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::number::fmt_f64;
use std::io::Write;
use std::path::Path;

/// How to write a frame (all variants describe the same physical configuration).
#[derive(Clone, Debug, Default)]
pub struct WriteOptions {
    /// Gzip the dumps (`.dump.gz`).
    pub gzip: bool,
    /// Zstd the dumps (`.dump.zst`), one zstd frame per dump frame like our decks'
    /// concatenated per-frame files (ignored with `gzip`).
    pub zstd: bool,
    /// Permutation seed for atom and pair rows (None: in order).
    pub shuffle_seed: Option<u64>,
    /// Write each pair as (id2, id1).
    pub swap_pair_ids: bool,
    /// Map node k to this LAMMPS id (None: ids as in the frame).
    pub relabel: Option<Vec<u64>>,
    /// Describe the cell after this many box flips (tilt - flips * Lx).
    pub flips: i64,
    /// Names of the pairs dump's id1, id2, force columns (default like our decks).
    pub pair_column_names: Option<[String; 3]>,
}

/// The column names our decks use in the pairs dump: `property/local patom1 patom2`
/// then `pair/local dist force`.
pub const DECK_PAIR_COLUMNS: [&str; 4] = ["c_prl[1]", "c_prl[2]", "c_pl[1]", "c_pl[2]"];

fn permutation(n: usize, seed: Option<u64>) -> Vec<usize> {
    let mut p: Vec<usize> = (0..n).collect();
    if let Some(mut s) = seed {
        // Fisher-Yates with a small LCG: deterministic, no dependency on rand's streams.
        for i in (1..n).rev() {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let j = ((s >> 33) as usize) % (i + 1);
            p.swap(i, j);
        }
    }
    p
}

fn box_header(cell: &Cell) -> String {
    // LAMMPS writes the bounding box of the tilted cell.
    let (lo, hi) = cell.lammps_bounds();
    format!(
        "ITEM: BOX BOUNDS xy xz yz pp pp pp\n{} {} {}\n{} {} 0\n-0.5 0.5 0\n",
        fmt_f64(lo[0]),
        fmt_f64(hi[0]),
        fmt_f64(cell.xy),
        fmt_f64(lo[1]),
        fmt_f64(hi[1])
    )
}

/// Text of one atoms-dump frame and one pairs-dump frame.
pub fn frame_text(frame: &Frame, options: &WriteOptions) -> (String, String) {
    let cell = frame.cell.flipped(options.flips);
    let id_of = |k: usize| {
        options
            .relabel
            .as_ref()
            .map(|r| r[k])
            .unwrap_or(frame.ids[k])
    };
    (
        atoms_text(frame, options, &cell, &id_of),
        pairs_text(frame, options, &cell, &id_of),
    )
}

/// The atoms-dump frame: positions wrapped into the (possibly flipped) `cell`, rows in
/// the options' order, ids through `id_of`.
fn atoms_text(
    frame: &Frame,
    options: &WriteOptions,
    cell: &Cell,
    id_of: &dyn Fn(usize) -> u64,
) -> String {
    let mut atoms = format!(
        "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\n{}",
        frame.timestep,
        frame.n_particles(),
        box_header(cell)
    );
    atoms.push_str(if frame.radii.is_some() {
        "ITEM: ATOMS id type radius x y\n"
    } else {
        "ITEM: ATOMS id type x y\n"
    });
    for k in permutation(frame.n_particles(), options.shuffle_seed) {
        // Wrap into the (possibly flipped) cell as LAMMPS would.
        let (r, _) = cell.wrap(frame.positions[k]);
        match &frame.radii {
            Some(radii) => {
                let t = if radii[k] > 0.6 { 2 } else { 1 };
                atoms.push_str(&format!(
                    "{} {t} {} {} {}\n",
                    id_of(k),
                    fmt_f64(radii[k]),
                    fmt_f64(r[0]),
                    fmt_f64(r[1])
                ));
            }
            None => atoms.push_str(&format!(
                "{} 1 {} {}\n",
                id_of(k),
                fmt_f64(r[0]),
                fmt_f64(r[1])
            )),
        }
    }
    atoms
}

/// The pairs-dump frame: each contact's ids (swapped if asked), distance and force,
/// rows in the options' order, under the options' column names (the deck's default).
fn pairs_text(
    frame: &Frame,
    options: &WriteOptions,
    cell: &Cell,
    id_of: &dyn Fn(usize) -> u64,
) -> String {
    let names: [String; 3] = options.pair_column_names.clone().unwrap_or_else(|| {
        [
            DECK_PAIR_COLUMNS[0].into(),
            DECK_PAIR_COLUMNS[1].into(),
            DECK_PAIR_COLUMNS[3].into(),
        ]
    });
    let mut pairs = format!(
        "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ENTRIES\n{}\n{}",
        frame.timestep,
        frame.contacts.len(),
        box_header(cell)
    );
    pairs.push_str(&format!(
        "ITEM: ENTRIES {} {} dist {}\n",
        names[0], names[1], names[2]
    ));
    for k in permutation(
        frame.contacts.len(),
        options.shuffle_seed.map(|s| s ^ 0x9e37_79b9),
    ) {
        let c = frame.contacts[k];
        let (i, j) = if options.swap_pair_ids {
            (c.j, c.i)
        } else {
            (c.i, c.j)
        };
        let d = frame
            .cell
            .distance(frame.positions[i as usize], frame.positions[j as usize]);
        pairs.push_str(&format!(
            "{} {} {} {}\n",
            id_of(i as usize),
            id_of(j as usize),
            fmt_f64(d),
            fmt_f64(c.force)
        ));
    }
    pairs
}

/// Write frames into a run directory as `atoms.dump[.gz|.zst]` and `pairs.dump[.gz|.zst]`,
/// plus `run.json` with the column map and the given parameters.
pub fn write_run(
    dir: &Path,
    frames: &[Frame],
    options: &WriteOptions,
    params: serde_json::Value,
) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let zstd = options.zstd && !options.gzip;
    let ext = if options.gzip {
        "dump.gz"
    } else if zstd {
        "dump.zst"
    } else {
        "dump"
    };
    let (pa, pp) = (
        dir.join(format!("atoms.{ext}")),
        dir.join(format!("pairs.{ext}")),
    );
    let open = |p: &Path| -> Result<Box<dyn Write>> {
        let f = std::fs::File::create(p).map_err(|e| Error::io(p, e))?;
        let w = std::io::BufWriter::new(f);
        Ok(if options.gzip {
            Box::new(flate2::write::GzEncoder::new(
                w,
                flate2::Compression::fast(),
            ))
        } else {
            Box::new(w)
        })
    };
    let (mut wa, mut wp) = (open(&pa)?, open(&pp)?);
    for f in frames {
        let (a, p) = frame_text(f, options);
        let (a, p) = if zstd {
            let frame = |text: &str, path: &Path| {
                zstd::encode_all(text.as_bytes(), 1).map_err(|e| Error::io(path, e))
            };
            (frame(&a, &pa)?, frame(&p, &pp)?)
        } else {
            (a.into_bytes(), p.into_bytes())
        };
        wa.write_all(&a).map_err(|e| Error::io(&pa, e))?;
        wp.write_all(&p).map_err(|e| Error::io(&pp, e))?;
    }
    wa.flush().map_err(|e| Error::io(&pa, e))?;
    wp.flush().map_err(|e| Error::io(&pp, e))?;
    drop((wa, wp));
    let names = options.pair_column_names.clone().unwrap_or_else(|| {
        [
            DECK_PAIR_COLUMNS[0].into(),
            DECK_PAIR_COLUMNS[1].into(),
            DECK_PAIR_COLUMNS[3].into(),
        ]
    });
    let mut json = params;
    if let Some(obj) = json.as_object_mut() {
        obj.insert(
            "columns".into(),
            serde_json::json!({"pairs": {"id1": names[0], "id2": names[1], "force": names[2]}}),
        );
    }
    let text = serde_json::to_string_pretty(&json).map_err(|e| Error::Invalid(e.to_string()))?;
    let json = crate::read::run_json::path(dir);
    std::fs::write(&json, text).map_err(|e| Error::io(&json, e))?;
    Ok(())
}
