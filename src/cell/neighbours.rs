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
    /// The grid's cells along a and b for searches of radius `r` in `cell`.
    fn dimensions(cell: &Cell, r: f64) -> (usize, usize) {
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
        (cells_along(reach[0]), cells_along(reach[1]))
    }

    /// Whether the grid of radius `r` in `cell` would visit single images
    /// ([`NeighbourGrid::visits_single_images`]), without building it.
    pub(crate) fn would_visit_single_images(cell: &Cell, r: f64) -> bool {
        let (nx, ny) = Self::dimensions(cell, r);
        Self::wide(nx) && Self::wide(ny)
    }

    pub(crate) fn new(cell: &Cell, positions: &[[f64; 2]], r: f64) -> NeighbourGrid {
        let (nx, ny) = Self::dimensions(cell, r);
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

/// `s.floor()` for |s| < 2^63 without the library call (x86-64 before SSE4.1 has no
/// rounding instruction): the truncation, one less for negative non-integers. NaN gives
/// 0 and larger values saturate; the grid bins those anywhere, and their separations
/// are not finite or far outside any search radius.
fn floor_of(s: f64) -> f64 {
    let t = s as i64 as f64;
    if t > s {
        t - 1.0
    } else {
        t
    }
}

/// One run of consecutive grid cells of a [`DiskGrid`] row: their particles, grid cell
/// by grid cell, as parallel slices.
pub(crate) struct Run<'a> {
    /// Positions, x.
    pub(crate) x: &'a [f64],
    /// Positions, y.
    pub(crate) y: &'a [f64],
    /// Particle indices.
    pub(crate) index: &'a [u32],
    /// Each particle's `floor` of its fractional coordinates (the lattice translation
    /// that brings it into the unit cell), along a.
    pub(crate) wrap_a: &'a [i32],
    /// The same along b.
    pub(crate) wrap_b: &'a [i32],
}

/// Particles binned by fractional coordinates into an `nx` x `ny` grid of the unit
/// torus and stored grid cell by grid cell, row after row, as parallel arrays, for the
/// search of every particle closer than a fixed radius r to a reference:
/// [`DiskGrid::for_each_run`] visits, per row of grid cells the disk can reach, only
/// the run of cells of that row it can reach, each run one contiguous slice of the
/// storage. Cells are narrow (about r / [`DiskGrid::COLUMNS`] by r / [`DiskGrid::ROWS`]),
/// so the runs cover little more than the disk: about 1.2 times its area, against
/// 2 times for the 5 x 5 cells of r / 2 of [`NeighbourGrid`].
pub(crate) struct DiskGrid {
    nx: usize,
    ny: usize,
    /// Particles of grid cell c = row * nx + column: `start[c]..start[c + 1]`.
    start: Vec<u32>,
    x: Vec<f64>,
    y: Vec<f64>,
    index: Vec<u32>,
    wrap_a: Vec<i32>,
    wrap_b: Vec<i32>,
    /// Per particle: its fractional coordinates minus their `floor` (in [0, 1]), and
    /// that `floor`.
    reduced: Vec<[f64; 2]>,
    floor: Vec<[i32; 2]>,
    /// The search radius, widened by a hair (the caller's distance test is exact; the
    /// grid must only not miss).
    radius: f64,
    /// [`Cell::fractional_reach`] of the widened radius, plus [`DiskGrid::SLACK`].
    reach: [f64; 2],
    lx: f64,
    ly: f64,
    /// xy / lx.
    tilt: f64,
}

impl DiskGrid {
    /// Grid columns per search radius (along a).
    const COLUMNS: f64 = 8.0;
    /// Grid rows per search radius (along b).
    const ROWS: f64 = 4.0;
    /// Fractional margin for the rounding of fractional coordinates: the ranges are
    /// widened by it, so that a particle binned on the wrong side of a cell edge by
    /// rounding is still visited.
    const SLACK: f64 = 1e-9;

    /// The grid of `positions` for searches of radius `r`, or None when its reach along
    /// a or b is more than the whole cell (then [`NeighbourGrid`] applies).
    pub(crate) fn new(cell: &Cell, positions: &[[f64; 2]], r: f64) -> Option<DiskGrid> {
        let radius = r * (1.0 + 1e-9) + 1e-12;
        let reach = cell.fractional_reach(radius);
        let reach = [reach[0] + Self::SLACK, reach[1] + Self::SLACK];
        let tilt = cell.xy / cell.lx;
        if !(reach[0] <= 1.0 && reach[1] <= 1.0 && tilt.is_finite() && cell.ly > 0.0) {
            return None;
        }
        let (nx, ny) = Self::shape(reach, positions.len());
        let n = positions.len();
        let mut start = vec![0u32; nx * ny + 1];
        let (reduced, floor, home) = Self::locate(cell, positions, (nx, ny), &mut start);
        for c in 0..nx * ny {
            start[c + 1] += start[c];
        }
        let (mut x, mut y) = (vec![0.0; n], vec![0.0; n]);
        let mut index = vec![0u32; n];
        let (mut wrap_a, mut wrap_b) = (vec![0i32; n], vec![0i32; n]);
        let mut fill = start.clone();
        for (i, ((&c, p), f)) in home.iter().zip(positions).zip(&floor).enumerate() {
            let k = fill[c as usize] as usize;
            fill[c as usize] += 1;
            x[k] = p[0];
            y[k] = p[1];
            index[k] = i as u32;
            wrap_a[k] = f[0];
            wrap_b[k] = f[1];
        }
        Some(DiskGrid {
            nx,
            ny,
            start,
            x,
            y,
            index,
            wrap_a,
            wrap_b,
            reduced,
            floor,
            radius,
            reach,
            lx: cell.lx,
            ly: cell.ly,
            tilt,
        })
    }

    /// Columns and rows of the grid for a search that reaches `reach` of the cell along a
    /// and b: [`Self::COLUMNS`] and [`Self::ROWS`] cells per reach, halved along the
    /// longer side until there are at most about two cells per particle (the cells'
    /// start offsets are rebuilt every frame).
    fn shape(reach: [f64; 2], particles: usize) -> (usize, usize) {
        let along = |per_radius: f64, reach: f64| -> usize {
            ((per_radius / reach).floor() as usize).clamp(1, 1 << 12)
        };
        let (mut nx, mut ny) = (along(Self::COLUMNS, reach[0]), along(Self::ROWS, reach[1]));
        let limit = 2 * particles + 16;
        while nx * ny > limit {
            if nx >= 2 * ny {
                nx = nx.div_ceil(2);
            } else {
                ny = ny.div_ceil(2);
            }
        }
        (nx, ny)
    }

    /// Each particle's fractional coordinates reduced into [0, 1), their floors (which
    /// unit-cell image it was wrapped from) and its grid cell of an `nx` x `ny` grid;
    /// `start[c + 1]` counts the particles of cell c.
    #[allow(clippy::type_complexity)]
    fn locate(
        cell: &Cell,
        positions: &[[f64; 2]],
        (nx, ny): (usize, usize),
        start: &mut [u32],
    ) -> (Vec<[f64; 2]>, Vec<[i32; 2]>, Vec<u32>) {
        // i32 casts (cheaper than usize ones); NaN casts to 0, s may round up to 1.0,
        // and saturated values of huge coordinates are clamped into the grid
        let (nx_i, ny_i) = (nx as i32, ny as i32);
        let (nx_f, ny_f) = (nx as f64, ny as f64);
        let n = positions.len();
        let mut reduced = vec![[0.0; 2]; n];
        let mut floor = vec![[0i32; 2]; n];
        let mut home = vec![0u32; n];
        // Cell::fractional with reciprocals: within an ulp or two of it, which the
        // slack covers (the grid only must not miss; separations come from positions)
        let (inv_lx, inv_ly) = (1.0 / cell.lx, 1.0 / cell.ly);
        let (origin, xy) = (cell.origin, cell.xy);
        for (((p, u_out), f_out), h_out) in positions
            .iter()
            .zip(&mut reduced)
            .zip(&mut floor)
            .zip(&mut home)
        {
            let sb = (p[1] - origin[1]) * inv_ly;
            let s = [(p[0] - origin[0] - xy * sb) * inv_lx, sb];
            let f = [floor_of(s[0]), floor_of(s[1])];
            let u = [s[0] - f[0], s[1] - f[1]];
            let column = ((u[0] * nx_f) as i32).clamp(0, nx_i - 1);
            let row = ((u[1] * ny_f) as i32).clamp(0, ny_i - 1);
            let c = (row * nx_i + column) as u32;
            start[c as usize + 1] += 1;
            *u_out = u;
            *f_out = [f[0] as i32, f[1] as i32];
            *h_out = c;
        }
        (reduced, floor, home)
    }

    /// Call `f(run, base)` for runs of grid cells that together hold every image of
    /// every particle closer than r to particle `i` (and some farther), an image being
    /// the particle's unit-cell image `r_j - (w_a a + w_b b)` (w: the run's `wrap`)
    /// moved by a lattice translation: its separation from `i` is `r_j - r_i + p a +
    /// q b` with `(p, q) = base - w`. A grid cell is visited in several runs only as
    /// different images. Nothing is visited when `i`'s coordinates are not finite or
    /// more than 2^63 cells away (whose floor [`floor_of`] does not reach).
    pub(crate) fn for_each_run(&self, i: usize, mut f: impl FnMut(Run<'_>, [i32; 2])) {
        let [u, v] = self.reduced[i];
        let wrap_i = self.floor[i];
        if !((0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v)) {
            return;
        }
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        let (nxf, nyf) = (self.nx as f64, self.ny as f64);
        let r_sq = self.radius * self.radius;
        let [reach_a, reach_b] = self.reach;
        let y_lo = ((v - reach_b) * nyf).floor() as i64;
        let y_hi = ((v + reach_b) * nyf).floor() as i64;
        for row in y_lo..=y_hi {
            // The fractional b separation of the row's particles from i: [b0, b1].
            let b0 = row as f64 / nyf - v - Self::SLACK;
            let b1 = (row + 1) as f64 / nyf - v + Self::SLACK;
            let nearest = if b0 > 0.0 {
                b0
            } else if b1 < 0.0 {
                -b1
            } else {
                0.0
            };
            let dy = nearest * self.ly;
            let h_sq = r_sq - dy * dy;
            if h_sq < 0.0 {
                continue;
            }
            // |d| < r: |s_a lx + s_b xy| < sqrt(r^2 - (s_b ly)^2), so s_a lies within
            // that half-width / lx of -s_b tilt, for s_b in [b0, b1].
            let half = h_sq.sqrt() / self.lx + Self::SLACK;
            let (c0, c1) = (-b0 * self.tilt, -b1 * self.tilt);
            let a_lo = (c0.min(c1) - half).max(-reach_a);
            let a_hi = (c0.max(c1) + half).min(reach_a);
            let x_lo = ((u + a_lo) * nxf).floor() as i64;
            let x_hi = ((u + a_hi) * nxf).floor() as i64;
            let (row_w, q) = (row.rem_euclid(ny), row.div_euclid(ny));
            let row_start = (row_w * nx) as usize;
            let mut column = x_lo;
            while column <= x_hi {
                let (first, p) = (column.rem_euclid(nx), column.div_euclid(nx));
                let last = (first + x_hi - column).min(nx - 1);
                let s = self.start[row_start + first as usize] as usize;
                let e = self.start[row_start + last as usize + 1] as usize;
                f(
                    Run {
                        x: &self.x[s..e],
                        y: &self.y[s..e],
                        index: &self.index[s..e],
                        wrap_a: &self.wrap_a[s..e],
                        wrap_b: &self.wrap_b[s..e],
                    },
                    // wrapping: a floor beyond i32 (coordinates 2^31 cells away)
                    // gives far separations, not a panic
                    [
                        (p as i32).wrapping_add(wrap_i[0]),
                        (q as i32).wrapping_add(wrap_i[1]),
                    ],
                );
                column += last - first + 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use std::collections::BTreeSet;

    /// Every image of every particle within r of each reference, by brute force over the
    /// translations: (particle, p, q) with |r_j - r_i + p a + q b| < r.
    fn images_within(cell: &Cell, pos: &[[f64; 2]], i: usize, r: f64) -> BTreeSet<(u32, i32, i32)> {
        let mut set = BTreeSet::new();
        for (j, pj) in pos.iter().enumerate() {
            for q in -6..=6 {
                for p in -6..=6 {
                    let d = separation(cell, pos[i], *pj, p, q);
                    if d[0] * d[0] + d[1] * d[1] < r * r {
                        set.insert((j as u32, p, q));
                    }
                }
            }
        }
        set
    }

    /// The separation arithmetic of the pair counts: `r_j - r_i + p a + q b`.
    fn separation(cell: &Cell, pi: [f64; 2], pj: [f64; 2], p: i32, q: i32) -> [f64; 2] {
        let raw = [pj[0] - pi[0], pj[1] - pi[1]];
        let (p, q) = (p as f64, q as f64);
        [raw[0] + q * cell.xy + p * cell.lx, raw[1] + q * cell.ly]
    }

    /// The disk grid's runs hold every image within r of the reference, each once: the
    /// same set as the brute-force search over translations, in tilted and orthogonal
    /// cells, with particles outside the cell, radii from a fraction of a grid cell to
    /// most of the cell (several images of one particle within r), and few particles
    /// (coarse grids). Below half the shortest translation the particles found are
    /// exactly those of the all-pairs minimum-image search.
    #[test]
    fn disk_grid_finds_the_brute_force_images() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(30);
        let mut used = 0;
        for (l, n, tilt, aspect) in [
            (20.0, 300, 0.0, 1.0),
            (20.0, 300, 0.5, 1.0),
            (16.0, 200, -0.5, 0.7),
            (25.0, 400, 0.37, 1.3),
            (9.0, 40, -0.23, 1.0),
            (30.0, 12, 0.11, 0.9),
        ] {
            let cell = Cell::tilted([-3.0, 2.0], l, aspect * l, tilt * l);
            let positions: Vec<[f64; 2]> = (0..n)
                .map(|_| {
                    cell.absolute([
                        rng.random::<f64>() * 1.4 - 0.2,
                        rng.random::<f64>() * 1.4 - 0.2,
                    ])
                })
                .collect();
            let half_shortest = 0.5 * cell.shortest_translation_sq().sqrt();
            for r in [0.3, 1.0, 0.125 * l, 0.95 * half_shortest, 0.6 * l] {
                let Some(grid) = DiskGrid::new(&cell, &positions, r) else {
                    assert!(
                        cell.fractional_reach(r).iter().any(|&h| h > 0.99),
                        "L {l} r {r}"
                    );
                    continue;
                };
                used += 1;
                for i in (0..n).step_by(3) {
                    let mut found = Vec::new();
                    grid.for_each_run(i, |run, base| {
                        for k in 0..run.index.len() {
                            let j = run.index[k];
                            let (p, q) = (base[0] - run.wrap_a[k], base[1] - run.wrap_b[k]);
                            let d = separation(&cell, positions[i], positions[j as usize], p, q);
                            if d[0] * d[0] + d[1] * d[1] < r * r {
                                found.push((j, p, q));
                            }
                        }
                    });
                    let set: BTreeSet<_> = found.iter().copied().collect();
                    assert_eq!(set.len(), found.len(), "an image visited twice");
                    assert_eq!(
                        set,
                        images_within(&cell, &positions, i, r),
                        "L {l} tilt {tilt} r {r} i {i}"
                    );
                    if r < half_shortest {
                        let particles: BTreeSet<u32> = set.iter().map(|t| t.0).collect();
                        let min_image: BTreeSet<u32> = (0..n as u32)
                            .filter(|&j| cell.distance(positions[i], positions[j as usize]) < r)
                            .collect();
                        assert_eq!(particles, min_image, "L {l} tilt {tilt} r {r} i {i}");
                    }
                }
            }
        }
        assert!(used >= 20, "only {used} grids built");
    }

    /// The fast floor is the library's on the values the grid meets.
    #[test]
    fn floor_of_is_floor() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(1);
        let mut xs = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            -0.5,
            1e-300,
            -1e-300,
            2.0f64.powi(52) + 1.0,
        ];
        xs.extend((0..10_000).map(|_| rng.random_range(-1e6..1e6)));
        xs.extend((0..10_000).map(|_| rng.random_range(-3.0..3.0)));
        for x in xs {
            for y in [
                x,
                x.next_up(),
                x.next_down(),
                x.round(),
                x.round().next_down(),
            ] {
                assert_eq!(floor_of(y), y.floor(), "{y:e}");
            }
        }
    }

    /// Particles at coordinates no search can use (NaN, infinite, or beyond 2^31 or
    /// 2^63 cells) neither hang nor break the search: as references they find nothing
    /// but themselves, as neighbours they are never within r, and the others' images
    /// are all found.
    #[test]
    fn disk_grid_skips_unusable_coordinates() {
        let cell = Cell::tilted([0.0, 0.0], 20.0, 20.0, 6.0);
        let mut positions: Vec<[f64; 2]> = (0..50)
            .map(|k| [(k % 7) as f64 * 2.9, (k / 7) as f64 * 2.7])
            .collect();
        positions.extend([
            [f64::NAN, 1.0],
            [1.0, f64::INFINITY],
            [1e25, 3.0],
            [-4.0, -1e30],
            [6e11, 2.0],
        ]);
        let grid = DiskGrid::new(&cell, &positions, 4.0).expect("fits");
        for i in 0..positions.len() {
            let mut found = BTreeSet::new();
            grid.for_each_run(i, |run, base| {
                for k in 0..run.index.len() {
                    let j = run.index[k];
                    let (p, q) = (
                        base[0].wrapping_sub(run.wrap_a[k]),
                        base[1].wrapping_sub(run.wrap_b[k]),
                    );
                    let d = separation(&cell, positions[i], positions[j as usize], p, q);
                    if d[0] * d[0] + d[1] * d[1] < 16.0 {
                        found.insert((j, p, q));
                    }
                }
            });
            if i < 50 {
                assert_eq!(
                    found,
                    images_within(&cell, &positions[..50], i, 4.0),
                    "i {i}"
                );
            } else {
                // at most itself (the particle beyond i32 cells but within 2^63 has
                // usable coordinates, so it finds its own image)
                assert!(
                    found.iter().all(|&t| t == (i as u32, 0, 0)),
                    "i {i}: {found:?}"
                );
            }
        }
    }

    /// A grid that does not fit (reach beyond the cell) is refused, not built wrong.
    #[test]
    fn disk_grid_refuses_a_radius_beyond_the_cell() {
        let cell = Cell::tilted([0.0, 0.0], 10.0, 10.0, 4.0);
        assert!(DiskGrid::new(&cell, &[[1.0, 1.0], [2.0, 2.0]], 11.0).is_none());
        assert!(DiskGrid::new(&cell, &[[1.0, 1.0], [2.0, 2.0]], 5.0).is_some());
    }
}
