//! The observables of one frame at every threshold of a sweep (SPEC §4): what every
//! per-frame analysis (connected or rigid clusters) hands to the reducers.

use serde::{Deserialize, Serialize};

/// Observables of one frame at every threshold of the grid (SPEC §4), index-aligned
/// with the threshold grid.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FrameObservables {
    /// Some cluster wraps along x (SPEC §3).
    pub wrap_x: Vec<bool>,
    /// Some cluster wraps along y.
    pub wrap_y: Vec<bool>,
    /// Some single cluster wraps along both x and y.
    pub wrap_both: Vec<bool>,
    /// Size (nodes) of the largest cluster.
    pub largest: Vec<u32>,
    /// Size of the largest spanning cluster, 0 if none spans.
    pub largest_wrap: Vec<u32>,
    /// Sum of s^2 over all clusters except one largest.
    pub chi_sum: Vec<f64>,
    /// `chi_sum` without isolated nodes (clusters of >= 2 nodes except one largest);
    /// empty when not measured (the rigid clusters).
    #[serde(default)]
    pub chi_ns_sum: Vec<f64>,
}

impl FrameObservables {
    /// Reverse the order of the thresholds in every record (the rank unit's sweep
    /// runs over 1 - q: [`crate::frame::sweep::Sweep`]).
    pub fn reverse_thresholds(&mut self) {
        self.wrap_x.reverse();
        self.wrap_y.reverse();
        self.wrap_both.reverse();
        self.largest.reverse();
        self.largest_wrap.reverse();
        self.chi_sum.reverse();
        self.chi_ns_sum.reverse();
    }

    /// Empty observables for `n` thresholds.
    pub fn with_len(n: usize) -> FrameObservables {
        FrameObservables {
            wrap_x: vec![false; n],
            wrap_y: vec![false; n],
            wrap_both: vec![false; n],
            largest: vec![0; n],
            largest_wrap: vec![0; n],
            chi_sum: vec![0.0; n],
            chi_ns_sum: Vec::new(),
        }
    }

    /// Number of thresholds.
    pub fn len(&self) -> usize {
        self.largest.len()
    }

    /// True when there are no thresholds.
    pub fn is_empty(&self) -> bool {
        self.largest.is_empty()
    }
}
