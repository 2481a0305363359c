//! Speed against error of the finite-size-scaling fits on the square lattice: the
//! study of [`shearperc::reduce::scaling::accuracy`] behind command-line arguments.
//! Prints a Markdown table and writes `OUT/accuracy_square.csv`.
//!
//! `cargo run --release --bin shearperc-accuracy -- --sizes 16,32,64,128,256 --samples 250,500,1000,2000,4000 --out accuracy`

use anyhow::Context;
use clap::Parser;
use shearperc::output::write_atomic;
use shearperc::reduce::scaling::accuracy::{
    accuracy_study, csv_header, AccuracyOptions, MARKDOWN_HEADER,
};
use std::path::PathBuf;

#[path = "common/exit.rs"]
mod exit;

#[derive(Parser)]
#[command(
    about = "Bias and bootstrap sigma of f_c, nu against samples and CPU time (square lattice)"
)]
struct Args {
    /// Linear lattice sizes L (N = L^2).
    #[arg(long, value_delimiter = ',', default_value = "16,32,64,128,256")]
    sizes: Vec<usize>,
    /// Samples (independent lattices) per size, one table row each.
    #[arg(long, value_delimiter = ',', default_value = "250,500,1000,2000,4000")]
    samples: Vec<usize>,
    /// Independent repetitions per row (>= 2 also gives the true spread of the estimates).
    #[arg(long, default_value_t = 1)]
    repeats: usize,
    /// Bootstrap replicates per fit.
    #[arg(long, default_value_t = 100)]
    bootstrap: usize,
    /// Threshold grid START,STOP,COUNT (uniform, shared by all sizes).
    #[arg(long, default_value = "0.3,0.7,801", value_delimiter = ',')]
    grid: Vec<f64>,
    /// Output directory.
    #[arg(long, default_value = "accuracy")]
    out: PathBuf,
    /// Base seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

fn main() -> std::process::ExitCode {
    exit::exit_status(run(Args::parse()))
}

fn run(args: Args) -> anyhow::Result<()> {
    anyhow::ensure!(args.grid.len() == 3, "--grid takes START,STOP,COUNT");
    let opts = AccuracyOptions {
        sizes: args.sizes,
        samples: args.samples,
        repeats: args.repeats,
        bootstrap: args.bootstrap,
        grid: (args.grid[0], args.grid[1], args.grid[2] as usize),
        seed: args.seed,
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let csv_path = args.out.join("accuracy_square.csv");
    let sizes_label = opts
        .sizes
        .iter()
        .map(|l| l.to_string())
        .collect::<Vec<_>>()
        .join(" ");
    println!(
        "square lattice, L = {sizes_label}, {} bootstrap replicates, {} threads",
        opts.bootstrap,
        rayon::current_num_threads()
    );
    println!("{MARKDOWN_HEADER}");
    // The CSV is rewritten whole (atomically) after each row, so an interrupted study
    // leaves the rows it finished and never a half-written line.
    let mut csv = csv_header() + "\n";
    accuracy_study(&opts, |row| -> anyhow::Result<()> {
        csv += &(row.csv_line(&sizes_label) + "\n");
        write_atomic(&csv_path, csv.as_bytes())?;
        println!("{}", row.markdown_line());
        Ok(())
    })?;
    eprintln!("wrote {}", csv_path.display());
    Ok(())
}
