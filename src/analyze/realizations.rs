//! `shearperc realizations`: the error bars of the fits against the spread of
//! independent realizations, on a campaign's own committed partials.
//!
//! For every rate that has at least two realizations (r00, r01, ...: their own seeds, so
//! their own packings and trajectories) over at least three common sizes, each
//! realization is analyzed alone over those sizes, in each threshold unit asked for,
//! into OUT/UNIT/rateR/rXX/; the pooled fit (every realization of those sizes in one
//! analysis) is read from an existing analysis of the rate when its sizes are all the
//! rate's sizes (`--pooled-from`, the reproduction's own), else made in
//! OUT/UNIT/rateR/pooled/. The table is [`crate::output::realizations_md`]; the
//! systematic-error budget's realization check reads the same single-realization
//! analyses. The lattice check of the same error bars (replicas of a known model) is
//! tests/error_bars.rs.

use super::{analyze, AnalyzeOptions, Quiet};
use crate::error::Result;
use crate::frame::thresholds::ThresholdUnit;
use crate::output::exponents_csv;
use crate::output::realizations_md::RealizationFits;
use crate::read::campaign_tree::subdirs;
use crate::reduce::scaling::exponents::ExponentsRow;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// What to analyze and where.
#[derive(Clone, Debug)]
pub struct RealizationsOptions {
    /// Campaign roots (RESULTS/N*/rateR/rXX/ partials); a rate is taken from the first
    /// root that has it (one analysis holds one threshold grid, so roots are not merged).
    pub results: Vec<PathBuf>,
    /// Where the single-realization and pooled analyses go (OUT/UNIT/rateR/...).
    pub out: PathBuf,
    /// The threshold units, in the table's order.
    pub units: Vec<ThresholdUnit>,
    /// Existing analyses of every size of a rate (DIR/UNIT/rateR/exponents.csv), reused
    /// as the pooled fit instead of analyzing again.
    pub pooled_from: Option<PathBuf>,
    /// The start-up strain cut of every analysis (`--discard-strain`).
    pub discard_strain: Option<f64>,
}

/// One rate's realizations to compare: the sizes all of them have, and their names.
#[derive(Clone, Debug, PartialEq)]
pub struct RatePlan {
    /// The campaign root it is read from.
    pub root: PathBuf,
    /// The rate as its directory spells it (`1e-3` of `rate1e-3`).
    pub rate_name: String,
    /// The rate, 1/tau0.
    pub rate: f64,
    /// The sizes every realization below has, ascending.
    pub sizes: Vec<u64>,
    /// Every size of the rate in its root, ascending.
    pub all_sizes: Vec<u64>,
    /// The realizations, in name order.
    pub realizations: Vec<String>,
}

/// What [`realizations`] found: the table's rows, and the analyses that failed.
#[derive(Debug)]
pub struct RealizationsOutcome {
    /// Per rate (fastest first) and unit, the fits of at least two realizations.
    pub rates: Vec<RealizationFits>,
    /// An analysis that failed (its realization is left out), one line each.
    pub warnings: Vec<String>,
}

/// The number in a directory name after `prefix` (`N2048` -> 2048).
fn number_after(name: &str, prefix: &str) -> Option<u64> {
    name.strip_prefix(prefix)?.parse().ok()
}

/// The rates of one root worth comparing: realizations with a committed partial
/// (analysis.partial.h5) at three or more sizes; while fewer than three sizes are common
/// to all of them, the one with the fewest sizes (of those, the first by name) is dropped; a
/// rate is kept when two or more realizations remain.
pub fn plan(root: &Path) -> Result<Vec<RatePlan>> {
    Ok(plan_and_rates(root)?.0)
}

/// [`plan`], and every rate the root has any size of (parsed from its directory names),
/// from the same walk of the tree.
fn plan_and_rates(root: &Path) -> Result<(Vec<RatePlan>, Vec<f64>)> {
    // rate name -> realization -> sizes with a partial; rate name -> every size
    let mut present: BTreeMap<String, BTreeMap<String, BTreeSet<u64>>> = BTreeMap::new();
    let mut sizes_of_rate: BTreeMap<String, BTreeSet<u64>> = BTreeMap::new();
    for (n_name, n_dir) in subdirs(root, "N")? {
        let Some(n) = number_after(&n_name, "N") else {
            continue;
        };
        for (rate_dir_name, rate_dir) in subdirs(&n_dir, "rate")? {
            let rate_name = rate_dir_name["rate".len()..].to_string();
            sizes_of_rate
                .entry(rate_name.clone())
                .or_default()
                .insert(n);
            for (r, r_dir) in subdirs(&rate_dir, "r")? {
                if r_dir.join("analysis.partial.h5").is_file() {
                    let of_rate = present.entry(rate_name.clone()).or_default();
                    of_rate.entry(r).or_default().insert(n);
                }
            }
        }
    }
    let mut plans = Vec::new();
    for (rate_name, sizes_of) in present {
        let Ok(rate) = rate_name.parse::<f64>() else {
            continue;
        };
        let mut reals: Vec<&String> = sizes_of
            .iter()
            .filter(|(_, s)| s.len() >= 3)
            .map(|(r, _)| r)
            .collect();
        while reals.len() >= 2 {
            let common: BTreeSet<u64> = reals
                .iter()
                .map(|r| &sizes_of[*r])
                .fold(None, |acc: Option<BTreeSet<u64>>, s| {
                    Some(acc.map_or_else(|| s.clone(), |a| a.intersection(s).copied().collect()))
                })
                .unwrap_or_default();
            if common.len() >= 3 {
                plans.push(RatePlan {
                    root: root.to_path_buf(),
                    all_sizes: sizes_of_rate[&rate_name].iter().copied().collect(),
                    rate_name: rate_name.clone(),
                    rate,
                    sizes: common.into_iter().collect(),
                    realizations: reals.iter().map(|r| r.to_string()).collect(),
                });
                break;
            }
            let fewest = reals
                .iter()
                .enumerate()
                .min_by_key(|(_, r)| (sizes_of[**r].len(), r.as_str()))
                .map(|(i, _)| i);
            if let Some(i) = fewest {
                reals.remove(i);
            }
        }
    }
    let rates = sizes_of_rate
        .keys()
        .filter_map(|name| name.parse::<f64>().ok())
        .collect();
    Ok((plans, rates))
}

/// The plans of every root, a rate taken from the first root that has any size of it,
/// fastest rate first.
fn plans_of(roots: &[PathBuf]) -> Result<Vec<RatePlan>> {
    let mut seen: Vec<f64> = Vec::new();
    let mut plans = Vec::new();
    for root in roots {
        let (plans_here, rates_here) = plan_and_rates(root)?;
        let taken = |rate: f64| {
            seen.iter()
                .any(|s| crate::group::same_rate(Some(*s), Some(rate)))
        };
        plans.extend(plans_here.into_iter().filter(|p| !taken(p.rate)));
        seen.extend(rates_here);
    }
    plans.sort_by(|a, b| b.rate.total_cmp(&a.rate));
    Ok(plans)
}

/// The first fit row of an analysis directory's exponents.csv (None when it fitted
/// nothing).
fn first_fit(dir: &Path) -> Result<Option<ExponentsRow>> {
    let path = dir.join("exponents.csv");
    if !path.exists() {
        return Ok(None);
    }
    Ok(exponents_csv::read(&path)?.into_iter().next())
}

/// One analysis of `inputs` into `out` without figures, as `shearperc-analyze INPUTS
/// --out OUT --threshold-unit UNIT --quiet --no-figures [--discard-strain S]` would run
/// it (the command line summary.json records); its first fit row.
fn analyzed(
    inputs: Vec<PathBuf>,
    out: PathBuf,
    unit: ThresholdUnit,
    discard_strain: Option<f64>,
) -> Result<Option<ExponentsRow>> {
    let mut command: Vec<String> = vec!["shearperc-analyze".into()];
    command.extend(inputs.iter().map(|p| p.display().to_string()));
    command.extend(["--out".into(), out.display().to_string()]);
    command.extend(["--threshold-unit".into(), unit.as_str().into()]);
    command.extend(["--quiet".into(), "--no-figures".into()]);
    if let Some(s) = discard_strain {
        command.extend(["--discard-strain".into(), s.to_string()]);
    }
    let options = AnalyzeOptions {
        inputs,
        out: out.clone(),
        figures: false,
        threshold_unit: unit,
        discard_strain,
        command: command.join(" "),
        ..AnalyzeOptions::default()
    };
    analyze(&options, &Quiet)?;
    first_fit(&out)
}

/// Analyze every planned rate's realizations alone, and find or make its pooled fit.
pub fn realizations(options: &RealizationsOptions) -> Result<RealizationsOutcome> {
    let mut rates = Vec::new();
    let mut warnings = Vec::new();
    for plan in plans_of(&options.results)? {
        let rate_dir = format!("rate{}", plan.rate_name);
        let run_dirs = |suffix: Option<&str>| -> Vec<PathBuf> {
            plan.sizes
                .iter()
                .map(|n| {
                    let d = plan.root.join(format!("N{n}")).join(&rate_dir);
                    suffix.map_or(d.clone(), |r| d.join(r))
                })
                .collect()
        };
        for &unit in &options.units {
            let dest = options.out.join(unit.as_str()).join(&rate_dir);
            let mut fits = Vec::new();
            for r in &plan.realizations {
                match analyzed(
                    run_dirs(Some(r)),
                    dest.join(r),
                    unit,
                    options.discard_strain,
                ) {
                    Ok(Some(row)) => fits.push(row),
                    Ok(None) => {}
                    Err(e) => warnings.push(format!("{} {r} ({}): {e}", rate_dir, unit.as_str())),
                }
            }
            if fits.len() < 2 {
                continue;
            }
            let own = options
                .pooled_from
                .as_ref()
                .map(|d| d.join(unit.as_str()).join(&rate_dir))
                .filter(|d| plan.sizes == plan.all_sizes && d.join("exponents.csv").exists());
            let pooled = match own {
                Some(dir) => first_fit(&dir)?,
                None => match analyzed(
                    run_dirs(None),
                    dest.join("pooled"),
                    unit,
                    options.discard_strain,
                ) {
                    Ok(row) => row,
                    Err(e) => {
                        warnings.push(format!("{rate_dir} pooled ({}): {e}", unit.as_str()));
                        None
                    }
                },
            };
            rates.push(RealizationFits {
                unit: unit.as_str().into(),
                rate: plan.rate,
                sizes: plan.sizes.clone(),
                fits,
                pooled,
            });
        }
    }
    Ok(RealizationsOutcome { rates, warnings })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tree of empty partials: `root/N{n}/rate{rate}/{r}/analysis.partial.h5`.
    fn tree(root: &Path, rate: &str, runs: &[(u64, &str)]) {
        for (n, r) in runs {
            let d = root.join(format!("N{n}/rate{rate}/{r}"));
            std::fs::create_dir_all(&d).unwrap();
            std::fs::write(d.join("analysis.partial.h5"), b"").unwrap();
        }
    }

    /// r03 has one size and never counts; r00, r01 and r02 share only 2048 and 4096,
    /// so r02 (the fewest sizes) is dropped and r00, r01 are compared over 2048-16384,
    /// all the rate's sizes but r02's 32768. A rate with one realization is not planned.
    #[test]
    fn plan_drops_the_realization_with_the_fewest_sizes() {
        let tmp = tempfile::tempdir().unwrap();
        let root = tmp.path();
        for r in ["r00", "r01"] {
            tree(root, "1e-3", &[(2048, r), (4096, r), (8192, r), (16384, r)]);
        }
        tree(
            root,
            "1e-3",
            &[(2048, "r02"), (4096, "r02"), (32768, "r02"), (2048, "r03")],
        );
        tree(root, "1e-4", &[(2048, "r00"), (4096, "r00"), (8192, "r00")]);
        let plans = plan(root).unwrap();
        assert_eq!(plans.len(), 1, "{plans:?}");
        assert_eq!(plans[0].rate_name, "1e-3");
        assert_eq!(plans[0].sizes, [2048, 4096, 8192, 16384]);
        assert_eq!(plans[0].all_sizes, [2048, 4096, 8192, 16384, 32768]);
        assert_eq!(plans[0].realizations, ["r00", "r01"]);
    }

    /// A rate of the second root that the first root has is not taken from it; the
    /// plans come fastest rate first.
    #[test]
    fn the_first_root_owns_a_rate() {
        let tmp = tempfile::tempdir().unwrap();
        let (slow, fast) = (tmp.path().join("slow"), tmp.path().join("fast"));
        let three = |r| [(2048, r), (4096, r), (8192, r)];
        for r in ["r00", "r01"] {
            tree(&slow, "1e-5", &three(r));
            tree(&fast, "1e-3", &three(r));
            tree(&fast, "1e-4", &three(r));
        }
        tree(&slow, "1e-3", &[(2048, "r00")]);
        let plans = plans_of(&[slow, fast]).unwrap();
        let rates: Vec<&str> = plans.iter().map(|p| p.rate_name.as_str()).collect();
        assert_eq!(rates, ["1e-4", "1e-5"]);
    }
}
