//! Speed against error of the finite-size-scaling fits (issue 4, item 7): square-lattice
//! bond percolation (exactly known, SPEC §6) at increasing numbers of samples per
//! size; for each, the deviation of f_c and nu (and beta/nu, gamma/nu, d_f) from the
//! exact values, their bootstrap sigma, and the CPU seconds spent (generation +
//! sweep + fits). Prints a Markdown table and writes `OUT/accuracy_square.csv`.
//!
//! `cargo run --release --bin shearperc-accuracy -- --sizes 16,32,64,128,256 --samples 250,500,1000,2000,4000 --out accuracy`

use clap::Parser;
use shearperc::reduce::scaling::exponents::{fit_rate_group, FitOptions};
use shearperc::reduce::scaling::lattice_validation::{exact, linear_grid, square_lattice_group};
use shearperc::reduce::scaling::mean_and_std;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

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

/// CPU seconds (user + system, all threads) of this process, from /proc/self/stat.
fn process_cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the parenthesised command name; utime and stime are fields 14, 15.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| {
        f.get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    (ticks(11) + ticks(12)) / 100.0 // USER_HZ is 100 on Linux
}

struct Trial {
    cpu: f64,
    wall: f64,
    values: [f64; 5],
    errors: [f64; 5],
}

const NAMES: [&str; 5] = ["f_c", "nu", "beta_over_nu", "gamma_over_nu", "d_f"];
const EXACT: [f64; 5] = [
    exact::F_C,
    exact::NU,
    exact::BETA_OVER_NU,
    exact::GAMMA_OVER_NU,
    exact::D_F,
];

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    anyhow::ensure!(args.grid.len() == 3, "--grid takes START,STOP,COUNT");
    let grid = linear_grid(args.grid[0], args.grid[1], args.grid[2] as usize);
    std::fs::create_dir_all(&args.out)?;
    let csv_path = args.out.join("accuracy_square.csv");
    let mut csv = std::fs::File::create(&csv_path)?;
    let mut header = vec![
        "sizes".to_string(),
        "samples".into(),
        "repeats".into(),
        "cpu_s".into(),
        "wall_s".into(),
    ];
    for n in NAMES {
        for s in ["dev", "sigma_boot", "spread"] {
            header.push(format!("{n}_{s}"));
        }
    }
    writeln!(csv, "{}", header.join(","))?;
    let sizes_label = args
        .sizes
        .iter()
        .map(|l| l.to_string())
        .collect::<Vec<_>>()
        .join(" ");
    println!(
        "square lattice, L = {sizes_label}, {} bootstrap replicates, {} threads",
        args.bootstrap,
        rayon::current_num_threads()
    );
    println!("| samples/size | CPU s | wall s | f_c - 1/2 | sigma(f_c) | nu - 4/3 | sigma(nu) | nu dev % | beta/nu | gamma/nu | d_f |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for &samples in &args.samples {
        let trials: Vec<Trial> = (0..args.repeats)
            .map(|r| -> anyhow::Result<Trial> {
                let (c0, t0) = (process_cpu_seconds(), Instant::now());
                let seed = args
                    .seed
                    .wrapping_add(1000 * r as u64)
                    .wrapping_add(samples as u64);
                let groups: Vec<_> = args
                    .sizes
                    .iter()
                    .map(|&l| square_lattice_group(l, samples, 100, &grid, seed))
                    .collect();
                let fit = fit_rate_group(
                    &groups,
                    &FitOptions {
                        bootstrap: args.bootstrap,
                        seed,
                        ..Default::default()
                    },
                )?;
                let row = fit.row;
                Ok(Trial {
                    cpu: process_cpu_seconds() - c0,
                    wall: t0.elapsed().as_secs_f64(),
                    values: [
                        row.f_c,
                        row.nu,
                        row.beta_over_nu,
                        row.gamma_over_nu,
                        row.d_f,
                    ],
                    errors: [
                        row.f_c_err,
                        row.nu_err,
                        row.beta_over_nu_err,
                        row.gamma_over_nu_err,
                        row.d_f_err,
                    ],
                })
            })
            .collect::<anyhow::Result<_>>()?;
        let mean =
            |f: &dyn Fn(&Trial) -> f64| mean_and_std(&trials.iter().map(f).collect::<Vec<_>>());
        let mut fields = vec![
            sizes_label.clone(),
            samples.to_string(),
            args.repeats.to_string(),
            format!("{}", mean(&|t| t.cpu).0),
            format!("{}", mean(&|t| t.wall).0),
        ];
        let mut cells = Vec::new();
        for (k, exact_value) in EXACT.iter().enumerate() {
            let (dev, spread) = mean(&|t| t.values[k] - exact_value);
            let sigma = mean(&|t| t.errors[k]).0;
            fields.extend([
                format!("{dev}"),
                format!("{sigma}"),
                if spread.is_nan() {
                    String::new()
                } else {
                    format!("{spread}")
                },
            ]);
            cells.push((dev, sigma));
        }
        writeln!(csv, "{}", fields.join(","))?;
        println!(
            "| {samples} | {:.1} | {:.1} | {:+.5} | {:.5} | {:+.4} | {:.4} | {:+.2} | {:.4}({:.4}) | {:.4}({:.4}) | {:.4}({:.4}) |",
            mean(&|t| t.cpu).0,
            mean(&|t| t.wall).0,
            cells[0].0,
            cells[0].1,
            cells[1].0,
            cells[1].1,
            100.0 * cells[1].0 / exact::NU,
            cells[2].0 + EXACT[2],
            cells[2].1,
            cells[3].0 + EXACT[3],
            cells[3].1,
            cells[4].0 + EXACT[4],
            cells[4].1,
        );
    }
    eprintln!("wrote {}", csv_path.display());
    Ok(())
}
