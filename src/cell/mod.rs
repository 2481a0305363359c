//! The periodic, sheared simulation cell: the one owner of every minimum-image,
//! fractional-coordinate and winding question (after freud's `Box`).
//!
//! A 2D LAMMPS triclinic cell has edge vectors `a = (Lx, 0)` and `b = (xy, Ly)` and
//! an origin `(xlo, ylo)`; lengths are in the simulation's length unit (the small
//! particle diameter is d0 = 1). Under Lees-Edwards shear the tilt `xy` grows as
//! `rate * t * Ly` and LAMMPS flips it by `-Lx` when it passes `Lx/2`; the flip
//! changes `b` to `b - a`, which is the same lattice of images. Every analysis
//! takes a [`Cell`] and never does its own modulo arithmetic.

pub mod neighbours;

use serde::{Deserialize, Serialize};

/// `x.round()` (half away from zero), bit for bit, without the libm call that
/// `f64::round` compiles to on baseline x86-64 (no SSE4.1 `roundsd`): it was a tenth of
/// the g(r) pair search. Truncation through `i64` is exact below 2^52, where every
/// larger float is already an integer; NaN and infinities go to `f64::round`.
#[inline]
fn round_half_away(x: f64) -> f64 {
    if x.is_nan() || x.abs() >= 4_503_599_627_370_496.0 {
        return x.round();
    }
    let t = (x as i64) as f64;
    let frac = x - t;
    if frac >= 0.5 {
        t + 1.0
    } else if frac <= -0.5 {
        t - 1.0
    } else {
        // Keeps the sign of zero: round(-0.3) is -0.
        t.copysign(x)
    }
}

/// An integer lattice translation `p a + q b` of the cell (an image shift or a winding).
pub type Image = [i64; 2];

/// The 2D periodic cell of one frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// Lower-left corner of the undeformed parallelogram, `(xlo, ylo)`.
    pub origin: [f64; 2],
    /// Length of edge `a = (Lx, 0)`.
    pub lx: f64,
    /// Height of the cell, the y component of `b = (xy, Ly)`.
    pub ly: f64,
    /// Tilt factor: the x component of `b`.
    pub xy: f64,
}

impl Cell {
    /// An orthogonal cell `[xlo, xlo + lx) x [ylo, ylo + ly)`.
    pub fn orthogonal(origin: [f64; 2], lx: f64, ly: f64) -> Cell {
        Cell {
            origin,
            lx,
            ly,
            xy: 0.0,
        }
    }

    /// A triclinic cell with tilt `xy`.
    pub fn tilted(origin: [f64; 2], lx: f64, ly: f64, xy: f64) -> Cell {
        Cell { origin, lx, ly, xy }
    }

    /// Area `Lx * Ly` (independent of tilt).
    pub fn area(&self) -> f64 {
        self.lx * self.ly
    }

    /// Edge vector `a = (Lx, 0)`.
    pub fn a(&self) -> [f64; 2] {
        [self.lx, 0.0]
    }

    /// Edge vector `b = (xy, Ly)`.
    pub fn b(&self) -> [f64; 2] {
        [self.xy, self.ly]
    }

    /// The Cartesian vector of the lattice translation `p a + q b`.
    pub fn translation(&self, image: Image) -> [f64; 2] {
        let (p, q) = (image[0] as f64, image[1] as f64);
        [p * self.lx + q * self.xy, q * self.ly]
    }

    /// Fractional coordinates `(s_a, s_b)` with `r = origin + s_a a + s_b b`.
    pub fn fractional(&self, r: [f64; 2]) -> [f64; 2] {
        let sb = (r[1] - self.origin[1]) / self.ly;
        let sa = (r[0] - self.origin[0] - self.xy * sb) / self.lx;
        [sa, sb]
    }

    /// Cartesian position of fractional coordinates `(s_a, s_b)`.
    pub fn absolute(&self, s: [f64; 2]) -> [f64; 2] {
        [
            self.origin[0] + s[0] * self.lx + s[1] * self.xy,
            self.origin[1] + s[1] * self.ly,
        ]
    }

    /// The image of `r` inside the cell (fractional coordinates in `[0, 1)`), and the
    /// lattice translation `n` with `wrapped = r - (n_a a + n_b b)`.
    pub fn wrap(&self, r: [f64; 2]) -> ([f64; 2], Image) {
        let s = self.fractional(r);
        let n = [s[0].floor(), s[1].floor()];
        let wrapped = self.absolute([s[0] - n[0], s[1] - n[1]]);
        (wrapped, [n[0] as i64, n[1] as i64])
    }

    /// Minimum image of a displacement `d`: the shortest `d + p a + q b`, and the
    /// translation `(p, q)` that was added. Exact for any tilt in `[-Lx/2, Lx/2]`:
    /// after reducing the fractional components to `[-1/2, 1/2]` the shortest
    /// vector is among the 3x3 neighbouring translations, which are all checked.
    pub fn minimum_image(&self, d: [f64; 2]) -> ([f64; 2], Image) {
        let q0 = -round_half_away(d[1] / self.ly);
        let p0 = -round_half_away((d[0] + q0 * self.xy) / self.lx);
        let mut best = self.translated(d, p0, q0);
        let mut best_image = [p0 as i64, q0 as i64];
        let mut best_r2 = best[0] * best[0] + best[1] * best[1];
        for dq in -1i64..=1 {
            for dp in -1i64..=1 {
                if dp == 0 && dq == 0 {
                    continue;
                }
                let t = self.translation([dp, dq]);
                let c = [best[0] + t[0], best[1] + t[1]];
                let r2 = c[0] * c[0] + c[1] * c[1];
                // Strictly shorter only, so ties keep the rounded choice (deterministic).
                if r2 < best_r2 * (1.0 - 1e-12) {
                    best_r2 = r2;
                    best = c;
                    best_image = [p0 as i64 + dp, q0 as i64 + dq];
                }
            }
        }
        // The loop above may only move one step; that suffices after rounding.
        (best, best_image)
    }

    /// The largest fractional components `(|s_a|, |s_b|)` of any vector shorter than
    /// `r`: `d = s_a a + s_b b` gives `s_b = d_y / Ly` and `s_a = (d_x - (xy / Ly) d_y) / Lx`,
    /// bounded by Cauchy-Schwarz. Neighbour searches bin fractional coordinates with it.
    pub fn fractional_reach(&self, r: f64) -> [f64; 2] {
        let t = self.xy / self.ly;
        [r * (1.0 + t * t).sqrt() / self.lx, r / self.ly]
    }

    /// Squared length of the shortest nonzero lattice translation (for |xy| <= Lx/2 it
    /// is among a, b, b - a, b + a).
    pub fn shortest_translation_sq(&self) -> f64 {
        [[1, 0], [0, 1], [-1, 1], [1, 1]]
            .iter()
            .map(|&t| {
                let v = self.translation(t);
                v[0] * v[0] + v[1] * v[1]
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// `d + p a + q b`, added in the order `(d_x + q xy) + p Lx`: the one arithmetic of
    /// a separation moved by a lattice translation (p, q), so that every search that
    /// takes (p, q) from a grid gets the bits of [`Cell::minimum_image`]'s rounded
    /// translation, which finds the same (p, q).
    #[inline(always)]
    pub fn translated(&self, d: [f64; 2], p: f64, q: f64) -> [f64; 2] {
        [d[0] + q * self.xy + p * self.lx, d[1] + q * self.ly]
    }

    /// [`Cell::minimum_image`] with a fast path for short vectors: after rounding the
    /// fractional components, a vector shorter than half the shortest translation
    /// (`shortest_sq` from [`Cell::shortest_translation_sq`]) is the unique minimum
    /// image, since any other image is at least `|t| - |d| > |d|` long.
    pub fn minimum_image_short(&self, d: [f64; 2], shortest_sq: f64) -> ([f64; 2], Image) {
        let q0 = -round_half_away(d[1] / self.ly);
        let p0 = -round_half_away((d[0] + q0 * self.xy) / self.lx);
        let v = self.translated(d, p0, q0);
        if 4.0 * (v[0] * v[0] + v[1] * v[1]) < shortest_sq {
            return (v, [p0 as i64, q0 as i64]);
        }
        self.minimum_image(d)
    }

    /// Minimum-image separation vector `r_j - r_i` and the image of `j` used:
    /// `r_j - r_i + p a + q b`.
    pub fn separation(&self, r_i: [f64; 2], r_j: [f64; 2]) -> ([f64; 2], Image) {
        self.minimum_image([r_j[0] - r_i[0], r_j[1] - r_i[1]])
    }

    /// Minimum-image distance between two points.
    pub fn distance(&self, r_i: [f64; 2], r_j: [f64; 2]) -> f64 {
        let (d, _) = self.separation(r_i, r_j);
        (d[0] * d[0] + d[1] * d[1]).sqrt()
    }

    /// The same cell described after a box flip: `b -> b - flips * a`, so the tilt
    /// becomes `xy - flips * Lx`. Positions need no change (the image lattice is the
    /// same), and a winding `(p, q)` reads `(p + flips * q, q)` in the flipped basis.
    pub fn flipped(&self, flips: i64) -> Cell {
        Cell {
            xy: self.xy - flips as f64 * self.lx,
            ..*self
        }
    }

    /// Re-express a winding/image `(p, q)` given in this cell's basis in the basis of
    /// `self.flipped(flips)`.
    pub fn image_in_flipped(image: Image, flips: i64) -> Image {
        [image[0] + flips * image[1], image[1]]
    }

    /// The cell of a LAMMPS bounding box. For a tilted cell LAMMPS writes the
    /// bounding box, `xlo_bound = xlo + min(0, xy)` and `xhi_bound = xhi + max(0, xy)`;
    /// `lo`, `hi` are `[xlo_bound, ylo]`, `[xhi_bound, yhi]` (xz = yz = 0 in 2D).
    pub fn from_lammps_bounds(lo: [f64; 2], hi: [f64; 2], xy: f64) -> Cell {
        let xlo = lo[0] - xy.min(0.0);
        let xhi = hi[0] - xy.max(0.0);
        Cell::tilted([xlo, lo[1]], xhi - xlo, hi[1] - lo[1], xy)
    }

    /// The LAMMPS bounding box of this cell, `([xlo_bound, ylo], [xhi_bound, yhi])`:
    /// the inverse of [`Cell::from_lammps_bounds`].
    pub fn lammps_bounds(&self) -> ([f64; 2], [f64; 2]) {
        let (xlo, ylo) = (self.origin[0], self.origin[1]);
        let xhi = xlo + self.lx;
        (
            [xlo + self.xy.min(0.0), ylo],
            [xhi + self.xy.max(0.0), ylo + self.ly],
        )
    }

    /// The periodic images of `r` (its wrapped position and the eight around it)
    /// whose fractional coordinates lie within `margin` of the unit square, in
    /// Cartesian coordinates: what must be drawn of a particle that straddles an
    /// edge.
    pub fn images_near(&self, r: [f64; 2], margin: [f64; 2]) -> Vec<[f64; 2]> {
        let (w, _) = self.wrap(r);
        let f = self.fractional(w);
        let mut out = Vec::new();
        for dq in -1i64..=1 {
            for dp in -1i64..=1 {
                let g = [f[0] + dp as f64, f[1] + dq as f64];
                if g[0] < -margin[0]
                    || g[0] > 1.0 + margin[0]
                    || g[1] < -margin[1]
                    || g[1] > 1.0 + margin[1]
                {
                    continue;
                }
                out.push(self.absolute(g));
            }
        }
        out
    }

    /// The pieces inside the cell of the segment from `r_i` along `vector`, in
    /// Cartesian coordinates: the piece starting at the wrapped `r_i` and, when the
    /// segment crosses the boundary, its periodic copies entering from the other side.
    pub fn segment_pieces(&self, r_i: [f64; 2], vector: [f64; 2]) -> Vec<([f64; 2], [f64; 2])> {
        let mut out = Vec::new();
        self.segment_pieces_into(r_i, vector, &mut out);
        out
    }

    /// [`Cell::segment_pieces`], appended to `out`.
    pub fn segment_pieces_into(
        &self,
        r_i: [f64; 2],
        vector: [f64; 2],
        out: &mut Vec<([f64; 2], [f64; 2])>,
    ) {
        let (start, _) = self.wrap(r_i);
        let s0 = self.fractional(start);
        let end = [start[0] + vector[0], start[1] + vector[1]];
        let s1 = self.fractional(end);
        let reach = [
            s0[0].min(s1[0]).floor() as i64,
            s0[0].max(s1[0]).floor() as i64,
            s0[1].min(s1[1]).floor() as i64,
            s0[1].max(s1[1]).floor() as i64,
        ];
        for q in reach[2]..=reach[3] {
            for p in reach[0]..=reach[1] {
                let (p, q) = (p as f64, q as f64);
                let a = [s0[0] - p, s0[1] - q];
                let b = [s1[0] - p, s1[1] - q];
                if let Some((c0, c1)) = clip_unit_square(a, b) {
                    out.push((self.absolute(c0), self.absolute(c1)));
                }
            }
        }
    }
}

/// Clip the segment `p0 -> p1` (fractional coordinates) to the unit square
/// (Liang-Barsky); None when nothing of it lies inside.
fn clip_unit_square(p0: [f64; 2], p1: [f64; 2]) -> Option<([f64; 2], [f64; 2])> {
    let d = [p1[0] - p0[0], p1[1] - p0[1]];
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..2 {
        for (p, q) in [(-d[k], p0[k]), (d[k], 1.0 - p0[k])] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
    }
    if t0 >= t1 {
        return None;
    }
    let at = |t: f64| [p0[0] + t * d[0], p0[1] + t * d[1]];
    Some((at(t0), at(t1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn approx(a: [f64; 2], b: [f64; 2]) -> bool {
        (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9
    }

    #[test]
    fn fractional_round_trip() {
        let c = Cell::tilted([-3.0, 2.0], 10.0, 8.0, 3.5);
        let r = [4.2, 7.9];
        assert!(approx(c.absolute(c.fractional(r)), r));
        assert!(approx(c.fractional(c.absolute([0.25, 0.75])), [0.25, 0.75]));
    }

    #[test]
    fn wrap_lands_inside_and_reports_translation() {
        let c = Cell::tilted([0.0, 0.0], 10.0, 8.0, 4.0);
        let r = [25.0, -3.0];
        let (w, n) = c.wrap(r);
        let s = c.fractional(w);
        assert!((0.0..1.0).contains(&s[0]) && (0.0..1.0).contains(&s[1]));
        let t = c.translation(n);
        assert!(approx([w[0] + t[0], w[1] + t[1]], r));
    }

    #[test]
    fn round_half_away_is_f64_round_bit_for_bit() {
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            seed
        };
        let mut cases = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            0.49999999999999994,
            -0.49999999999999994,
            4503599627370495.5,
            -4503599627370495.5,
            4503599627370496.0,
            9007199254740993.0,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MIN_POSITIVE,
            -5e-324,
        ];
        for _ in 0..100_000 {
            let r = rnd();
            // Random bit patterns (every exponent), and small values with halves.
            cases.push(f64::from_bits(r));
            cases.push(((r >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 200.0);
            cases.push((r % 2001) as f64 * 0.5 - 500.0);
        }
        for x in cases {
            let (a, b) = (round_half_away(x), x.round());
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "{x:e}: {a} {b}"
            );
        }
    }

    /// Brute force over many images: the minimum image is the shortest.
    #[test]
    fn minimum_image_is_shortest_for_any_tilt() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64) / ((1u64 << 53) as f64)
        };
        for _ in 0..2000 {
            let lx = 5.0 + 10.0 * rnd();
            let ly = 5.0 + 10.0 * rnd();
            let xy = (rnd() - 0.5) * lx;
            let c = Cell::tilted([0.0, 0.0], lx, ly, xy);
            let d = [(rnd() - 0.5) * 60.0, (rnd() - 0.5) * 60.0];
            let (m, img) = c.minimum_image(d);
            let t = c.translation(img);
            assert!(approx([d[0] + t[0], d[1] + t[1]], m));
            let m2 = m[0] * m[0] + m[1] * m[1];
            for q in -8..=8 {
                for p in -8..=8 {
                    let t = c.translation([p, q]);
                    let e = [d[0] + t[0], d[1] + t[1]];
                    assert!(e[0] * e[0] + e[1] * e[1] >= m2 - 1e-9, "tilt {xy} d {d:?}");
                }
            }
        }
    }

    #[test]
    fn short_fast_path_agrees_with_the_full_search() {
        let mut seed = 99u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64) / ((1u64 << 53) as f64)
        };
        for _ in 0..5000 {
            let c = Cell::tilted(
                [0.0, 0.0],
                8.0 + 4.0 * rnd(),
                8.0 + 4.0 * rnd(),
                (rnd() - 0.5) * 8.0,
            );
            let d = [(rnd() - 0.5) * 40.0, (rnd() - 0.5) * 40.0];
            let s = c.shortest_translation_sq();
            assert_eq!(c.minimum_image_short(d, s).1, c.minimum_image(d).1);
        }
    }

    #[test]
    fn flip_keeps_the_lattice_and_maps_windings() {
        let c = Cell::tilted([0.0, 0.0], 10.0, 8.0, 4.9);
        let f = c.flipped(1);
        assert!((f.xy + 5.1).abs() < 1e-12);
        for w in [[1i64, 0], [0, 1], [2, -3], [-1, 1]] {
            let wf = Cell::image_in_flipped(w, 1);
            assert!(approx(c.translation(w), f.translation(wf)));
        }
        // Same separations in both descriptions.
        let (d1, _) = c.separation([0.5, 0.5], [9.7, 7.8]);
        let (d2, _) = f.separation([0.5, 0.5], [9.7, 7.8]);
        assert!(approx(d1, d2));
    }
    #[test]
    fn inside_link_is_one_piece() {
        let c = Cell::orthogonal([0.0, 0.0], 10.0, 10.0);
        let p = c.segment_pieces([2.0, 2.0], [1.0, 0.5]);
        assert_eq!(p.len(), 1);
        assert!(approx(p[0].0, [2.0, 2.0]) && approx(p[0].1, [3.0, 2.5]));
    }

    /// A link across the top edge of a tilted cell re-enters at the bottom shifted
    /// by the tilt, and the two pieces add up to the link's length.
    #[test]
    fn link_across_lees_edwards_boundary_reenters_shifted() {
        let c = Cell::tilted([0.0, 0.0], 10.0, 8.0, 3.0);
        let r_i = c.absolute([0.5, 0.95]);
        let v = [0.0, 1.0];
        let p = c.segment_pieces(r_i, v);
        assert_eq!(p.len(), 2);
        let len: f64 = p
            .iter()
            .map(|(a, b)| ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt())
            .sum();
        assert!((len - 1.0).abs() < 1e-9);
        // The re-entering piece starts on the bottom edge, at the exit point minus b.
        let exit = p.iter().find(|(a, _)| approx(*a, r_i)).unwrap().1;
        let entry = p.iter().find(|(a, _)| !approx(*a, r_i)).unwrap().0;
        assert!(
            approx([exit[0] - 3.0, exit[1] - 8.0], entry),
            "{exit:?} {entry:?}"
        );
    }

    #[test]
    fn corner_crossing_gives_up_to_four_pieces() {
        let c = Cell::orthogonal([0.0, 0.0], 4.0, 4.0);
        let p = c.segment_pieces([3.8, 3.9], [0.6, 0.6]);
        let len: f64 = p
            .iter()
            .map(|(a, b)| ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt())
            .sum();
        assert!((len - 0.6 * 2f64.sqrt()).abs() < 1e-9);
        assert!(p.len() >= 3);
    }

    #[test]
    fn lammps_bounding_box_both_ways() {
        for xy in [-2.5, 0.0, 3.0] {
            let c = Cell::tilted([-1.0, 2.0], 10.0, 8.0, xy);
            let (lo, hi) = c.lammps_bounds();
            assert_eq!(lo[0], -1.0 + xy.min(0.0));
            assert_eq!(hi[0], 9.0 + xy.max(0.0));
            assert_eq!(Cell::from_lammps_bounds(lo, hi, xy), c);
        }
    }

    #[test]
    fn a_particle_at_a_corner_has_four_images() {
        let c = Cell::orthogonal([0.0, 0.0], 10.0, 10.0);
        assert_eq!(c.images_near([5.0, 5.0], [0.1, 0.1]).len(), 1);
        assert_eq!(c.images_near([0.2, 9.9], [0.1, 0.1]).len(), 4);
    }
}
