//! `shearperc`: make the data (LAMMPS decks, runs, sweeps), refit and redraw. The
//! arguments live here (`analysis_commands`, `simulation_commands`: clap structs and
//! the few lines that hand them to the library); the work is the library's.

mod analysis_commands;
#[path = "../common/exit.rs"]
mod exit;
#[path = "../common/memory.rs"]
mod memory;
mod simulation_commands;

use analysis_commands::{
    CampaignReportArgs, DriftArgs, FiguresArgs, FitArgs, LatticeArgs, RateLawArgs,
    RealizationsArgs, ReportArgs, SlowEndReportArgs, SystematicsArgs,
};
use clap::{Parser, Subcommand};
use shearperc::frame::thresholds::ThresholdUnit;
use shearperc::output::network_graph::{self, GraphFormat};
use simulation_commands::{CheckArgs, DeckArgs, PruneArgs, RunArgs, SweepArgs};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "shearperc",
    version,
    about = "Sheared granular packings: LAMMPS decks, runs and sweeps; fits and synthetic lattices"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write a run directory: in.lmp (the LAMMPS deck) and run.json.
    Deck(DeckArgs),
    /// Run or resume run directories with LAMMPS, then check their frames.
    Run(RunArgs),
    /// Write and run (locally or as SLURM arrays) every run of a grid.
    Sweep(SweepArgs),
    /// List every run under a root as planned/running/partial/done/pruned/corrupt with frame counts.
    Check(CheckArgs),
    /// Delete DONE runs' dumps once partial results verified to hold all their frames exist.
    Prune(PruneArgs),
    /// Rerun only the scaling fits from an existing results.h5.
    Fit(FitArgs),
    /// The finite-size drift: the fits on subsets of each rate's sizes (drift.csv, figure).
    Drift(DriftArgs),
    /// The systematic-error budget: each exponent against other strain cuts, size
    /// windows, threshold units and estimators (systematics.json, SYSTEMATICS.md).
    Systematics(SystematicsArgs),
    /// Fit every realization of a campaign's rates alone over the sizes they share and
    /// write the table of their spread against the errors they report.
    Realizations(RealizationsArgs),
    /// Redraw the figures from an existing results.h5 (and exponents.csv, rate_law.json).
    Figures(FiguresArgs),
    /// Write DIR/REPORT.md from an analysis' files.
    Report(ReportArgs),
    /// Fit the nu(rate) law and draw Figs. 3-5 across analyses of one rate each.
    RateLaw(RateLawArgs),
    /// Write OUT/REPORT.md of a campaign from its analyses under OUT (as
    /// `make reproduce-rate-law` makes them) and its runs' logs under --results.
    CampaignReport(CampaignReportArgs),
    /// Write OUT/REPORT.md of the slow end from its analyses under OUT (as
    /// `make reproduce-slow-end` makes them) and the slow-end runs' logs.
    SlowEndReport(SlowEndReportArgs),
    /// Write a synthetic lattice bond-percolation run (a known answer) as dumps.
    Lattice(LatticeArgs),
    /// Export one frame's force network at one threshold for network tools (GraphML for
    /// Gephi and networkx, DOT for Graphviz, node-link JSON).
    Network(NetworkArgs),
}

/// `shearperc network`: arguments only; the work is `output::network_graph`.
#[derive(clap::Args)]
struct NetworkArgs {
    /// The run directory (atoms.dump[.gz|.zst] and pairs.dump[.gz|.zst]).
    run: PathBuf,
    /// Frame index in file order, from 0.
    #[arg(long, default_value_t = 0)]
    frame: usize,
    /// Keep contacts with f >= this threshold (in --threshold-unit).
    #[arg(long)]
    threshold: f64,
    /// force (Kn d0), mean-force (f / the frame's mean contact force) or rank (q:
    /// keep this fraction of the frame's bonds, the strongest first).
    #[arg(long, default_value = "force")]
    threshold_unit: ThresholdUnit,
    /// graphml, dot or json (default: from --out's extension, else graphml).
    #[arg(long)]
    format: Option<GraphFormat>,
    /// Output file (default: standard output).
    #[arg(long)]
    out: Option<PathBuf>,
}

impl NetworkArgs {
    fn run(self) -> anyhow::Result<()> {
        let format = self
            .format
            .or_else(|| self.out.as_deref().and_then(GraphFormat::of_path))
            .unwrap_or(GraphFormat::GraphMl);
        let g = network_graph::export_frame(
            &self.run,
            self.frame,
            self.threshold,
            self.threshold_unit,
        )?;
        let text = g.to_text(format);
        match &self.out {
            Some(path) => {
                shearperc::output::write_atomic(path, text.as_bytes())?;
                eprintln!(
                    "wrote {}: {} particles, {} bonds with f >= {} ({})",
                    path.display(),
                    g.graph.node_count(),
                    g.graph.edge_count(),
                    self.threshold,
                    self.threshold_unit.as_str()
                );
            }
            None => print!("{text}"),
        }
        Ok(())
    }
}

fn main() -> std::process::ExitCode {
    memory::keep_freed_memory();
    let result: anyhow::Result<()> = match Cli::parse().command {
        Command::Deck(args) => args.run(),
        Command::Run(args) => args.run(),
        Command::Sweep(args) => args.run(),
        Command::Check(args) => args.run(),
        Command::Prune(args) => args.run(),
        Command::Fit(args) => args.run().map_err(Into::into),
        Command::Drift(args) => args.run().map_err(Into::into),
        Command::Systematics(args) => args.run().map_err(Into::into),
        Command::Realizations(args) => args.run().map_err(Into::into),
        Command::Lattice(args) => args.run().map_err(Into::into),
        Command::Figures(args) => args.run().map_err(Into::into),
        Command::Report(args) => args.run().map_err(Into::into),
        Command::RateLaw(args) => args.run().map_err(Into::into),
        Command::CampaignReport(args) => args.run().map_err(Into::into),
        Command::SlowEndReport(args) => args.run().map_err(Into::into),
        Command::Network(args) => args.run(),
    };
    exit::exit_status(result)
}
