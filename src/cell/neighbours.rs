//! A cell list over the periodic, sheared cell: particles binned by fractional
//! coordinates, so that the neighbours of a particle (and the lattice translation to
//! each one's image) come from the grid cells around its own. The image arithmetic is
//! the cell's ([`Cell::fractional`], [`Cell::fractional_reach`]).

use super::Cell;

/// Particles binned by fractional coordinates into an `nx` x `ny` grid of the unit
/// torus (the cell's own periodicity, so sheared boundaries need no special case), each
/// grid cell at least `reach / SUBDIVISION` wide: every pair closer than `r` (whose
/// fractional reach is `reach`, [`Cell::fractional_reach`]) lies within
/// `SUBDIVISION` grid cells in each direction.
pub(crate) struct NeighbourGrid {
    nx: usize,
    ny: usize,
    /// Particles of grid cell c: `entries[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    /// (position, particle index, the lattice translation `n` that brings the
    /// particle into the unit cell: `floor` of its fractional coordinates, which
    /// places it in its grid cell), grouped by grid cell.
    entries: Vec<([f64; 2], u32, [i32; 2])>,
    /// Grid cell of every particle.
    home: Vec<(u32, u32)>,
    /// The entries' lattice translation, per particle.
    wrap: Vec<[i32; 2]>,
}

/// Grid cells per search radius: 2 visits 25 cells of (r/2)^2, 6.25 r^2 of area per
/// reference (against pi r^2 inside the radius).
const SUBDIVISION: usize = 2;

impl NeighbourGrid {
    pub(crate) fn new(cell: &Cell, positions: &[[f64; 2]], r: f64) -> NeighbourGrid {
        // Widened by a hair: the distance test is exact, the grid only must not miss.
        let reach = cell.fractional_reach(r * (1.0 + 1e-9) + 1e-12);
        let cells_along = |h: f64| -> usize {
            let n = (SUBDIVISION as f64 / h).floor();
            if n.is_finite() && n >= 1.0 {
                (n as usize).min(1 << 12)
            } else {
                1
            }
        };
        let (nx, ny) = (cells_along(reach[0]), cells_along(reach[1]));
        let index = |s: f64, n: usize| -> u32 {
            // rem_euclid may round up to 1.0; NaN casts to 0.
            ((s.rem_euclid(1.0) * n as f64) as usize).min(n - 1) as u32
        };
        let fractional: Vec<[f64; 2]> = positions.iter().map(|&p| cell.fractional(p)).collect();
        let home: Vec<(u32, u32)> = fractional
            .iter()
            .map(|s| (index(s[0], nx), index(s[1], ny)))
            .collect();
        // rem_euclid above = s - floor(s) (NaN and huge values only ever take the
        // general path, which does not use this)
        let wrap: Vec<[i32; 2]> = fractional
            .iter()
            .map(|s| [s[0].floor() as i32, s[1].floor() as i32])
            .collect();
        let mut start = vec![0u32; nx * ny + 1];
        for &(cx, cy) in &home {
            start[cy as usize * nx + cx as usize + 1] += 1;
        }
        for c in 0..nx * ny {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut entries = vec![([0.0; 2], 0u32, [0i32; 2]); positions.len()];
        for (i, &(cx, cy)) in home.iter().enumerate() {
            let c = cy as usize * nx + cx as usize;
            entries[fill[c] as usize] = (positions[i], i as u32, wrap[i]);
            fill[c] += 1;
        }
        NeighbourGrid {
            nx,
            ny,
            start,
            entries,
            home,
            wrap,
        }
    }

    /// Whether [`NeighbourGrid::for_each_near`]'s translations apply: more than
    /// `2 SUBDIVISION` grid cells along both directions, so that each visited grid
    /// cell is one image of the neighbourhood, with one lattice translation.
    pub(crate) fn visits_single_images(&self) -> bool {
        Self::wide(self.nx) && Self::wide(self.ny)
    }

    /// Whether a direction of `n` grid cells holds more than the `2 SUBDIVISION + 1`
    /// cells around a particle's: then they are visited as offsets from its cell,
    /// going around the cell where needed, else as all `n` cells.
    fn wide(n: usize) -> bool {
        n > 2 * SUBDIVISION
    }

    /// Grid offsets to visit along a direction of `n` cells: every cell once.
    fn offsets(n: usize) -> std::ops::Range<isize> {
        let m = SUBDIVISION as isize;
        if Self::wide(n) {
            -m..m + 1
        } else {
            0..n as isize
        }
    }

    /// The grid cell visited at offset `d` (from [`NeighbourGrid::offsets`]) from cell
    /// `c` along a direction of `n` cells, and how many times the visit went around
    /// the cell in that direction (negative: backwards).
    fn visited(c: u32, d: isize, n: usize) -> (isize, i32) {
        if Self::wide(n) {
            let unwrapped = c as isize + d;
            let n = n as isize;
            (unwrapped.rem_euclid(n), unwrapped.div_euclid(n) as i32)
        } else {
            (d, 0)
        }
    }

    /// Call `f(position, j, (p, q))` for every particle `j` in the grid cells around
    /// particle `i`'s, each cell once. When [`NeighbourGrid::visits_single_images`],
    /// `p a + q b` is the lattice translation that takes `j` to its image in the
    /// visited grid cell, relative to `i`'s own image: the separation
    /// `r_j - r_i + p a + q b` is then the minimum image whenever it is shorter than
    /// half the shortest lattice translation. Otherwise a visited cell may stand for
    /// several images and `(p, q)` means nothing: the caller takes the minimum image.
    pub(crate) fn for_each_near(&self, i: usize, mut f: impl FnMut([f64; 2], u32, [i32; 2])) {
        let (cx, cy) = self.home[i];
        let wrap_i = self.wrap[i];
        for dy in Self::offsets(self.ny) {
            let (y, qy) = Self::visited(cy, dy, self.ny);
            for dx in Self::offsets(self.nx) {
                let (x, qx) = Self::visited(cx, dx, self.nx);
                let c = (y * self.nx as isize + x) as usize;
                for &(p, j, w) in &self.entries[self.start[c] as usize..self.start[c + 1] as usize]
                {
                    f(p, j, [qx - w[0] + wrap_i[0], qy - w[1] + wrap_i[1]]);
                }
            }
        }
    }
}
