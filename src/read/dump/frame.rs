//! Turning a matched pair of raw frames (atoms dump + pairs local dump) into a
//! [`Frame`], with the column roles resolved by name (SPEC §7).

use super::reader::RawFrame;
use super::rows;
use crate::cell::Cell;
use crate::error::{Error, Result};
use crate::frame::{Contact, Frame};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;

/// Names of the pairs-dump columns that hold the two atom ids and the normal force.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct PairColumns {
    /// Column of the first atom id (e.g. `c_prl[1]` for `property/local patom1`).
    pub id1: String,
    /// Column of the second atom id.
    pub id2: String,
    /// Column of the normal force (e.g. `c_pl[2]` for `pair/local ... force`).
    pub force: String,
}

impl Default for PairColumns {
    fn default() -> Self {
        PairColumns {
            id1: "id1".into(),
            id2: "id2".into(),
            force: "force".into(),
        }
    }
}

impl PairColumns {
    /// Parse `id1=NAME,id2=NAME,force=NAME` (any order; missing roles keep defaults);
    /// the three roles must name three different columns.
    pub fn parse(spec: &str) -> Result<PairColumns> {
        let mut c = PairColumns::default();
        for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (role, name) = part.split_once('=').ok_or_else(|| {
                Error::Invalid(format!(
                    "pair column mapping '{part}' is not ROLE=NAME (roles: id1, id2, force)"
                ))
            })?;
            match role.trim() {
                "id1" => c.id1 = name.trim().into(),
                "id2" => c.id2 = name.trim().into(),
                "force" => c.force = name.trim().into(),
                other => {
                    return Err(Error::Invalid(format!(
                        "unknown pair column role '{other}' (roles: id1, id2, force)"
                    )))
                }
            }
        }
        if c.id1 == c.id2 || c.id1 == c.force || c.id2 == c.force {
            return Err(Error::Invalid(format!(
                "--pair-columns {spec}: id1, id2 and force must be three different columns (id1={}, id2={}, force={})",
                c.id1, c.id2, c.force
            )));
        }
        Ok(c)
    }
}

/// Which position columns an atoms dump has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum PositionKind {
    /// Wrapped Cartesian `x y`.
    Cartesian,
    /// Scaled (fractional) `xs ys`.
    Scaled,
    /// Unwrapped Cartesian `xu yu`.
    Unwrapped,
}

fn column(columns: &[String], name: &str) -> Option<usize> {
    columns.iter().position(|c| c == name)
}

/// Check the box: periodic in x and y, 2D (no xz/yz tilt).
fn check_box(path: &Path, raw: &RawFrame) -> Result<()> {
    let b = &raw.bounds;
    for (d, name) in [(0usize, "x"), (1, "y")] {
        if b.flags[d] != "pp" {
            return Err(Error::parse(
                path,
                raw.first_line + 4,
                format!("the box is not periodic along {name} (boundary '{}'); force-network wrapping needs 'pp' in x and y", b.flags[d]),
            ));
        }
    }
    if b.tilt[1] != 0.0 || b.tilt[2] != 0.0 {
        return Err(Error::parse(
            path,
            raw.first_line + 4,
            "the box has xz/yz tilt: a 3D box; shearperc analyses 2D (dimension 2) runs",
        ));
    }
    let cell = b.cell();
    for (d, name, length) in [(0usize, "x", cell.lx), (1, "y", cell.ly)] {
        let values = [b.lo_bound[d], b.hi_bound[d], b.tilt[d]];
        if values.iter().any(|v| !v.is_finite()) || !(length > 0.0 && length.is_finite()) {
            return Err(Error::parse(
                path,
                raw.first_line + 5 + d as u64,
                format!(
                    "the box bounds along {name} ({} {} tilt {}) give a length {length}; \
                     box lengths must be finite and positive",
                    b.lo_bound[d], b.hi_bound[d], b.tilt[d]
                ),
            ));
        }
    }
    Ok(())
}

/// Relative tolerance within which the atoms and pairs dumps of one frame must give
/// the same box: both are written by one LAMMPS at one step, so they agree to the
/// digit; a larger difference means dumps of different runs or steps.
pub const BOX_AGREEMENT: f64 = 1e-9;

/// `x [lo, hi] y [lo, hi] tilt xy` of a bounding box, as the dump gives it (d0).
fn box_text(b: &super::reader::BoxBounds) -> String {
    format!(
        "x [{}, {}] y [{}, {}] tilt {}",
        b.lo_bound[0], b.hi_bound[0], b.lo_bound[1], b.hi_bound[1], b.tilt[0]
    )
}

/// Refuse a frame whose atoms and pairs dumps describe different boxes: any bound or
/// tilt (x, y and the xy tilt; the z extent of a 2D run is immaterial) apart by more
/// than [`BOX_AGREEMENT`] times the larger box length.
fn check_boxes_agree(
    atoms_path: &Path,
    atoms: &RawFrame,
    pairs_path: &Path,
    pairs: &RawFrame,
) -> Result<()> {
    let (a, p) = (&atoms.bounds, &pairs.bounds);
    let scale = (0..2)
        .flat_map(|d| [a.hi_bound[d] - a.lo_bound[d], p.hi_bound[d] - p.lo_bound[d]])
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let values = |b: &super::reader::BoxBounds| {
        [
            b.lo_bound[0],
            b.hi_bound[0],
            b.lo_bound[1],
            b.hi_bound[1],
            b.tilt[0],
        ]
    };
    let apart = values(a)
        .iter()
        .zip(values(p))
        .any(|(&x, y)| (x - y).abs() > BOX_AGREEMENT * scale || (x - y).is_nan());
    if apart {
        return Err(Error::parse(
            pairs_path,
            pairs.first_line + 4,
            format!(
                "timestep {}: the box of {} ({}) and the box of {}:{} ({}) disagree \
                 beyond {BOX_AGREEMENT:e} relative; the two dumps are not of the same run and step",
                pairs.timestep,
                pairs_path.display(),
                box_text(p),
                atoms_path.display(),
                atoms.first_line + 4,
                box_text(a),
            ),
        ));
    }
    Ok(())
}

/// Row `k` of a frame's body as written (numbers such as 3.1e400 read as inf).
fn row_text(body: &[u8], k: usize) -> String {
    let row = body.split(|&c| c == b'\n').nth(k).unwrap_or_default();
    String::from_utf8_lossy(row).trim().to_string()
}

/// Largest distance of a position from the box, in box lengths: positions (unwrapped
/// ones too) further out are corrupt numbers, not particles.
const MAX_BOX_LENGTHS_AWAY: f64 = 1e6;

/// Check the positions (fractional `scaled`, else Cartesian) and radii of the rows in
/// file order: finite, within [`MAX_BOX_LENGTHS_AWAY`] box lengths of the box, radii
/// positive and smaller than the box. `row_line` is the first row's line.
fn check_particles(
    path: &Path,
    body: &[u8],
    row_line: u64,
    cell: &Cell,
    xy: [&[f64]; 2],
    scaled: bool,
    radii: Option<&[f64]>,
) -> Result<()> {
    let size = cell.lx.max(cell.ly);
    let extent = |v: f64, d: usize| {
        if scaled {
            v.abs()
        } else {
            (v - cell.origin[d]).abs() / size
        }
    };
    for (k, (&x, &y)) in xy[0].iter().zip(xy[1]).enumerate() {
        if !(extent(x, 0) <= MAX_BOX_LENGTHS_AWAY && extent(y, 1) <= MAX_BOX_LENGTHS_AWAY) {
            return Err(Error::parse(
                path,
                row_line + k as u64,
                format!(
                    "position ({x}, {y}) of row '{}' is not finite or more than \
                     {MAX_BOX_LENGTHS_AWAY:e} box lengths from the box: a corrupt number?",
                    row_text(body, k)
                ),
            ));
        }
    }
    let smallest = cell.lx.min(cell.ly);
    for (k, &r) in radii.unwrap_or(&[]).iter().enumerate() {
        if !(r > 0.0 && r < smallest) {
            return Err(Error::parse(
                path,
                row_line + k as u64,
                format!("radius {r} is not a positive number smaller than the box ({smallest})"),
            ));
        }
    }
    Ok(())
}

/// Build a frame from its atoms and pairs raw frames (same timestep).
pub fn assemble(
    atoms_path: &Path,
    atoms: &RawFrame,
    pairs_path: &Path,
    pairs: &RawFrame,
    roles: &PairColumns,
) -> Result<Frame> {
    debug_assert_eq!(atoms.timestep, pairs.timestep);
    check_box(atoms_path, atoms)?;
    let particles = particles(atoms_path, atoms)?;
    check_box(pairs_path, pairs)?;
    check_boxes_agree(atoms_path, atoms, pairs_path, pairs)?;
    let contacts = contacts(pairs_path, pairs, roles, &particles.ids)?;
    Ok(Frame {
        timestep: atoms.timestep,
        cell: particles.cell,
        ids: particles.ids,
        positions: particles.positions,
        radii: particles.radii,
        contacts,
    })
}

/// Where an atoms dump keeps what a frame needs: the id, the two positions (and in
/// which coordinates), the radius and z when present.
struct AtomColumns {
    id: usize,
    position: (PositionKind, usize, usize),
    radius: Option<usize>,
    z: Option<usize>,
}

fn atom_columns(atoms_path: &Path, atoms: &RawFrame) -> Result<AtomColumns> {
    let cols = &atoms.columns;
    let col_line = atoms.body_line - 1;
    let id = column(cols, "id").ok_or_else(|| {
        Error::parse(
            atoms_path,
            col_line,
            format!("atoms dump columns '{}' have no 'id'", cols.join(" ")),
        )
    })?;
    let position = if let (Some(x), Some(y)) = (column(cols, "x"), column(cols, "y")) {
        (PositionKind::Cartesian, x, y)
    } else if let (Some(x), Some(y)) = (column(cols, "xu"), column(cols, "yu")) {
        (PositionKind::Unwrapped, x, y)
    } else if let (Some(x), Some(y)) = (column(cols, "xs"), column(cols, "ys")) {
        (PositionKind::Scaled, x, y)
    } else {
        return Err(Error::parse(
            atoms_path,
            col_line,
            format!(
                "atoms dump columns '{}' have no positions: expected 'x y', 'xu yu' or 'xs ys'",
                cols.join(" ")
            ),
        ));
    };
    Ok(AtomColumns {
        id,
        position,
        radius: column(cols, "radius"),
        z: column(cols, "z")
            .or_else(|| column(cols, "zu"))
            .or_else(|| column(cols, "zs")),
    })
}

/// A frame's particles in id order.
struct Particles {
    cell: Cell,
    ids: Vec<u64>,
    positions: Vec<[f64; 2]>,
    radii: Option<Vec<f64>>,
}

/// The particles of an atoms frame, checked (2D, inside the box, ids exact and
/// unique) and ordered by id (any row order is accepted).
fn particles(atoms_path: &Path, atoms: &RawFrame) -> Result<Particles> {
    let at = atom_columns(atoms_path, atoms)?;
    let (kind, px, py) = at.position;
    let mut wanted = vec![at.id, px, py];
    wanted.extend(at.radius);
    wanted.extend(at.z);
    let mut out = vec![Vec::new(); wanted.len()];
    rows::scan(
        &atoms.body,
        atoms.rows,
        atoms.columns.len(),
        &wanted,
        &mut out,
    )
    .map_err(|e| Error::parse(atoms_path, atoms.body_line + e.row as u64, e.message))?;
    if let Some(z) = at.z.map(|_| &out[wanted.len() - 1]) {
        if let Some(k) = z.iter().position(|&v| v != z[0]) {
            return Err(Error::parse(
                atoms_path,
                atoms.body_line + k as u64,
                "atoms have different z: a 3D run; shearperc analyses 2D runs",
            ));
        }
    }
    let cell = atoms.bounds.cell();
    check_particles(
        atoms_path,
        &atoms.body,
        atoms.body_line,
        &cell,
        [&out[1], &out[2]],
        kind == PositionKind::Scaled,
        at.radius.map(|_| out[3].as_slice()),
    )?;
    let (order, ids) = id_order(atoms_path, atoms, &out[0])?;
    let positions: Vec<[f64; 2]> = order
        .iter()
        .map(|&k| {
            let (x, y) = (out[1][k], out[2][k]);
            match kind {
                PositionKind::Scaled => cell.absolute([x, y]),
                PositionKind::Cartesian | PositionKind::Unwrapped => [x, y],
            }
        })
        .collect();
    let radii = at
        .radius
        .map(|_| order.iter().map(|&k| out[3][k]).collect::<Vec<f64>>());
    Ok(Particles {
        cell,
        ids,
        positions,
        radii,
    })
}

/// The rows in id order and the ids in that order, refusing ids that are not exact
/// non-negative integers and ids that appear twice.
fn id_order(atoms_path: &Path, atoms: &RawFrame, ids_f: &[f64]) -> Result<(Vec<usize>, Vec<u64>)> {
    for (k, &v) in ids_f.iter().enumerate() {
        if v > 9.007_199_254_740_992e15 {
            return Err(Error::parse(
                atoms_path,
                atoms.body_line + k as u64,
                format!(
                    "atom id {v:.0} is above 2^53 = 9007199254740992, the largest id read exactly"
                ),
            ));
        }
        if v < 0.0 || v.fract() != 0.0 {
            return Err(Error::parse(
                atoms_path,
                atoms.body_line + k as u64,
                format!("atom id '{v}' is not a non-negative integer"),
            ));
        }
    }
    let mut order: Vec<usize> = (0..ids_f.len()).collect();
    if !ids_f.windows(2).all(|w| w[0] < w[1]) {
        order.sort_by(|&a, &b| ids_f[a].total_cmp(&ids_f[b]));
    }
    let ids: Vec<u64> = order.iter().map(|&k| ids_f[k] as u64).collect();
    if let Some(k) = ids.windows(2).position(|w| w[0] == w[1]) {
        return Err(Error::input(
            atoms_path,
            format!(
                "timestep {}: atom id {} appears twice",
                atoms.timestep, ids[k]
            ),
        ));
    }
    Ok((order, ids))
}

/// The contacts of a pairs frame, as indices into `ids` (the particles in id order),
/// each force finite and each id one of the atoms dump's.
fn contacts(
    pairs_path: &Path,
    pairs: &RawFrame,
    roles: &PairColumns,
    ids: &[u64],
) -> Result<Vec<Contact>> {
    let pcols = &pairs.columns;
    let find = |name: &str, role: &str| {
        column(pcols, name).ok_or_else(|| {
            Error::parse(
                pairs_path,
                pairs.body_line - 1,
                format!(
                    "pairs dump columns '{}' have no column '{name}' for {role}; map the roles with --pair-columns id1=NAME,id2=NAME,force=NAME or a run.json 'columns' entry",
                    pcols.join(" ")
                ),
            )
        })
    };
    let wanted = [
        find(&roles.id1, "id1")?,
        find(&roles.id2, "id2")?,
        find(&roles.force, "force")?,
    ];
    let mut pout = vec![Vec::new(); 3];
    rows::scan(&pairs.body, pairs.rows, pcols.len(), &wanted, &mut pout)
        .map_err(|e| Error::parse(pairs_path, pairs.body_line + e.row as u64, e.message))?;
    let index = IdIndex::new(ids);
    let mut contacts = Vec::with_capacity(pairs.rows);
    for (k, ((&a, &b), &f)) in pout[0].iter().zip(&pout[1]).zip(&pout[2]).enumerate() {
        let line = pairs.body_line + k as u64;
        if !f.is_finite() {
            return Err(Error::parse(
                pairs_path,
                line,
                format!("force is '{f}', expected a finite number"),
            ));
        }
        let lookup = |v: f64| -> Result<u32> {
            if v >= 0.0 && v.fract() == 0.0 {
                if let Some(i) = index.get(v as u64) {
                    return Ok(i);
                }
            }
            Err(Error::parse(
                pairs_path,
                line,
                format!(
                    "atom id {v} is not in the atoms dump at timestep {}",
                    pairs.timestep
                ),
            ))
        };
        let (i, j) = (lookup(a)?, lookup(b)?);
        if i == j {
            return Err(Error::parse(
                pairs_path,
                line,
                format!("a particle in contact with itself (id {a})"),
            ));
        }
        contacts.push(Contact { i, j, force: f });
    }
    Ok(contacts)
}

/// Map from LAMMPS id to node index: direct when ids are dense, else a hash map.
enum IdIndex {
    Dense(Vec<u32>),
    Sparse(HashMap<u64, u32>),
}

impl IdIndex {
    fn new(ids: &[u64]) -> IdIndex {
        let max = ids.last().copied().unwrap_or(0);
        if (max as usize) < 4 * ids.len() + 16 {
            let mut v = vec![u32::MAX; max as usize + 1];
            for (k, &id) in ids.iter().enumerate() {
                v[id as usize] = k as u32;
            }
            IdIndex::Dense(v)
        } else {
            IdIndex::Sparse(
                ids.iter()
                    .enumerate()
                    .map(|(k, &id)| (id, k as u32))
                    .collect(),
            )
        }
    }

    fn get(&self, id: u64) -> Option<u32> {
        match self {
            IdIndex::Dense(v) => v.get(id as usize).copied().filter(|&k| k != u32::MAX),
            IdIndex::Sparse(m) => m.get(&id).copied(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Non-finite, overflowing or absurd positions and radii are file:line errors
    /// naming the value (issue 13).
    #[test]
    fn absurd_particles_are_refused() {
        let cell = Cell::tilted([0.0, 0.0], 4.0, 4.0, 0.0);
        let check = |x: f64, scaled: bool, r: Option<f64>| {
            let xs = [0.5, x];
            let ys = [0.5, 0.5];
            let radii = r.map(|r| [0.5, r]);
            check_particles(
                Path::new("a.dump"),
                b"1 0.5 0.5\n2 x 0.5\n",
                10,
                &cell,
                [&xs, &ys],
                scaled,
                radii.as_ref().map(|r| r.as_slice()),
            )
            .map_err(|e| e.to_string())
        };
        assert!(check(1.5, false, Some(0.7)).is_ok());
        assert!(
            check(-3.0e5, false, None).is_ok(),
            "unwrapped far away is fine"
        );
        for x in [f64::NAN, f64::INFINITY, 1e308, 4e7] {
            let e = check(x, false, None).unwrap_err();
            assert!(
                e.starts_with("a.dump:11:") && e.contains("position") && e.contains("'2 x 0.5'"),
                "{e}"
            );
        }
        assert!(check(2e6, true, None).is_err());
        for r in [f64::NAN, 0.0, -1.0, 1e18, 4.0] {
            let e = check(1.5, false, Some(r)).unwrap_err();
            assert!(
                e.starts_with("a.dump:11:") && e.contains(&format!("radius {r}")),
                "{e}"
            );
        }
    }

    #[test]
    fn pair_column_mapping() {
        let c = PairColumns::parse("force=c_pl[2], id1=c_prl[1],id2=c_prl[2]").unwrap();
        assert_eq!(
            c,
            PairColumns {
                id1: "c_prl[1]".into(),
                id2: "c_prl[2]".into(),
                force: "c_pl[2]".into()
            }
        );
        assert!(PairColumns::parse("who=x").is_err());
        assert!(PairColumns::parse("id1").is_err());
        assert!(PairColumns::parse("id1=a,id2=a,force=f").is_err());
    }
}
