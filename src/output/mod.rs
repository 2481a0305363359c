//! The output layer: one module per file the tools write or read back, each with
//! one schema type and one write/read pair. The fits, the figures, REPORT.md and
//! the analysis all go through these modules; nothing else names a file's columns
//! or keys.
//!
//! | file | module | schema type |
//! |---|---|---|
//! | `results.h5` | [`results_h5`] | [`crate::reduce::curves::GroupCurves`], [`crate::reduce::critical::GroupCritical`], [`crate::reduce::critical::Snapshot`], [`crate::reduce::fits::FitReport`] |
//! | `curves.csv` | [`curves_csv`] | [`crate::reduce::curves::GroupCurves`] (means and errors) |
//! | `per_frame.csv` | [`per_frame_csv`] | [`crate::reduce::runs::RunResult`] |
//! | `exponents.csv`, `exponents_rigid.csv` | [`exponents_csv`] | [`crate::reduce::scaling::exponents::ExponentsRow`] |
//! | `rate_law.json` | [`rate_law_json`] | [`crate::reduce::scaling::power_law::RateLaw`] |
//! | `summary.json` | [`summary_json`] | [`summary_json::Summary`] |
//! | `.cache/run-HASH.json` | [`cache`] | [`crate::frame::sweep::RunData`] |
//! | `*.partial.h5` | [`partial`] | [`partial::Partial`] (a run's [`crate::frame::sweep::RunData`] and provenance) |
//! | `realizations.md` | [`realizations_md`] | [`realizations_md::RealizationFits`] |
//! | `systematics.json`, `SYSTEMATICS.md` | [`systematics`] | [`systematics::BudgetRow`] |
//! | `REPORT.md` | [`report_md`] (one analysis), [`report_across_rates`] (all rates), [`campaign_report`] (a campaign) | built from the files above |
//!
//! Every file is written atomically ([`write_atomic`]); numbers are spelled by
//! [`crate::number`].

mod atomic;
pub mod cache;
pub mod campaign_report;
pub mod commit;
pub mod curves_csv;
pub mod drift_csv;
pub mod exponents_csv;
pub mod network_graph;
pub mod partial;
pub mod per_frame_csv;
pub mod rate_law_json;
pub mod realizations_md;
pub mod report_across_rates;
pub mod report_both_units;
pub mod report_md;
pub mod results_h5;
pub mod seal;
pub mod summary_json;
pub mod systematics;

pub use atomic::{create_out_dir, probe_writable, write_atomic, Staged};

/// Base names of the figures in `OUT/figures/` (SPEC §7), each as `.png` and `.svg`.
pub const FIGURE_NAMES: [&str; 5] = [
    "fig1_snapshots",
    "fig2_fss",
    "fig3_exponents",
    "fig4_eta",
    "fig5_rate_law",
];
