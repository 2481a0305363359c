//! Synthetic periodic bond lattices with independent U(0,1) "forces": exactly known
//! percolation problems (SPEC §6) to validate the whole analysis on.
//!
//! A bond is present at threshold `f_t` when its force `f >= f_t`, so the bond
//! occupation probability is `p = 1 - f_t`: square bond percolation has `f_c = 1/2`,
//! triangular bond percolation `f_c = 1 - 2 sin(pi/18)`.
//!
//! [`lattice_frames_scaled`] multiplies all forces of frame k by a scale `s_k` drawn
//! per frame ([`ForceScale`]): in absolute force units the frame's threshold is then
//! `s_k f_c`, and the ensemble's transition is smeared over the distribution of `s`,
//! while in units of each frame's mean force (`--threshold-unit mean-force`) the
//! threshold is again exactly known, [`critical_threshold_mean_force`].
//!
//! [`ForceScale::with_shape`] also changes the shape of each frame's force
//! distribution, `u -> u^{a_k}` with `a_k` drawn per frame: a monotone change that the
//! mean-force unit cannot undo and the rank unit (q = the kept fraction) does not see.

use crate::cell::Cell;
use crate::frame::network::{Bond, ForceNetwork};
use rand::Rng;

/// Lattice geometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LatticeKind {
    /// L x L square lattice, unit spacing, cell a = (L, 0), b = (0, L); 2 L^2 bonds.
    Square,
    /// L x L triangular lattice, unit spacing, rhombic cell a = (L, 0),
    /// b = (L/2, L sqrt(3)/2) (tilt Lx/2); 3 L^2 bonds.
    Triangular,
}

/// One periodic L x L lattice: node positions, its cell, and its bonds (forces unset).
#[derive(Clone, Debug)]
pub struct Lattice {
    /// Geometry.
    pub kind: LatticeKind,
    /// Linear size (nodes per row).
    pub l: usize,
    /// The periodic cell.
    pub cell: Cell,
    /// Node positions, node `u + L v` at `u e_u + v e_v`.
    pub positions: Vec<[f64; 2]>,
    /// Bonds with their images; `force` is 0 until [`Lattice::with_random_forces`].
    pub bonds: Vec<Bond>,
}

impl Lattice {
    /// Build the lattice of linear size `l >= 3` (smaller tori have double bonds).
    pub fn new(kind: LatticeKind, l: usize) -> Lattice {
        assert!(l >= 3, "lattice size must be at least 3");
        let (e_v, steps): ([f64; 2], &[(i64, i64)]) = match kind {
            LatticeKind::Square => ([0.0, 1.0], &[(1, 0), (0, 1)]),
            LatticeKind::Triangular => ([0.5, 3f64.sqrt() / 2.0], &[(1, 0), (0, 1), (-1, 1)]),
        };
        let lf = l as f64;
        let cell = Cell::tilted([0.0, 0.0], lf, lf * e_v[1], lf * e_v[0]);
        let li = l as i64;
        let mut positions = Vec::with_capacity(l * l);
        for v in 0..l {
            for u in 0..l {
                positions.push([u as f64 + v as f64 * e_v[0], v as f64 * e_v[1]]);
            }
        }
        let mut bonds = Vec::with_capacity(steps.len() * l * l);
        for v in 0..li {
            for u in 0..li {
                for &(du, dv) in steps {
                    let (uu, vv) = (u + du, v + dv);
                    let j = uu.rem_euclid(li) + li * vv.rem_euclid(li);
                    bonds.push(Bond {
                        i: (u + li * v) as u32,
                        j: j as u32,
                        image: [uu.div_euclid(li), vv.div_euclid(li)],
                        force: 0.0,
                    });
                }
            }
        }
        Lattice {
            kind,
            l,
            cell,
            positions,
            bonds,
        }
    }

    /// Number of nodes L^2.
    pub fn n_nodes(&self) -> usize {
        self.positions.len()
    }

    /// A copy of the bonds with independent U(0,1) forces (never exactly 0).
    pub fn random_forces(&self, rng: &mut impl Rng) -> Vec<Bond> {
        self.bonds
            .iter()
            .map(|b| Bond {
                force: 1.0 - rng.random::<f64>(),
                ..*b
            })
            .collect()
    }

    /// One random realization as a force network.
    pub fn with_random_forces(&self, rng: &mut impl Rng) -> ForceNetwork {
        ForceNetwork::from_bonds(self.n_nodes(), self.random_forces(rng))
    }
}

/// Exact bond-percolation thresholds in force units (`f_c = 1 - p_c`).
pub fn critical_threshold(kind: LatticeKind) -> f64 {
    match kind {
        LatticeKind::Square => 0.5,
        LatticeKind::Triangular => 1.0 - 2.0 * (std::f64::consts::PI / 18.0).sin(),
    }
}

/// Exact bond-percolation thresholds in units of each frame's mean force, the
/// `--threshold-unit mean-force` of the analysis (infinite-size limit).
///
/// The frame mean is taken over the contacts with f > 0, which on a lattice are all
/// its bonds (U(0,1) forces are never 0, and a positive scale keeps them positive).
/// Frame k's forces are `s_k u_b` with `u_b` U(0,1), so its mean is `s_k ū_k` with
/// `ū_k` the mean of the `u_b` over the frame's bonds, and the scale cancels:
/// `f_b / <f> = u_b / ū_k`. Bond b is present at threshold `t` when
/// `u_b >= t ū_k`, i.e. with probability `p = 1 - t ū_k`, so the frame percolates at
/// `t_c = (1 - p_c) / ū_k`. As L -> infinity `ū_k -> 1/2` (standard deviation
/// `1 / sqrt(12 n_bonds)`, i.e. `0.20 / L` on the square lattice), hence
/// `t_c = 2 f_c`: exactly 1 on the square lattice, `2 - 4 sin(pi/18) = 1.3054` on the
/// triangular one, whatever the distribution of the scales.
pub fn critical_threshold_mean_force(kind: LatticeKind) -> f64 {
    critical_threshold(kind) / 0.5
}

/// The force scale of lattice frames: every force of frame k is `s_k u` with `u`
/// U(0,1), a model of a packing whose overall stress level fluctuates from frame to
/// frame while the shape of its force distribution does not.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceScale {
    /// `S >= 1`: `ln s_k` is uniform on `[-ln S, ln S]` (log-uniform on `[1/S, S]`).
    spread: f64,
    /// `W >= 1`: frame k's forces are `s_k u^{a_k}`, `a_k` log-uniform on `[1/W, W]`
    /// (1: the U(0,1) shape).
    shape: f64,
}

impl ForceScale {
    /// Every frame keeps its U(0,1) forces (`S = 1`, [`lattice_frames`]).
    pub const FIXED: ForceScale = ForceScale {
        spread: 1.0,
        shape: 1.0,
    };

    /// Scales log-uniform on `[1/S, S]`, independently per frame; `S = 1` is
    /// [`ForceScale::FIXED`]. Refuses `S < 1` and non-finite `S`.
    pub fn log_uniform(spread: f64) -> crate::error::Result<ForceScale> {
        if !(spread.is_finite() && spread >= 1.0) {
            return Err(crate::error::Error::Invalid(format!(
                "force-scale spread {spread}: expected a finite S >= 1 (scales log-uniform on [1/S, S])"
            )));
        }
        Ok(ForceScale { spread, shape: 1.0 })
    }

    /// Also change the shape of every frame's distribution: frame k's forces become
    /// `s_k u^{a_k}`, `a_k` log-uniform on `[1/W, W]` (a monotone change per frame: the
    /// order of the frame's forces, hence its rank-unit curves, stay). Refuses `W < 1`.
    pub fn with_shape(self, shape: f64) -> crate::error::Result<ForceScale> {
        if !(shape.is_finite() && shape >= 1.0) {
            return Err(crate::error::Error::Invalid(format!(
                "force-shape spread {shape}: expected a finite W >= 1 (exponents log-uniform on [1/W, W])"
            )));
        }
        Ok(ForceScale { shape, ..self })
    }

    /// The spread S.
    pub fn spread(self) -> f64 {
        self.spread
    }

    /// The shape spread W.
    pub fn shape(self) -> f64 {
        self.shape
    }

    /// The exponents `a_k` of `frames` frames drawn from `seed`, from a stream of
    /// their own (so the forces and scales of a seed are the same whatever W).
    pub fn exponents(self, frames: usize, seed: u64) -> Vec<f64> {
        /// Stream (odd increment) of the exponent generator.
        const SHAPE_STREAM: u128 = 0x54a9_e54a_9e54_a9e5_4a9e_54a9_e54a_9e55;
        log_uniform_draws(self.shape, frames, seed, SHAPE_STREAM)
    }

    /// The scales `s_k` of `frames` frames drawn from `seed`. They come from a PCG
    /// stream of their own, so the U(0,1) forces of a seed are the same whatever S,
    /// and S = 1 gives scales exactly 1.
    pub fn scales(self, frames: usize, seed: u64) -> Vec<f64> {
        /// Stream (odd increment) of the scale generator, distinct from the
        /// force generator's `seed_from_u64` stream.
        const SCALE_STREAM: u128 = 0x5ca1_e5ca_1e5c_a1e5_ca1e_5ca1_e5ca_1e51;
        log_uniform_draws(self.spread, frames, seed, SCALE_STREAM)
    }
}

/// `frames` draws log-uniform on `[1/S, S]` from the PCG stream `stream` of `seed`;
/// exactly 1 when S = 1.
fn log_uniform_draws(spread: f64, frames: usize, seed: u64, stream: u128) -> Vec<f64> {
    if spread == 1.0 {
        return vec![1.0; frames];
    }
    let mut rng = rand_pcg::Pcg64::new(u128::from(seed), stream);
    let ln_s = spread.ln();
    (0..frames)
        .map(|_| (ln_s * (2.0 * rng.random::<f64>() - 1.0)).exp())
        .collect()
}

/// Frames of independent lattice realizations, as the dump writer takes them
/// (node k has id k + 1; contacts are the lattice bonds with their U(0,1) forces).
pub fn lattice_frames(
    kind: LatticeKind,
    l: usize,
    frames: usize,
    seed: u64,
) -> Vec<crate::frame::Frame> {
    lattice_frames_scaled(kind, l, frames, seed, ForceScale::FIXED)
}

/// As [`lattice_frames`], with frame k's forces multiplied by the k-th of
/// [`ForceScale::scales`] (in force units, frame k percolates near `s_k f_c`; in
/// mean-force units at [`critical_threshold_mean_force`]). [`ForceScale::FIXED`]
/// gives [`lattice_frames`]'s frames bit for bit.
pub fn lattice_frames_scaled(
    kind: LatticeKind,
    l: usize,
    frames: usize,
    seed: u64,
    scale: ForceScale,
) -> Vec<crate::frame::Frame> {
    use rand::SeedableRng;
    let lat = Lattice::new(kind, l);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let scales = scale.scales(frames, seed);
    let exponents = scale.exponents(frames, seed);
    (0..frames)
        .map(|f| {
            let mut bonds = lat.random_forces(&mut rng);
            if scale != ForceScale::FIXED {
                for b in &mut bonds {
                    b.force = scales[f] * b.force.powf(exponents[f]);
                }
            }
            crate::frame::Frame {
                timestep: f as i64 * 100,
                cell: lat.cell,
                ids: (1..=lat.n_nodes() as u64).collect(),
                positions: lat.positions.clone(),
                radii: None,
                contacts: bonds
                    .iter()
                    .map(|b| crate::frame::Contact {
                        i: b.i,
                        j: b.j,
                        force: b.force,
                    })
                    .collect(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn forces(frames: &[crate::frame::Frame]) -> Vec<Vec<u64>> {
        frames
            .iter()
            .map(|f| f.contacts.iter().map(|c| c.force.to_bits()).collect())
            .collect()
    }

    #[test]
    fn spread_one_gives_the_unscaled_frames_bit_for_bit() {
        let scaled = lattice_frames_scaled(
            LatticeKind::Square,
            6,
            5,
            11,
            ForceScale::log_uniform(1.0).unwrap(),
        );
        let plain = lattice_frames(LatticeKind::Square, 6, 5, 11);
        assert_eq!(forces(&scaled), forces(&plain));
        // A pinned value: frames written before the scale existed still come out.
        assert_eq!(
            plain[0].contacts[0].force,
            {
                use rand::{Rng, SeedableRng};
                1.0 - rand_pcg::Pcg64::seed_from_u64(11).random::<f64>()
            },
            "the first force of seed 11 is 1 - the first draw of Pcg64(11)"
        );
        assert_eq!(ForceScale::FIXED.scales(4, 3), vec![1.0; 4]);
    }

    #[test]
    fn scales_differ_per_frame_within_the_spread_and_multiply_the_same_forces() {
        let s = 2.0;
        let scale = ForceScale::log_uniform(s).unwrap();
        let scales = scale.scales(200, 5);
        assert!(scales.iter().all(|&k| (1.0 / s..=s).contains(&k)));
        let mut sorted = scales.clone();
        sorted.sort_by(f64::total_cmp);
        sorted.dedup();
        assert_eq!(sorted.len(), 200, "every frame its own scale");
        // log-uniform on [1/2, 2]: ln s uniform on [-ln 2, ln 2], so half the scales
        // below 1 and mean(ln s) = 0 +- ln2 / sqrt(3 * 200) = 0.028.
        let below = scales.iter().filter(|&&k| k < 1.0).count();
        assert!((70..=130).contains(&below), "{below} of 200 below 1");
        let mean_ln = scales.iter().map(|k| k.ln()).sum::<f64>() / 200.0;
        assert!(mean_ln.abs() < 0.1, "mean ln s = {mean_ln}");
        assert!(sorted[0] < 0.6 && sorted[199] > 1.7, "{sorted:?}");
        // Same seed: same scales; the forces are the unscaled ones times s_k.
        assert_eq!(scale.scales(200, 5), scales);
        let scaled = lattice_frames_scaled(LatticeKind::Triangular, 4, 3, 5, scale);
        let plain = lattice_frames(LatticeKind::Triangular, 4, 3, 5);
        for (k, (a, b)) in scaled.iter().zip(&plain).enumerate() {
            for (ca, cb) in a.contacts.iter().zip(&b.contacts) {
                assert_eq!((ca.i, ca.j), (cb.i, cb.j));
                assert_eq!(ca.force, cb.force * scales[k]);
            }
        }
    }

    #[test]
    fn mean_force_units_do_not_see_the_scale() {
        // Same seed, hence the same U(0,1) draws: in mean-force units every frame's
        // network and first-spanning force are those of the unscaled frame (to rounding).
        use crate::frame::percolation::first_spanning_force;
        use crate::frame::thresholds::ThresholdUnit;
        let scale = ForceScale::log_uniform(3.0).unwrap();
        let scaled = lattice_frames_scaled(LatticeKind::Square, 8, 6, 9, scale);
        let plain = lattice_frames(LatticeKind::Square, 8, 6, 9);
        for (a, b) in scaled.iter().zip(&plain) {
            let (na, mean_a) = a.network_in(ThresholdUnit::MeanForce);
            let (nb, mean_b) = b.network_in(ThresholdUnit::MeanForce);
            assert!(mean_a != mean_b, "the absolute means differ by the scale");
            for (x, y) in na.bonds.iter().zip(&nb.bonds) {
                assert!((x.force - y.force).abs() < 1e-12, "{x:?} {y:?}");
            }
            let (fa, fb) = (
                first_spanning_force(&na).unwrap(),
                first_spanning_force(&nb).unwrap(),
            );
            assert!((fa - fb).abs() < 1e-12, "{fa} {fb}");
        }
    }

    #[test]
    fn spreads_below_one_or_not_finite_are_refused() {
        for s in [0.5, 0.0, -2.0, f64::NAN, f64::INFINITY] {
            assert!(ForceScale::log_uniform(s).is_err(), "S = {s}");
        }
    }

    #[test]
    fn mean_force_thresholds_are_twice_the_force_thresholds() {
        assert_eq!(critical_threshold_mean_force(LatticeKind::Square), 1.0);
        let tri = critical_threshold_mean_force(LatticeKind::Triangular);
        assert!((tri - (2.0 - 4.0 * (std::f64::consts::PI / 18.0).sin())).abs() < 1e-15);
        assert!((tri - 1.3054).abs() < 1e-4);
    }

    #[test]
    fn images_agree_with_minimum_image_of_positions() {
        for kind in [LatticeKind::Square, LatticeKind::Triangular] {
            let lat = Lattice::new(kind, 5);
            assert_eq!(
                lat.bonds.len(),
                if kind == LatticeKind::Square { 50 } else { 75 }
            );
            for b in &lat.bonds {
                let (d, image) = lat
                    .cell
                    .separation(lat.positions[b.i as usize], lat.positions[b.j as usize]);
                assert_eq!(image, b.image, "{kind:?} bond {b:?}");
                assert!(((d[0] * d[0] + d[1] * d[1]).sqrt() - 1.0).abs() < 1e-9);
            }
        }
    }
}
