//! Windings of one rigid cluster and the wrapping rules of SPEC §3.
//!
//! A cycle of bonds inside a rigid cluster returns to its start displaced by a lattice
//! translation `p a + q b`, its winding `(p, q)`. The windings of a cluster generate a
//! sublattice of `Z^2`; only its rank and, at rank 1, its direction matter for wrapping:
//! - `wraps_y`: some winding has `q != 0`;
//! - `wraps_x`: the sublattice holds a pure-`a` vector (rank 2, or rank 1 along `q = 0`).
//!
//! A box flip `b -> b - f a` maps `(p, q)` to `(p + f q, q)`, which keeps both `q` and
//! the rank, so the flags do not change when LAMMPS flips the cell.

/// The same winding summary the connectivity sweep uses: one implementation of the
/// SPEC §3 rules for connected and rigid clusters alike.
pub use crate::frame::percolation::Windings;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::{Cell, Image};

    #[test]
    fn rules_of_spec_section_3() {
        let mut w = Windings::none();
        assert!(!w.spans());
        w.add([0, 0]);
        assert!(!w.spans());
        w.add([1, 1]);
        assert!(
            w.wraps_y() && !w.wraps_x(),
            "a diagonal winding wraps y only"
        );
        w.add([-2, -2]);
        assert_eq!(w.rank(), 1);
        assert!(!w.wraps_x());
        w.add([1, 0]);
        assert!(w.wraps_x() && w.wraps_y() && w.wraps_both());

        let mut x = Windings::none();
        x.add([3, 0]);
        assert!(x.wraps_x() && !x.wraps_y() && !x.wraps_both());
    }

    #[test]
    fn merge_keeps_the_span() {
        let mut a = Windings::none();
        a.add([1, 1]);
        let mut b = Windings::none();
        b.add([1, -1]);
        a.merge(&b);
        assert_eq!(a.rank(), 2);
        let mut c = Windings::none();
        c.merge(&a);
        assert_eq!(c, a);
    }

    /// Flags are unchanged when every winding is re-expressed in a flipped basis.
    #[test]
    fn flags_survive_box_flips() {
        let sets: [&[Image]; 5] = [
            &[[1, 0]],
            &[[0, 1]],
            &[[1, 1], [2, 2]],
            &[[1, -1], [0, 2]],
            &[[2, 0], [-4, 0]],
        ];
        for set in sets {
            let mut w = Windings::none();
            set.iter().for_each(|&s| w.add(s));
            for flips in [-2, -1, 1, 3] {
                let mut f = Windings::none();
                set.iter()
                    .for_each(|&s| f.add(Cell::image_in_flipped(s, flips)));
                assert_eq!(
                    (w.wraps_x(), w.wraps_y(), w.wraps_both()),
                    (f.wraps_x(), f.wraps_y(), f.wraps_both()),
                    "{set:?} flips {flips}"
                );
            }
        }
    }
}
