//! Arguments and entry points of the `shearperc` subcommands that belong to the
//! analysis side (`fit`, `lattice`); the simulation side lives in
//! [`shearperc::simulation::cli`].

use shearperc::error::{Error, Result};
use shearperc::read::dump::writer::{write_run, WriteOptions};
use shearperc::read::lattice::{lattice_frames_scaled, ForceScale, LatticeKind};
use shearperc::reduce::scaling::exponents::FitOptions;
use shearperc::reduce::scaling::power_law::RateLawOptions;
use std::path::PathBuf;

/// `shearperc fit RESULTS_H5`: rerun only the scaling fits of an existing analysis.
#[derive(clap::Args, Debug)]
pub struct FitArgs {
    /// results.h5 written by shearperc-analyze, or the directory holding it.
    pub results: PathBuf,
    /// Output directory for exponents.csv and rate_law.json (default: beside results.h5).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Bootstrap replicates.
    #[arg(long, default_value_t = 200)]
    pub bootstrap: usize,
    /// Crossover rate rc of the nu(rate) law.
    #[arg(long, default_value_t = 1e-5)]
    pub rc: f64,
    /// Fit rc too.
    #[arg(long)]
    pub fit_rc: bool,
}

/// The results.h5 an argument names: the file itself, or `DIR/results.h5` for an
/// analysis directory; an error saying what was expected when there is none (HDF5's
/// own message for a directory is an errno dump).
pub fn results_file(given: &std::path::Path) -> Result<PathBuf> {
    let file = if given.is_dir() {
        given.join("results.h5")
    } else {
        given.to_path_buf()
    };
    if !file.is_file() {
        return Err(Error::Invalid(format!(
            "{}: no such file; expected the results.h5 written by shearperc-analyze, or its output directory",
            file.display()
        )));
    }
    Ok(file)
}

impl FitArgs {
    /// Run the subcommand.
    pub fn run(mut self) -> Result<()> {
        self.results = results_file(&self.results)?;
        let out = self
            .out
            .clone()
            .unwrap_or_else(|| self.results.parent().map(PathBuf::from).unwrap_or_default());
        let report = shearperc::analyze::refit(
            &self.results,
            &out,
            &FitOptions {
                bootstrap: self.bootstrap,
                ..FitOptions::default()
            },
            &RateLawOptions {
                rc: self.rc,
                fit_rc: self.fit_rc,
                ..RateLawOptions::default()
            },
        )?;
        for n in &report.notes {
            eprintln!("note: {n}");
        }
        for f in &report.fits {
            let r = &f.row;
            eprintln!(
                "rate {}: f_c = {} +- {}, nu = {} +- {}",
                r.rate, r.f_c, r.f_c_err, r.nu, r.nu_err
            );
        }
        eprintln!("wrote fits into {}", out.display());
        Ok(())
    }
}

/// `shearperc systematics BASELINE... --cut DIR... --unit DIR... [--realizations DIR...]
/// --out DIR`: the
/// systematic-error budget of every exponent of every rate of the baseline analyses.
#[derive(clap::Args, Debug)]
pub struct SystematicsArgs {
    /// Baseline analysis directories (exponents.csv, results.h5, summary.json).
    #[arg(required = true)]
    pub baselines: Vec<PathBuf>,
    /// Analyses of the same inputs with another --discard-strain (matched by rate).
    #[arg(long = "cut", num_args = 1..)]
    pub cuts: Vec<PathBuf>,
    /// Analyses of the same inputs in another --threshold-unit (matched by rate).
    #[arg(long = "unit", num_args = 1..)]
    pub units: Vec<PathBuf>,
    /// Analyses of one realization each over the sizes every realization of its rate
    /// has (matched by rate): the realization check, which inflates a statistical
    /// error whose realizations scatter more than 1.6 times it.
    #[arg(long = "realizations", num_args = 1..)]
    pub realizations: Vec<PathBuf>,
    /// Output directory for systematics.json and SYSTEMATICS.md.
    #[arg(long)]
    pub out: PathBuf,
    /// Bootstrap replicates of the size-window refits.
    #[arg(long, default_value_t = 200)]
    pub bootstrap: usize,
}

impl SystematicsArgs {
    /// Run the subcommand.
    pub fn run(self) -> Result<()> {
        let rows = shearperc::analyze::budget(
            &shearperc::analyze::BudgetInputs {
                baselines: &self.baselines,
                cuts: &self.cuts,
                units: &self.units,
                realizations: &self.realizations,
            },
            &FitOptions {
                bootstrap: self.bootstrap,
                ..FitOptions::default()
            },
        )?;
        for f in shearperc::output::systematics::write(&rows, &self.out)? {
            eprintln!("wrote {}", f.display());
        }
        Ok(())
    }
}

/// `shearperc drift RESULTS_H5 --out DIR`: the scaling fits again on subsets of each
/// rate's sizes (every tail from N_min up with >= 3 sizes, every window of `--window`
/// consecutive sizes), into drift.csv and one figure per rate.
#[derive(clap::Args, Debug)]
pub struct DriftArgs {
    /// results.h5 written by shearperc-analyze, or the directory holding it.
    pub results: PathBuf,
    /// Output directory for drift.csv and fig_drift_rate*.png/svg.
    #[arg(long)]
    pub out: PathBuf,
    /// Sizes per window of consecutive sizes (>= 3).
    #[arg(long, default_value_t = 3)]
    pub window: usize,
    /// Bootstrap replicates of each fit.
    #[arg(long, default_value_t = 200)]
    pub bootstrap: usize,
}

impl DriftArgs {
    /// Run the subcommand.
    pub fn run(self) -> Result<()> {
        if self.window < 3 {
            return Err(Error::Invalid(format!(
                "--window {}: a scaling fit needs at least three sizes",
                self.window
            )));
        }
        let results = results_file(&self.results)?;
        let d = shearperc::analyze::drift(
            &results,
            &self.out,
            &FitOptions {
                bootstrap: self.bootstrap,
                ..FitOptions::default()
            },
            self.window,
        )?;
        for n in d.notes.iter().chain(&d.skipped) {
            eprintln!("note: {n}");
        }
        for p in &d.points {
            let r = &p.row;
            eprintln!(
                "rate {} N = {}..{} ({} sizes, {}): nu = {} +- {}",
                r.rate,
                r.n_min,
                r.n_max,
                r.n_sizes,
                p.set.as_str(),
                r.nu,
                r.nu_err
            );
        }
        eprintln!("wrote {} files into {}", d.files.len(), self.out.display());
        Ok(())
    }
}

/// `shearperc rate-law ANALYSIS...`: the nu(rate) law and Figs. 3-5 across analyses of
/// one rate each (each rate with its own threshold grid).
#[derive(clap::Args, Debug)]
pub struct RateLawArgs {
    /// Analysis directories of shearperc-analyze (each with its exponents.csv).
    #[arg(required = true)]
    pub analyses: Vec<PathBuf>,
    /// Output directory: exponents.csv (all rows), rate_law.json, rate_law_widths.json
    /// (the law through the transition widths' nu, both units), figures/.
    #[arg(long)]
    pub out: PathBuf,
    /// Crossover rate rc of the law.
    #[arg(long, default_value_t = 1e-5)]
    pub rc: f64,
}

impl RateLawArgs {
    /// Run the subcommand.
    pub fn run(self) -> Result<()> {
        let c = shearperc::analyze::combine_rates(
            &self.analyses,
            &self.out,
            &RateLawOptions {
                rc: self.rc,
                ..RateLawOptions::default()
            },
        )?;
        for r in &c.rows {
            eprintln!(
                "rate {}: nu = {} +- {}, gamma = {} +- {}",
                r.rate, r.nu, r.nu_err, r.gamma, r.gamma_err
            );
        }
        if let Some(l) = &c.law {
            eprintln!(
                "rate law: a = {} +- {}, b = {} +- {}, a' = {} +- {}",
                l.a, l.a_err, l.b, l.b_err, l.a_prime, l.a_prime_err
            );
        }
        if let Some(x) = &c.crossover {
            eprintln!(
                "crossover (rc, nu0 free): nu0 = {} +- {}, a = {} +- {}, b = {} +- {}, rc = {} +- {}, chi2 = {} ({} dof)",
                x.nu0, x.nu0_err, x.a, x.a_err, x.b, x.b_err, x.rc, x.rc_err, x.chi2, x.dof
            );
        }
        for (unit, law) in [
            ("absolute-force", &c.width_laws.force),
            ("mean-force", &c.width_laws.mean_force),
        ] {
            if let Some(l) = law {
                eprintln!(
                    "rate law through the {unit} widths' nu: a = {} +- {}, b = {} +- {}",
                    l.a, l.a_err, l.b, l.b_err
                );
            }
        }
        for n in &c.notes {
            eprintln!("{n}");
        }
        Ok(())
    }
}

/// `shearperc figures RESULTS_H5`: redraw the figures from an analysis' files alone.
#[derive(clap::Args, Debug)]
pub struct FiguresArgs {
    /// results.h5 written by shearperc-analyze, or the directory holding it (exponents.csv and rate_law.json are
    /// read from the same directory when present).
    pub results: PathBuf,
    /// Output directory (default: figures/ beside results.h5).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Rate group of Fig. 2 (default: the lowest rate).
    #[arg(long)]
    pub fig2_rate: Option<f64>,
}

impl FiguresArgs {
    /// Run the subcommand.
    pub fn run(mut self) -> Result<()> {
        self.results = results_file(&self.results)?;
        let dir = self.results.parent().map(PathBuf::from).unwrap_or_default();
        let out = self.out.clone().unwrap_or_else(|| dir.join("figures"));
        let fits = shearperc::figures::FitInputs::read(&dir)?;
        let options = shearperc::figures::FigureOptions {
            fig2_rate: self.fig2_rate,
        };
        // Into an analysis directory (the default, figures/ beside results.h5) the
        // figures are committed as the analysis commits them: under its lock, staged,
        // summary.json last with their hashes and lines (shearperc::output::commit).
        let same = |a: &std::path::Path, b: &std::path::Path| {
            a == b
                || a.canonicalize()
                    .ok()
                    .is_some_and(|a| b.canonicalize().ok() == Some(a))
        };
        let (root, sub) = match same(&out, &dir.join("figures")) {
            true => (dir.clone(), PathBuf::from("figures")),
            false => (out.clone(), PathBuf::new()),
        };
        let owned: Vec<PathBuf> = shearperc::output::FIGURE_NAMES
            .iter()
            .flat_map(|name| ["png", "svg"].map(|ext| sub.join(format!("{name}.{ext}"))))
            .collect();
        let lines = std::cell::RefCell::new(Vec::new());
        shearperc::output::commit::rewrite_outputs(
            &root,
            &owned,
            |staging| {
                let report = shearperc::figures::draw_from_results(
                    &self.results,
                    &fits,
                    &staging.join(&sub),
                    &options,
                )?;
                // the lines name where the files will be, not where they were staged
                let (from, to) = (staging.display().to_string(), root.display().to_string());
                *lines.borrow_mut() = report
                    .lines()
                    .iter()
                    .map(|l| l.replace(&from, &to))
                    .collect();
                Ok(report
                    .drawn
                    .iter()
                    .flat_map(|d| [d.png.clone(), d.svg.clone()])
                    .collect())
            },
            || {
                Ok(vec![(
                    "figures",
                    shearperc::output::commit::summary_value(&*lines.borrow())?,
                )])
            },
        )?;
        for line in lines.borrow().iter() {
            eprintln!("{line}");
        }
        Ok(())
    }
}

/// `shearperc report DIR`: write DIR/REPORT.md from an analysis' files.
#[derive(clap::Args, Debug)]
pub struct ReportArgs {
    /// Analysis directory (with summary.json, exponents.csv, figures/).
    pub dir: PathBuf,
    /// A Markdown speed-vs-error table to include (e.g. from shearperc-accuracy).
    #[arg(long)]
    pub accuracy: Option<PathBuf>,
    /// An analysis of the same runs in the other threshold unit (mean-force): its
    /// exponents beside DIR's, in a last section.
    #[arg(long)]
    pub beside: Option<PathBuf>,
}

impl ReportArgs {
    /// Run the subcommand.
    pub fn run(self) -> Result<()> {
        let table = match &self.accuracy {
            Some(p) => Some(std::fs::read_to_string(p).map_err(|e| Error::io(p, e))?),
            None => None,
        };
        let beside = self.beside.as_deref();
        let path = shearperc::output::report_md::write(&self.dir, table.as_deref(), beside)?;
        eprintln!("wrote {}", path.display());
        Ok(())
    }
}

/// `shearperc realizations RESULTS... --out DIR --report FILE`: each realization of a
/// campaign's rates fitted alone, and the table of their spread.
#[derive(clap::Args, Debug)]
pub struct RealizationsArgs {
    /// Campaign roots (N*/rate*/r*/ with committed partials); a rate is read from the
    /// first root that has it.
    #[arg(required = true)]
    pub results: Vec<PathBuf>,
    /// Where the analyses go (DIR/UNIT/rate*/r*/ and DIR/UNIT/rate*/pooled/).
    #[arg(long)]
    pub out: PathBuf,
    /// The Markdown table (realizations.md), written atomically.
    #[arg(long)]
    pub report: PathBuf,
    /// Threshold units, comma-separated, in the table's order.
    #[arg(long, value_delimiter = ',', default_value = "force,mean-force")]
    pub units: Vec<shearperc::frame::thresholds::ThresholdUnit>,
    /// Analyses of every size of each rate (DIR/UNIT/rate*/exponents.csv) to reuse as
    /// the pooled fit instead of analyzing again.
    #[arg(long, value_name = "DIR")]
    pub pooled_from: Option<PathBuf>,
    /// Drop frames at a shear strain below S in every analysis (as shearperc-analyze).
    #[arg(long, value_name = "S")]
    pub discard_strain: Option<f64>,
}

impl RealizationsArgs {
    /// Run the subcommand.
    pub fn run(self) -> Result<()> {
        let outcome = shearperc::analyze::realizations(&shearperc::analyze::RealizationsOptions {
            results: self.results,
            out: self.out.clone(),
            units: self.units,
            pooled_from: self.pooled_from,
            discard_strain: self.discard_strain,
        })?;
        for w in &outcome.warnings {
            eprintln!("warning: {w}");
        }
        let path =
            shearperc::output::realizations_md::write(&self.report, &outcome.rates, &self.out)?;
        eprintln!("wrote {}", path.display());
        Ok(())
    }
}

/// `shearperc campaign-report OUT --results RESULTS`: OUT/REPORT.md of a campaign.
#[derive(clap::Args, Debug)]
pub struct CampaignReportArgs {
    /// What the reproduction analyzed: UNIT/rate*/ (force and mean-force), uncut/rate*/,
    /// UNIT/all-rates/, UNIT/common/, realizations.md and collapse_check.md.
    pub out: PathBuf,
    /// The campaign's committed runs (N*/rate*/r*/ with run.json and log.lammps.gz),
    /// for what they cost.
    #[arg(long)]
    pub results: PathBuf,
    /// The sizes every rate shares (N2048 N4096 ...), analyzed into OUT/UNIT/common/.
    #[arg(long, num_args = 0..)]
    pub common: Vec<String>,
    /// The start-up strain cut the analyses used, as the report prints it.
    #[arg(long, default_value = "2")]
    pub discard_strain: String,
}

impl CampaignReportArgs {
    /// Run the subcommand.
    pub fn run(self) -> Result<()> {
        let report = shearperc::output::campaign_report::CampaignReport {
            out: &self.out,
            results: &self.results,
            common: &self.common,
            discard_strain: &self.discard_strain,
        };
        let path = shearperc::output::campaign_report::write(&report)?;
        eprintln!("wrote {}", path.display());
        Ok(())
    }
}

/// `shearperc slow-end-report OUT --slow SLOW --fast FAST`: OUT/REPORT.md of the slow end.
#[derive(clap::Args, Debug)]
pub struct SlowEndReportArgs {
    /// What the reproduction analyzed: UNIT/all-rates/ (force, mean-force, rank when
    /// present), systematics/, the figures.
    pub out: PathBuf,
    /// The slow-end campaign's committed runs (rate*/ grids, N*/rate*/r*/ with logs).
    #[arg(long)]
    pub slow: PathBuf,
    /// The fast end's committed runs, as the report names them.
    #[arg(long)]
    pub fast: PathBuf,
    /// The start-up strain cut the analyses used, as the report prints it.
    #[arg(long, default_value = "2")]
    pub discard_strain: String,
}

impl SlowEndReportArgs {
    /// Run the subcommand.
    pub fn run(self) -> Result<()> {
        let report = shearperc::output::campaign_report::slow_end::SlowEndReport {
            out: &self.out,
            slow: &self.slow,
            fast: &self.fast,
            discard_strain: &self.discard_strain,
        };
        let path = shearperc::output::campaign_report::slow_end::write(&report)?;
        eprintln!("wrote {}", path.display());
        Ok(())
    }
}

/// `shearperc lattice`: a run directory of independent bond-percolation realizations
/// on a periodic lattice, as LAMMPS-style dumps with U(0,1) forces (a known answer).
#[derive(clap::Args, Debug)]
pub struct LatticeArgs {
    /// square or triangular.
    #[arg(long, default_value = "square")]
    pub kind: String,
    /// Linear size L (N = L^2).
    #[arg(long)]
    pub l: usize,
    /// Realizations (frames).
    #[arg(long, default_value_t = 1000)]
    pub frames: usize,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Per-frame force scale spread S >= 1: every force of frame k is multiplied by
    /// s_k, log-uniform on [1/S, S] (a fluctuating stress level; in force units the
    /// transition is smeared, in mean-force units it stays at 2 f_c). 1: no scaling,
    /// the U(0,1) forces.
    #[arg(long, default_value_t = 1.0)]
    pub scale_spread: f64,
    /// Per-frame force shape spread W >= 1: frame k's forces are s_k u^{a_k}, a_k
    /// log-uniform on [1/W, W] (a monotone change of each frame's distribution that the
    /// mean-force unit cannot undo and the rank unit does not see). 1: the U(0,1) shape.
    #[arg(long, default_value_t = 1.0)]
    pub shape_spread: f64,
    /// A rate to record in run.json (groups lattices like a rate group).
    #[arg(long)]
    pub rate: Option<f64>,
    /// Gzip the dumps.
    #[arg(long)]
    pub gzip: bool,
    /// Run directory to write.
    #[arg(long)]
    pub out: PathBuf,
}

impl LatticeArgs {
    /// Run the subcommand.
    pub fn run(self) -> Result<()> {
        let kind = match self.kind.as_str() {
            "square" => LatticeKind::Square,
            "triangular" => LatticeKind::Triangular,
            other => {
                return Err(Error::Invalid(format!(
                    "--kind '{other}': expected square or triangular"
                )))
            }
        };
        if self.l < 3 {
            return Err(Error::Invalid(format!(
                "--l {}: the lattice needs L >= 3",
                self.l
            )));
        }
        let scale = ForceScale::log_uniform(self.scale_spread).map_err(|_| {
            Error::Invalid(format!(
                "--scale-spread {}: expected a finite S >= 1 (scales log-uniform on [1/S, S])",
                self.scale_spread
            ))
        })?;
        let scale = scale.with_shape(self.shape_spread).map_err(|_| {
            Error::Invalid(format!(
                "--shape-spread {}: expected a finite W >= 1 (exponents log-uniform on [1/W, W])",
                self.shape_spread
            ))
        })?;
        let frames = lattice_frames_scaled(kind, self.l, self.frames, self.seed, scale);
        let mut params = serde_json::json!({
            "n_particles": self.l * self.l,
            "lattice": self.kind,
            "seed": self.seed,
            "scale_spread": scale.spread(),
            "shape_spread": scale.shape(),
        });
        if let Some(r) = self.rate {
            params["rate"] = serde_json::json!(r);
        }
        write_run(
            &self.out,
            &frames,
            &WriteOptions {
                gzip: self.gzip,
                ..Default::default()
            },
            params,
        )?;
        eprintln!(
            "wrote {} frames of the {} lattice L = {} into {}",
            self.frames,
            self.kind,
            self.l,
            self.out.display()
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_results_argument_may_be_the_analysis_directory() {
        let dir = tempfile::tempdir().unwrap();
        let e = results_file(dir.path()).unwrap_err().to_string();
        assert!(
            e.contains("results.h5")
                && e.contains("no such file")
                && e.contains("output directory"),
            "{e}"
        );
        std::fs::write(dir.path().join("results.h5"), b"").unwrap();
        assert_eq!(
            results_file(dir.path()).unwrap(),
            dir.path().join("results.h5")
        );
        let file = dir.path().join("results.h5");
        assert_eq!(results_file(&file).unwrap(), file);
    }
}
